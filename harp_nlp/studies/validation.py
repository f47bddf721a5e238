"""Model against measurement: the paper's Table I from a CSV of experiments, and friction
calibration (the paper's Fig. 5b) by least squares.

CSV format, one row per experiment (docs/guide/calibration.md):

    problem,T1,T2,T3,measured_payload
    ../problems/straight.yaml,5,5,5,0.21

``problem`` is a problem file, relative to the CSV; ``T1..TK`` (optional columns, all or none
per row) override its tensions, in N; ``measured_payload`` is the load at which it slipped, N.
A configuration is one problem file.
"""
from __future__ import annotations

import csv
import itertools
import os
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from ..model import _checks as check
from ..model.reader import read_text
from ..errors import ProblemError, SolverError
from ..limits import MAX_MEASUREMENTS
from ..model.problem import Problem, load_problem
from ..solvers.solve import solve


@dataclass(frozen=True, eq=False)
class Measurement:
    """One experiment: the problem as run (tensions applied) and the measured payload (N)."""

    configuration: str        #: the problem file, as written in the CSV
    problem: Problem
    measured: float
    line: int


def read_measurements(path: str | os.PathLike) -> list[Measurement]:
    """Read a measurement CSV; a defect raises :class:`ProblemError` naming file, line, column."""
    file = str(path)
    text = read_text(path)                       # bounded; an Excel byte-order mark is dropped
    try:
        rows = list(itertools.islice(csv.reader(text.splitlines()), MAX_MEASUREMENTS + 2))
    except csv.Error as e:
        raise ProblemError(f"not a CSV file ({e})", file=file) from None
    if not rows:
        raise ProblemError("the file is empty", file=file)
    if len(rows) > MAX_MEASUREMENTS + 1:
        raise ProblemError(f"more than {MAX_MEASUREMENTS} experiments, the limit of one file", file=file)
    header = [h.strip() for h in rows[0]]
    twice = sorted({h for h in header if header.count(h) > 1})
    if twice:
        raise ProblemError(f"column '{twice[0]}' appears {header.count(twice[0])} times", file=file,
                           key="line 1")
    for need in ("problem", "measured_payload"):
        if need not in header:
            raise ProblemError(f"missing column '{need}' (header: {', '.join(header)})", file=file,
                               key="line 1")
    tcols = [h for h in header if h.startswith("T") and h[1:].isascii() and h[1:].isdigit()]
    if [int(h[1:]) for h in tcols] != list(range(1, len(tcols) + 1)):
        raise ProblemError(f"tension columns must be T1..TK in order, got {', '.join(tcols)}",
                           file=file, key="line 1")
    unknown = [h for h in header if h not in ("problem", "measured_payload", *tcols)]
    if unknown:
        raise ProblemError(f"unknown column '{unknown[0]}'", file=file, key="line 1")
    base = Path(path).parent
    cache: dict[str, Problem] = {}
    out = []
    for lineno, row in enumerate(rows[1:], start=2):
        if not any(c.strip() for c in row):
            continue
        key = f"line {lineno}"
        if len(row) != len(header):
            raise ProblemError(f"expected {len(header)} fields, got {len(row)}", file=file, key=key)
        cell = dict(zip(header, (c.strip() for c in row)))
        name = cell["problem"]
        if name not in cache:
            try:
                cache[name] = load_problem(base / name)
            except ProblemError as e:
                raise ProblemError(f"problem {name}: {e}", file=file, key=key) from None
        problem = cache[name]
        measured = _number(cell["measured_payload"], file, f"{key}: measured_payload")
        if measured < 0:
            raise ProblemError(f"must be >= 0, got {measured}", file=file, key=f"{key}: measured_payload")
        given = [cell[c] for c in tcols]
        if any(given):
            if not all(given):
                raise ProblemError("give all tension columns or none", file=file, key=key)
            if len(given) != problem.robot.tendons:
                raise ProblemError(f"{name} has {problem.robot.tendons} tendons, the row gives "
                                   f"{len(given)} tensions", file=file, key=key)
            T = [_number(v, file, f"{key}: {c}") for v, c in zip(given, tcols)]
            try:
                problem = problem.with_tensions(T)
            except ProblemError as e:
                raise ProblemError(e.message, file=file, key=f"{key}: {e.key}") from None
        out.append(Measurement(name, problem, measured, lineno))
    if not out:
        raise ProblemError("no experiments in the file", file=file)
    return out


