"""``harp_nlp.view(problem)``: the interactive 3D designer in the browser (viser), the Python
side of ``harp-nlp view FILE`` (docs/guide/viewer.md).

Needs the ``view`` extra (``pip install '.[view]'`` in a clone). The top layer: it imports the
model, solvers and planning; nothing in the package imports it.

    >>> import harp_nlp
    >>> viewer = harp_nlp.view(harp_nlp.load_problem("problems/straight.yaml"), port=0, block=False)
    >>> viewer.url                                   # doctest: +SKIP
    'http://127.0.0.1:8080'
    >>> viewer.stop()
"""
from __future__ import annotations

import sys
import time
import types
from collections.abc import Sequence
from typing import Any

from ..errors import MissingDependencyError, ProblemError
from ..model.problem import Problem

#: The one line printed when viser is missing.
MISSING = "the viewer needs viser: pip install '.[view]' in a clone of harp_nlp (the view extra)"
DEFAULT_HOST, DEFAULT_PORT = "127.0.0.1", 8080


def view(problem: Problem, port: int = DEFAULT_PORT, host: str = DEFAULT_HOST, open_browser: bool = False,
         obstacles: Sequence[Sequence[float]] = (), block: bool = True, file: str = "") -> Any:
    """Serve the designer for ``problem`` at ``http://host:port`` (loopback unless ``host``
    says otherwise; port 0: a free one).

    Parameters
    ----------
    problem : Problem
        The snake to show and edit (every tab starts from it).
    port : int
        Where to listen (0: a free port; a taken one: the next free one).
    host : str
        Anything but loopback lets every machine that reaches it drive the solver and read the
        problem (docs/guide/viewer.md, "Exposing the viewer").
    open_browser : bool
        Open the page in the default browser.
    obstacles : sequence of (x, y, z, r)
        Spheres (m, world frame) to draw and to plan around.
    block : bool
        Serve until Ctrl-C (then stop cleanly and return None); False returns the running
        :class:`~harp_nlp.view.app.Viewer` (call its ``stop()``).
    file : str
        The problem's file name, to name the saved problem after it.

    Returns
    -------
    Viewer or None

    Raises
    ------
    MissingDependencyError
        viser is not installed (the ``view`` extra).
    ProblemError
        ``problem`` is not a Problem, ``port`` not in 0..65535, or an obstacle is not four
        finite numbers with r > 0.

    Examples
    --------
    >>> import harp_nlp
    >>> viewer = harp_nlp.view(harp_nlp.load_problem("problems/straight.yaml"), port=0, block=False)
    >>> viewer.url.startswith("http://127.0.0.1:")
    True
    >>> viewer.stop()
    """
    if not isinstance(problem, Problem):
        raise ProblemError(f"expected a Problem, got {type(problem).__name__}", key="problem")
    obstacles = [_obstacle(o, k) for k, o in enumerate(obstacles)]
    if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port <= 65535:
        raise ProblemError(f"expected a TCP port 0..65535, got {port!r}", key="port")
    try:
        import viser  # noqa: F401
    except ImportError:
        raise MissingDependencyError(MISSING) from None
    from .app import Viewer

    viewer = Viewer(problem, host=host, port=port, obstacles=obstacles, file=file)
    if open_browser:
        import webbrowser
        webbrowser.open(viewer.url)
    if not block:
        return viewer
    try:
        while True:
            time.sleep(0.2)
    except KeyboardInterrupt:
        pass
    finally:
        viewer.stop()
    return None


def _obstacle(o: Any, k: int) -> tuple[float, float, float, float]:
    key = f"obstacles[{k}]"
    try:
        v = tuple(float(x) for x in o)
    except (TypeError, ValueError):
        v = ()
    if len(v) != 4 or not all(abs(x) < 1e6 for x in v) or not v[3] > 0:
        raise ProblemError(f"expected X,Y,Z,R (m, finite, R > 0), got {o!r}", key=key)
    return v  # type: ignore[return-value]


class _CallableModule(types.ModuleType):
    """``harp_nlp.view(problem)`` works whether ``harp_nlp.view`` names this module or the function."""

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        return view(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule
