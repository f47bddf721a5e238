"""A design study: its file, its scenarios, and the payload of any range of them
(docs/guide/studies-dask.md).

    problem: ../problems/straight.yaml          # the base problem, relative to the study file
    vary:
      robot.contact_radius: {range: [5.0e-3, 8.0e-3], steps: 7}
      robot.friction: [0.4, 0.5, 0.58, 0.7]
      tensions: {range: [5, 35], steps: 7}      # one number: every tendon at that tension
      loads[1].force_z: {range: [-0.5, 0], steps: 6}   # a known load's force (docs/model.md §3.1)
    design: grid                                # or {random: 100000, seed: 1}

Scenario ``i`` is a pure function of the study and ``i``: a grid decodes ``i`` in mixed radix
(the first key varies slowest); a random design draws block ``i // BLOCK`` of every key from
``numpy.random.default_rng([seed, block])``. So any chunking of the scenarios, in this process
or on a cluster, gives the same rows.
"""
from __future__ import annotations

import hashlib
import json
import math
import os
import re
from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ProblemError
from ..limits import MAX_DIRECTIONS, MAX_STUDY_SCENARIOS
from ..model import _checks as check
from ..model import shapes
from ..model.batch import PER_PROBLEM
from ..model.loads import BodyLoads
from ..model.problem import Problem, load_problem
from ..model.reader import load_yaml, read_text
from ..model.robot import MIN_LENGTH
from ..solvers.closed_form import payload_batch
from ..solvers.result import plain
from .envelope import plane_directions, sphere_directions

TOP_KEYS = ("name", "problem", "vary", "design")
#: Robot fields a study may vary (one value per scenario; the link and tendon counts are shared).
ROBOT_KEYS = tuple(f"robot.{k}" for k, trail in PER_PROBLEM.items() if trail == ())
#: Shape generator arguments a study may vary: ``shape.FORM.ARG``.
SHAPE_ARGS = {"arc": ("bend_deg", "direction_deg"), "s_curve": ("bend_deg", "direction_deg", "split"),
              "helix": ("bend_deg", "twist_deg", "direction_deg")}
#: The inner snake's fields a study of a whole HARP may vary (docs/model.md §9.1), and its cable.
INNER_KEYS = ("robot.inner.contact_radius", "robot.inner.ring_radius", "robot.inner.friction",
              "robot.inner.link_mass", "robot.inner.com", "robot.inner.channel_length",
              "robot.inner.tendon_friction", "robot.inner.load_share", "inner_tension")
#: Keys whose values are 3-vectors.
VECTOR_KEYS = ("load.direction", "load.point", "gravity", "robot.inner.com")
#: A known load's force as an axis: ``loads[L].force`` (3-vectors) or one world component,
#: ``loads[L].force_x``, ``_y``, ``_z`` (numbers, N); L is 1-based in the base's ``loads:``.
LOAD_KEY = re.compile(r"^loads\[([0-9]+)\]\.force(?:_([xyz]))?$")
#: Scenarios per block of a random design's draws.
BLOCK = 65536
#: The result columns after the varied keys.
RESULT_COLUMNS = ("payload", "weakest_link", "binding")