def _number(text: str, file: str, key: str) -> float:
    """A cell's number, with the checks of problem files (finite, within MAX_MAGNITUDE)."""
    try:
        x = check.text_number(text)
    except ValueError:
        raise ProblemError(f"expected a number, got {text!r}", file=file, key=key) from None
    try:
        return check.number(x, key)
    except ProblemError as e:
        raise e.with_file(file) from None


def predict(measurements: list[Measurement], method: str = "nlp", **robot: Any) -> np.ndarray:
    """The model's payload for every experiment, with robot fields overridden by ``robot``."""
    out = []
    for m in measurements:
        p = m.problem if not robot else replace(m.problem, robot=replace(m.problem.robot, **robot))
        r = solve(p, method)
        if r.status != "solved" or not r.bounded:
            raise SolverError(f"line {m.line} ({m.configuration}): the model gives no finite "
                              f"payload ({'unbounded' if r.status == 'solved' else r.status})")
        out.append(r.payload)
    return np.array(out)


def table(measurements: list[Measurement], predicted: np.ndarray) -> dict[str, Any]:
    """Table I: per configuration and overall, the mean absolute and the max error, in N and
    as a percent of that configuration's largest measured payload."""
    measured = np.array([m.measured for m in measurements])
    err = np.abs(predicted - measured)
    groups: dict[str, list[int]] = {}
    for i, m in enumerate(measurements):
        groups.setdefault(m.configuration, []).append(i)

    def stats(idx: list[int]) -> dict[str, Any]:
        e, top = err[idx], measured[idx].max()
        return {"experiments": len(idx), "mean_abs_error": float(e.mean()), "max_error": float(e.max()),
                "mean_abs_error_pct": float(100 * e.mean() / top) if top > 0 else None,
                "max_error_pct": float(100 * e.max() / top) if top > 0 else None,
                "largest_measured": float(top)}
    rows = [{"line": m.line, "configuration": m.configuration, "tensions": list(m.problem.tensions),
             "measured": m.measured, "predicted": float(p), "error": float(p - m.measured)}
            for m, p in zip(measurements, predicted)]
    return {"configurations": {k: stats(v) for k, v in groups.items()},
            "overall": stats(list(range(len(measurements)))), "rows": rows}


@dataclass
class Calibration:
    """Least-squares estimate of friction (and ring radius) with 1-sigma uncertainties."""

    friction: float
    friction_std: float
    ring_radius: float | None
    ring_radius_std: float | None
    residuals: list[float]            #: predicted - measured, N
    rms: float
    experiments: int
    evaluations: int
    #: mu_t (docs/model.md §8), its 1-sigma error and the correlation of the mu_f and mu_t
    #: estimates, where fitted (``tendon_friction=True``)
    tendon_friction: float | None = None
    tendon_friction_std: float | None = None
    correlation: float | None = None

    contact_radius: float | None = None   #: r_o of the robot, m (the ring radius's upper bound)
    #: the noise model of the fit (:data:`NOISE_MODELS`): ``absolute`` (one sigma in N for every
    #: experiment, ordinary least squares) or ``relative`` (sigma proportional to the payload)
    noise: str = "absolute"

    @property
    def trouble(self) -> list[str]:
        """Why the fit is not physical or not determined (empty: it is usable)."""
        out = []
        lo, hi = FRICTION_RANGE
        if not lo < self.friction <= hi:
            out.append(f"mu_f = {self.friction:.6g} is outside the physical range ({lo:g}, {hi:g}]")
        if not self.friction_std <= self.friction:
            out.append(f"the standard error of mu_f ({self.friction_std:.3g}) exceeds its value "
                       f"({self.friction:.6g}): the data do not determine it")
        if self.ring_radius is not None:
            top = self.contact_radius if self.contact_radius is not None else np.inf
            if not RING_RADIUS_FLOOR < self.ring_radius <= top:
                out.append(f"r_c = {self.ring_radius * 1e3:.6g} mm is outside the physical range (0, r_o = "
                           f"{top * 1e3:g} mm]")
            if not self.ring_radius_std <= self.ring_radius:
                out.append(f"the standard error of r_c ({self.ring_radius_std * 1e3:.3g} mm) exceeds its value "
                           f"({self.ring_radius * 1e3:.6g} mm): the data do not determine it")
        if self.tendon_friction is not None:         # a mu_t within its error of 0 is an answer: none
            lo, hi = TENDON_FRICTION_RANGE
            if not lo <= self.tendon_friction <= hi:
                out.append(f"mu_t = {self.tendon_friction:.6g} is outside the physical range [{lo:g}, {hi:g}]")
        return out

    def to_dict(self) -> dict[str, Any]:
        d = dict(vars(self))
        d.pop("contact_radius")
        if self.tendon_friction is None:              # not fitted: the keys of before
            for k in ("tendon_friction", "tendon_friction_std", "correlation"):
                d.pop(k)
        return d


