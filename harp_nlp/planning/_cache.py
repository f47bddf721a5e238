"""Bounded caches of built CasADi programs, so that a long-running planner does not grow without
bound (planners per robot and problem structure, programs per set of sample fractions)."""

#: Entries kept per cache; the oldest goes first.
CACHED = 8


def keep_room(cache: dict) -> None:
    """Make room for one more entry in ``cache``, dropping the oldest beyond :data:`CACHED`."""
    while len(cache) >= CACHED:
        cache.pop(next(iter(cache)))