@dataclass(frozen=True)
class Axis:
    """One varied key: a list of ``values`` (numbers, 3-vectors or shape specs), ``steps``
    equal steps over ``range`` [lo, hi] (both ends included, so ``steps >= 2``; ``steps: 1``
    only over an empty range [x, x], the one value x), or the continuous ``range`` (random
    designs only)."""

    key: str
    values: tuple[Any, ...] | None = None
    range: tuple[float, float] | None = None
    steps: int | None = None

    @property
    def size(self) -> int | None:
        """How many values (None: a continuous range)."""
        return len(self.values) if self.values is not None else self.steps

    def pick(self, index: np.ndarray) -> Any:
        """The values at ``index`` (no array of all the steps is ever built)."""
        if self.values is not None:
            if self.kind in ("shape", "state"):
                return [self.values[i] for i in index]
            return np.asarray(self.values, dtype=float)[index]
        lo, hi = self.range
        if self.steps == 1:
            return np.full(len(index), lo)
        return np.where(index == self.steps - 1, hi, lo + (hi - lo) * (index / (self.steps - 1)))

    @property
    def kind(self) -> str:
        """The column's type: "number", "integer", "vector" or "shape"."""
        if self.key == "shape":
            return "shape"
        if self.key == "tendon_state":
            return "state"
        if self.key in VECTOR_KEYS or self.key.endswith("].force"):
            return "vector"
        return "integer" if self.key.endswith(".split") else "number"

    def to_dict(self) -> Any:
        if self.values is not None:
            return [list(v) if isinstance(v, tuple) else v for v in self.values]
        return {"range": list(self.range), **({"steps": self.steps} if self.steps else {})}