#: The physical range of a fitted friction coefficient, (lo, hi]: at the fit's lower bound the
#: data push mu_f to 0, and no dry friction of link materials comes near 2.
FRICTION_RANGE = (1e-3, 2.0)
#: The fit's lower bound of r_c, m (at it, the data push the contact ring to nothing).
RING_RADIUS_FLOOR = 1e-6
#: The physical range of a fitted tendon friction mu_t, [lo, hi] (docs/model.md §8): a tendon
#: in a polymer or steel channel is far below 1.
TENDON_FRICTION_RANGE = (0.0, 1.0)


#: The noise models of :func:`calibrate`: the spread of a measured payload is one sigma in N
#: (``absolute``), or a fraction of the payload (``relative``: a scale's error in percent).
NOISE_MODELS = ("absolute", "relative")


def calibrate(measurements: list[Measurement], ring_radius: bool = False, method: str = "closed-form",
              start: tuple[float, float] | None = None, tendon_friction: bool = False,
              noise: str = "absolute") -> Calibration:
    """Fit mu_f (and r_c with ``ring_radius``, and the tendon friction mu_t with
    ``tendon_friction``, docs/model.md §8) minimising sum (predicted - measured)^2, or with
    ``noise="relative"`` sum ((predicted - measured) / measured)^2: weighted least squares for a
    noise whose sigma is proportional to the payload (weights 1 / measured^2).

    Uncertainty from the fit's Jacobian of the (weighted) residuals: cov = s^2 (J^T J)^-1,
    s^2 = SSR / (m - p). Under relative noise the unweighted fit's cov is wrong: the heavy loads,
    the noisiest, pull the estimate, and s^2 averages their noise with the light loads' (its
    mu_f sigma was half the spread across seeds, docs/guide/calibration.md). The fit is
    returned whatever it is; :attr:`Calibration.trouble` says why it is not to be used (outside
    :data:`FRICTION_RANGE`, the ring radius outside (0, r_o], mu_t outside
    :data:`TENDON_FRICTION_RANGE`, or a standard error above its value). A straight snake has no
    wrap (W = 0), so its payload does not depend on mu_t: straight experiments fix mu_f alone,
    and bent ones separate the two (a fit of straight rows only is refused, saying so).

    Raises
    ------
    ProblemError
        Fewer experiments than parameters + 1 (key ``measured_payload``), a ``noise`` not in
        :data:`NOISE_MODELS` (key ``noise``), or a measured payload of 0 under relative noise
        (its weight is infinite): bad input.
    SolverError
        The data do not determine a parameter (a singular Jacobian), or only straight snakes
        with ``tendon_friction``.
    """
    from scipy.optimize import least_squares

    if noise not in NOISE_MODELS:
        raise ProblemError(f"expected one of {', '.join(NOISE_MODELS)}, got {noise!r}", key="noise")
    if noise == "relative":
        zero = next((m for m in measurements if not m.measured > 0), None)
        if zero is not None:
            raise ProblemError("a payload of 0 has no relative error: give noise absolute, or drop the row",
                               key=f"line {zero.line}: measured_payload")

    p = 2 if ring_radius else 1
    if len(measurements) <= p:
        raise ProblemError(f"{len(measurements)} experiment(s) cannot determine {p} parameter(s) with an "
                           f"uncertainty: give at least {p + 1} rows", key="measured_payload")
    p = 1 + bool(ring_radius) + bool(tendon_friction)
    if len(measurements) <= p:
        raise ProblemError(f"{len(measurements)} experiment(s) cannot determine {p} parameter(s) with an "
                           f"uncertainty: give at least {p + 1} rows", key="measured_payload")
    measured = np.array([m.measured for m in measurements])
    r0 = measurements[0].problem.robot
    x0 = np.array(start if start is not None else (r0.friction, r0.ring_radius))[: 2 if ring_radius else 1]
    scale = np.array([1.0, 1e-3])[: x0.size]                         # mu_f, r_c in mm
    names = ["friction", "ring_radius"][: x0.size]
    if tendon_friction:                                              # mu_t last
        x0 = np.r_[x0, r0.tendon_friction if r0.tendon_friction > 0 else 0.05]
        scale = np.r_[scale, 1.0]
        names.append("tendon_friction")

    def fields(x: np.ndarray) -> dict[str, float]:
        d = {"friction": float(x[0])}
        if ring_radius:
            d["ring_radius"] = float(x[1]) * 1e-3
        if tendon_friction:
            d["tendon_friction"] = float(x[-1])
        return d

    count = [0]

    weight = 1.0 / measured if noise == "relative" else np.ones_like(measured)

    def residual(x: np.ndarray) -> np.ndarray:
        count[0] += 1
        return (predict(measurements, method, **fields(x)) - measured) * weight

    lower = [1e-3, 1e-3][: 2 if ring_radius else 1] + ([0.0] if tendon_friction else [])
    if tendon_friction and all(not np.any(m.problem.shape.phi) for m in measurements):
        raise SolverError("the data cannot separate tendon friction from mu_f: every experiment is a "
                          "straight snake, whose tendons do not wrap (W = 0); add bent shapes")
    sol = least_squares(residual, x0 / scale, bounds=(lower, np.inf), x_scale="jac", diff_step=1e-6)
    m = len(measured)
    s2 = float(sol.fun @ sol.fun) / (m - p)
    J = sol.jac
    for k in range(p):
        if np.linalg.norm(J[:, k]) <= 1e-9 * max(np.abs(J).max(), 1e-300):
            why = " (torsion never binds in these experiments)" if names[k] == "ring_radius" else ""
            raise SolverError(f"the data do not determine {names[k]}: no predicted payload depends on it{why}")
    try:
        cov = s2 * np.linalg.inv(J.T @ J)
    except np.linalg.LinAlgError:
        raise SolverError("the fit's Jacobian is singular: the data do not determine the parameters") from None
    std = np.sqrt(np.diag(cov)) * scale
    est = sol.x * scale
    corr = float(cov[0, -1] / np.sqrt(cov[0, 0] * cov[-1, -1])) if tendon_friction else None
    return Calibration(friction=float(est[0]), friction_std=float(std[0]),
                       ring_radius=float(est[1]) if ring_radius else None,
                       ring_radius_std=float(std[1]) if ring_radius else None,
                       residuals=(sol.fun / weight).tolist(), rms=float(np.sqrt(np.mean((sol.fun / weight)**2))),
                       experiments=m, evaluations=count[0], contact_radius=r0.contact_radius, noise=noise,
                       tendon_friction=float(est[-1]) if tendon_friction else None,
                       tendon_friction_std=float(std[-1]) if tendon_friction else None, correlation=corr)