@dataclass(frozen=True, eq=False)
class Study:
    """A base problem, the keys to vary, and the design: a grid (``random`` None) or ``random``
    draws seeded by ``seed``."""

    problem: Problem
    axes: tuple[Axis, ...]
    random: int | None = None
    seed: int = 0
    name: str = ""
    file: str = ""

    @property
    def scenarios(self) -> int:
        return self.random if self.random is not None else math.prod(a.size for a in self.axes)

    @property
    def columns(self) -> tuple[str, ...]:
        return tuple(a.key for a in self.axes) + RESULT_COLUMNS

    def to_dict(self) -> dict[str, Any]:
        """Everything the rows depend on (the base problem by content, not by path)."""
        return {"problem": self.problem.to_dict(), "vary": {a.key: a.to_dict() for a in self.axes},
                "design": "grid" if self.random is None else {"random": self.random, "seed": self.seed}}

    @property
    def digest(self) -> str:
        """A hash of :meth:`to_dict`: two studies with the same digest give the same rows."""
        text = json.dumps(self.to_dict(), sort_keys=True, allow_nan=False)
        return hashlib.sha256(text.encode()).hexdigest()

    # -- scenarios ----------------------------------------------------------------------
    def values(self, start: int, stop: int) -> dict[str, Any]:
        """Each varied key's values for scenarios ``start .. stop-1``: arrays (B,) for numbers,
        (B, 3) for vectors, lists of specs for shapes."""
        out: dict[str, Any] = {}
        if self.random is None:
            idx = np.unravel_index(np.arange(start, stop), [a.size for a in self.axes])
            picks = dict(zip((a.key for a in self.axes), idx))
        else:
            picks = self._draws(start, stop)
        for a in self.axes:
            p = picks[a.key]
            out[a.key] = p if a.size is None else a.pick(p)
            if a.kind == "integer":
                out[a.key] = out[a.key].astype(np.int64)
        return out

    def _draws(self, start: int, stop: int) -> dict[str, np.ndarray]:
        """Random design: indices into finite keys, values of continuous ones."""
        parts: dict[str, list[np.ndarray]] = {a.key: [] for a in self.axes}
        for block in range(start // BLOCK, (stop - 1) // BLOCK + 1):
            rng = np.random.default_rng([self.seed, block])
            lo, hi = max(start - block * BLOCK, 0), min(stop - block * BLOCK, BLOCK)
            for a in self.axes:
                if a.size is None:
                    v = a.range[0] + (a.range[1] - a.range[0]) * rng.random(BLOCK)
                else:
                    v = rng.integers(0, a.size, BLOCK)
                parts[a.key].append(v[lo:hi])
        return {k: np.concatenate(v) for k, v in parts.items()}

    def problems(self, start: int, stop: int) -> list[Problem]:
        """Scenarios ``start .. stop-1`` as :class:`Problem` objects (for checks and examples)."""
        vals = self.values(start, stop)
        out = []
        for b in range(stop - start):
            out.append(_scenario(self.problem, {k: v[b] for k, v in vals.items()}))
        return out

    def compute(self, start: int, stop: int) -> dict[str, Any]:
        """The rows of scenarios ``start .. stop-1``: a column per varied key, then payload (N,
        inf unbounded), weakest_link (1-based, 0 unbounded) and binding, by the batch closed form."""
        vals = self.values(start, stop)
        B = stop - start
        if self.problem.robot.inner is not None:          # a whole HARP: each row in its locked state
            from .whole import whole_payloads
            res = whole_payloads([_scenario(self.problem, {k: v[b] for k, v in vals.items()}) for b in range(B)])
            return {**vals, **res}
        args = batch_arguments(self.problem, vals, B)
        states = np.asarray(vals.get("tendon_state", [self.problem.tendon_state] * B), dtype=object)
        payload, weakest, binding = np.empty(B), np.empty(B, dtype=np.int64), np.empty(B, dtype=object)
        for state in dict.fromkeys(states.tolist()):        # one batch per tendon state, in order
            rows = np.flatnonzero(states == state)
            sub = args if rows.size == B else _rows(args, rows)
            res = payload_batch(self.problem.robot, **sub, tendon_state=state)
            payload[rows], weakest[rows], binding[rows] = res["payload"], res["weakest_link"], res["binding"]
        return {**vals, "payload": payload, "weakest_link": weakest, "binding": binding.astype(str)}


def _rows(args: dict[str, Any], rows: np.ndarray) -> dict[str, Any]:
    """payload_batch's arguments for the scenarios ``rows`` only."""
    out = {k: np.asarray(v)[rows] for k, v in args.items() if k not in ("params", "loads", "load_link")}
    out["load_link"] = args["load_link"]
    if args.get("loads") is not None:
        out["loads"] = args["loads"].rows(rows)
    if "params" in args:
        out["params"] = {k: np.asarray(v)[rows] for k, v in args["params"].items()}
    return out


def compute_chunk(study: Study, index: int, chunk: int) -> dict[str, Any]:
    """The rows of chunk ``index`` of size ``chunk`` (the last may be shorter): a task."""
    start = index * chunk
    return study.compute(start, min(start + chunk, study.scenarios))


def batch_arguments(base: Problem, vals: Mapping[str, Any], B: int) -> dict[str, Any]:
    """payload_batch's arguments for B scenarios whose varied values are ``vals``."""
    robot = base.robot
    n, K = robot.links, robot.tendons
    tensions = np.tile(np.asarray(base.tensions, dtype=float), (B, 1))
    if "tensions" in vals:
        tensions[:] = np.asarray(vals["tensions"], dtype=float)[:, None]
    for k in range(K):
        if f"T{k + 1}" in vals:
            tensions[:, k] = vals[f"T{k + 1}"]
    phi = np.broadcast_to(base.shape.phi, (B, n))
    theta = np.broadcast_to(base.shape.theta, (B, n))
    shape_keys = [k for k in vals if k == "shape" or k.startswith("shape.")]
    if shape_keys:
        phi, theta = np.empty((B, n)), np.empty((B, n))
        labels = [json.dumps([plain(vals[k][b]) for k in shape_keys]) for b in range(B)]
        cache: dict[str, Any] = {}
        for b, label in enumerate(labels):
            if label not in cache:
                s = _shape(base, {k: vals[k][b] for k in shape_keys})
                cache[label] = (s.phi, s.theta)
            phi[b], theta[b] = cache[label]
    vec = lambda key, default: (np.asarray(vals[key], dtype=float) if key in vals  # noqa: E731
                                else np.broadcast_to(np.asarray(default, dtype=float), (B, 3)))
    params = {k[len("robot."):]: np.asarray(v, dtype=float) for k, v in vals.items()
              if k.startswith("robot.") and not k.startswith("robot.inner.")}
    return {"phi": phi, "theta": theta, "tensions": tensions,
            "directions": vec("load.direction", base.load_direction),
            "gravity": vec("gravity", base.gravity), "load_point": vec("load.point", base.load_point),
            "load_link": base.load_link, "loads": _loads(base, vals, B),
            **({"params": params} if params else {})}


def _loads(base: Problem, vals: Mapping[str, Any], B: int) -> BodyLoads | None:
    """The base's known loads for B scenarios, (B, L, 3), with the varied forces set."""
    body = base.body_loads
    if body is None:
        return None
    force = np.tile(body.force, (B, 1, 1))
    for key, v in vals.items():
        m = LOAD_KEY.match(key)
        if m:
            l = int(m.group(1)) - 1
            if m.group(2) is None:
                force[:, l] = np.asarray(v, dtype=float)
            else:
                force[:, l, "xyz".index(m.group(2))] = np.asarray(v, dtype=float)
    return body.with_force(force)


def _shape(base: Problem, vals: Mapping[str, Any]) -> shapes.Shape:
    """The shape of a scenario: a spec from ``shape``, or the base's form with ``shape.FORM.ARG``
    values set."""
    if "shape" in vals:
        return shapes.from_dict(vals["shape"], base.robot.links)
    form = next(iter(vals)).split(".")[1]
    spec = dict(base.shape.spec[form])                      # the base's form (checked in _axis)
    for k, v in vals.items():
        spec[k.split(".")[2]] = plain(v)
    return shapes.from_dict({form: spec}, base.robot.links)


def _scenario(base: Problem, vals: Mapping[str, Any]) -> Problem:
    """One scenario as a Problem (the per-problem counterpart of :func:`batch_arguments`); a whole
    HARP keeps its ``robot.inner`` (with the varied ``robot.inner.*`` set), ``inner_tension`` and
    ``locked``."""
    a = batch_arguments(base, {k: ([v] if isinstance(v, (dict, str)) else np.asarray([v])) for k, v in vals.items()}, 1)
    robot = replace(base.robot, **{k: float(v[0]) for k, v in a.get("params", {}).items()})
    inner = {k[len("robot.inner."):]: (tuple(map(float, v)) if k == "robot.inner.com" else float(v))
             for k, v in vals.items() if k.startswith("robot.inner.")}
    if inner:
        robot = replace(robot, inner=replace(robot.inner, **inner))
    extra = {"inner_tension": float(vals["inner_tension"])} if "inner_tension" in vals else {}
    loads = base.loads if a["loads"] is None else tuple(
        replace(q, force=tuple(a["loads"].force[0, l])) for l, q in enumerate(base.loads))
    return replace(base, robot=robot, shape=shapes.Shape.from_radians(a["phi"][0], a["theta"][0]),
                   tensions=tuple(a["tensions"][0]), load_direction=tuple(a["directions"][0]),
                   load_point=tuple(a["load_point"][0]), gravity=tuple(a["gravity"][0]), name=base.name,
                   tendon_state=vals.get("tendon_state", base.tendon_state), uncertainty=None, loads=loads,
                   **extra)


# -- the study file ----------------------------------------------------------------------
def load_study(path: str | os.PathLike) -> Study:
    """Read a study file (bounded YAML 1.2, as problem files); any defect raises
    :class:`ProblemError` naming the file and the key."""
    file = str(path)
    data = load_yaml(read_text(path), file)
    if data is None:
        raise ProblemError("the file is empty", file=file)
    try:
        return study_from_dict(data, Path(path).parent if file != "-" else Path("."), file)
    except ProblemError as e:
        raise (e if e.file else e.with_file(file)) from None


def study_from_dict(data: Any, base_dir: Path = Path("."), file: str = "") -> Study:
    """A :class:`Study` from the data of a study file (``problem`` relative to ``base_dir``)."""
    data = check.mapping(data, "", TOP_KEYS)
    for key in ("problem", "vary"):
        if key not in data:
            raise ProblemError("missing (required)", key=key)
    problem = data["problem"]
    if isinstance(problem, Mapping):
        base = Problem.from_dict(problem)
    else:
        name = check.text(problem, "problem")
        path = base_dir / name
        if not path.is_file():
            where = "" if Path(name).is_absolute() else f" (relative to the study file: {path})"
            raise ProblemError(f"no base problem file {name!r}{where}", key="problem")
        try:
            base = load_problem(path)
        except ProblemError as e:
            raise ProblemError(f"base problem {name}: {e}", key="problem") from None
    from ..model.body_contacts import refuse_contacts

    try:
        refuse_contacts(base, "a study", "its scenarios are solved by the closed-form batch, which has no "
                        "contact forces")
    except ProblemError as e:
        raise ProblemError(f"base problem: {e}", key="problem") from None
    vary = data["vary"]
    if not isinstance(vary, Mapping) or not vary:
        raise ProblemError("expected a mapping of keys to values (at least one key)", key="vary")
    axes = tuple(_axis(str(k), v, base) for k, v in vary.items())
    _check_combinations(axes, base)
    random, seed = _design(data.get("design", "grid"), axes)
    name = check.text(data.get("name", base.name or Path(file).stem), "name")
    study = Study(base, axes, random, seed, name, file)
    if random is None:
        count = math.prod(a.size for a in axes)
        if count > MAX_STUDY_SCENARIOS:
            raise ProblemError(f"the grid has {count} scenarios, more than {MAX_STUDY_SCENARIOS}, the "
                               "limit of one study (use a random design, or fewer steps)", key="vary")
    return study


def _design(design: Any, axes: tuple[Axis, ...]) -> tuple[int | None, int]:
    if design == "grid":
        for a in axes:
            if a.size is None:
                raise ProblemError("a grid needs steps (or a list): {range: [lo, hi], steps: N}",
                                   key=f"vary.{a.key}")
        return None, 0
    if not isinstance(design, Mapping):
        raise ProblemError(f"expected 'grid' or {{random: N, seed: S}}, got {check._show(design)}", key="design")
    design = check.mapping(design, "design", ("random", "seed"))
    if "random" not in design:
        raise ProblemError("missing 'random: N' (or write design: grid)", key="design")
    n = check.integer(design["random"], "design.random", minimum=1, maximum=MAX_STUDY_SCENARIOS)
    seed = check.integer(design.get("seed", 0), "design.seed", minimum=0)
    return n, seed


def _axis(key: str, value: Any, base: Problem) -> Axis:
    """One ``vary`` entry, checked against the base problem (keys ``vary.KEY``)."""
    where = f"vary.{key}"
    K = base.robot.tendons
    known = (*ROBOT_KEYS, "tensions", *(f"T{k + 1}" for k in range(K)), "shape", "tendon_state",
             *(f"shape.{f}.{a}" for f, args in SHAPE_ARGS.items() for a in args), *VECTOR_KEYS, *INNER_KEYS,
             *(f"loads[{l + 1}].force{c}" for l in range(len(base.loads)) for c in ("", "_x", "_y", "_z")))
    if key in INNER_KEYS and base.robot.inner is None:
        raise ProblemError(f"varying '{key}' needs a robot.inner block in the base problem (the inner "
                           "snake; every key of it is optional)", key=where)
    load = LOAD_KEY.match(key)
    if load and key not in known:
        raise ProblemError(f"cannot vary '{key}': the base problem has {len(base.loads)} known loads "
                           f"(loads[1] .. loads[{len(base.loads)}])", key=where)
    if key not in known:
        import difflib
        near = difflib.get_close_matches(key, known, n=1, cutoff=0.6)
        why = ""
        if key == "robot.links" or key == "robot.tendon_angles_deg":
            why = " (a study shares the base problem's links and tendons)"
        elif key.startswith("T") and key[1:].isdigit():
            why = f" (the base problem has {K} tendons)"
        hint = f"did you mean '{near[0]}'?" if near else "allowed: robot.FIELD, tensions, T1..TK, shape, shape.FORM.ARG, " + ", ".join(VECTOR_KEYS)
        raise ProblemError(f"cannot vary '{key}'{why} ({hint})", key=where)
    if key == "shape":
        if not isinstance(value, list) or not value:
            raise ProblemError("expected a list of shapes, e.g. [{straight: true}, {arc: {bend_deg: 3}}]", key=where)
        if len(value) > MAX_STUDY_SCENARIOS:
            raise ProblemError("too many values", key=where)
        for i, s in enumerate(value):
            try:                                     # the shape, and the robot's joint limit
                replace(base, shape=shapes.from_dict(s, base.robot.links, key=f"{where}[{i}]"))
            except ProblemError as e:
                raise ProblemError(e.message, key=e.key if e.key.startswith(where) else f"{where}[{i}]") from None
        return Axis(key, tuple(value))
    if key == "tendon_state":
        from ..model.tendons import TENDON_STATES, check_state
        if not isinstance(value, list) or not value:
            raise ProblemError(f"expected a list of tendon states ({', '.join(TENDON_STATES)})", key=where)
        return Axis(key, tuple(check_state(x, f"{where}[{i}]") for i, x in enumerate(value)))
    if key.startswith("shape."):
        form = key.split(".")[1]
        if form not in base.shape.spec:
            raise ProblemError(f"the base problem's shape is not {form} (it is {next(iter(base.shape.spec))}): "
                               f"vary 'shape' with a list of shapes instead", key=where)
    if key == "load.direction" and isinstance(value, Mapping) and ("sphere" in value or "plane" in value):
        return Axis(key, tuple(map(tuple, _directions(value, where).tolist())))
    if key in VECTOR_KEYS or (load and load.group(2) is None):
        if not isinstance(value, list) or not value:
            raise ProblemError("expected a list of [x, y, z] vectors", key=where)
        vs = tuple(check.numbers(v, f"{where}[{i}]", length=3) for i, v in enumerate(value))
        if key == "load.direction":
            for i, v in enumerate(vs):
                if not np.linalg.norm(v) > 1e-12:
                    raise ProblemError("must not be the zero vector", key=f"{where}[{i}]")
        return Axis(key, vs)
    axis = _numbers(value, where)
    if axis.kind == "integer":
        if axis.values is None:
            raise ProblemError("a whole-number key needs a list of values", key=where)
        for i, x in enumerate(axis.values):
            check.integer(x, f"{where}[{i}]")
    # every check of a number is a bound on it (or on its magnitude): the extremes decide
    ends = axis.range if axis.values is None else (min(axis.values), max(axis.values))
    for x in ends:
        _check_value(key, x, base, where)
    return axis


def _numbers(value: Any, where: str) -> Axis:
    """A list of numbers, ``{range: [lo, hi], steps: N}`` or ``{range: [lo, hi]}``.

    Both ends of a stepped range are values, so ``steps: 1`` over a range lo < hi (which
    would keep only one end) is refused; over [x, x] it is the one value x."""
    key = where[len("vary."):]
    if isinstance(value, list):
        if not value:
            raise ProblemError("expected at least one value", key=where)
        return Axis(key, check.numbers(value, where))
    if not isinstance(value, Mapping):
        raise ProblemError(f"expected a list of values or {{range: [lo, hi], steps: N}}, got "
                           f"{check._show(value)}", key=where)
    value = check.mapping(value, where, ("range", "steps"))
    if "range" not in value:
        raise ProblemError("missing 'range: [lo, hi]'", key=where)
    lo, hi = check.numbers(value["range"], f"{where}.range", length=2)
    if lo > hi:
        raise ProblemError(f"lo must be <= hi, got [{lo:g}, {hi:g}]", key=f"{where}.range")
    if "steps" not in value:
        return Axis(key, range=(lo, hi))
    steps = check.integer(value["steps"], f"{where}.steps", minimum=1, maximum=MAX_STUDY_SCENARIOS)
    if steps > 1 and lo == hi:
        raise ProblemError(f"{steps} steps over an empty range [{lo:g}, {hi:g}]", key=f"{where}.range")
    if steps == 1 and lo < hi:
        raise ProblemError(f"1 step over [{lo:g}, {hi:g}] would keep only one end: give steps >= 2 (both "
                           f"ends are values), or a list [{lo:g}] for one value", key=f"{where}.steps")
    return Axis(key, range=(lo, hi), steps=steps)


def _directions(value: Mapping, where: str) -> np.ndarray:
    value = check.mapping(value, where, ("sphere", "plane", "points"))
    if "sphere" in value:
        return sphere_directions(check.integer(value["sphere"], f"{where}.sphere", minimum=2, maximum=MAX_DIRECTIONS))
    plane = value["plane"]
    if plane not in ("x-z", "y-z", "x-y"):
        raise ProblemError(f"expected x-z, y-z or x-y, got {check._show(plane)}", key=f"{where}.plane")
    return plane_directions(plane, check.integer(value.get("points", 36), f"{where}.points", minimum=3,
                                                 maximum=MAX_DIRECTIONS))[1]


def _check_value(key: str, x: float, base: Problem, where: str) -> None:
    """A varied value is checked as the problem file's key would be (one bad value names it);
    channel_length against link_length is :func:`_check_combinations`'s."""
    try:
        if key in ("robot.link_length", "robot.channel_length"):
            if check.number(x, key, positive=True) < MIN_LENGTH:
                raise ProblemError(f"must be at least {MIN_LENGTH:g} m", key=key)
        elif key.startswith("robot.inner."):              # the inner's own check, and d' < L
            replace(base.robot.inner, **{key[len("robot.inner."):]: x}).robot(base.robot)
        elif key.startswith("robot."):
            replace(base.robot, **{key[len("robot."):]: x})
        elif key in ("tensions", "inner_tension") or key.startswith("T"):
            check.number(x, key, nonnegative=True)
        elif LOAD_KEY.match(key):
            check.number(x, key)
        else:                                               # shape.FORM.ARG: the shape, and the joint limit
            replace(base, shape=_shape(base, {key: x}))
    except ProblemError as e:
        raise ProblemError(f"{x:g}: {e.message}", key=where) from None


def _check_combinations(axes: tuple[Axis, ...], base: Problem) -> None:
    """Keys that are fine alone but not together."""
    keys = [a.key for a in axes]
    if "tensions" in keys and any(k.startswith("T") and k[1:].isdigit() for k in keys):
        raise ProblemError("vary either 'tensions' (every tendon) or T1..TK, not both", key="vary.tensions")
    forms = {k.split(".")[1] for k in keys if k.startswith("shape.")}
    if forms and "shape" in keys:
        raise ProblemError("vary either 'shape' (a list) or shape.FORM.ARG, not both", key="vary.shape")
    get = {a.key: a for a in axes}

    def span(k: str, default: float) -> tuple[float, float]:
        if k not in get:
            return default, default
        a = get[k]
        return (min(a.values), max(a.values)) if a.values is not None else a.range

    d_hi = span("robot.channel_length", base.robot.channel_length)[1]
    L_lo = span("robot.link_length", base.robot.link_length)[0]
    if base.robot.inner is not None:              # the inner's channel too (docs/model.md §9.1)
        d_hi = max(d_hi, span("robot.inner.channel_length", base.robot.inner.channel_length)[1])
    if d_hi >= L_lo:
        key = "robot.channel_length" if "robot.channel_length" in get else "robot.link_length"
        raise ProblemError(f"channel_length (up to {d_hi:g} m) must stay below link_length (from {L_lo:g} m) "
                           "in every scenario", key=f"vary.{key}")
