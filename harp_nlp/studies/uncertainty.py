"""Payload under uncertainty (docs/guide/uncertainty.md).

- :func:`sample_payload`: Monte Carlo over the problem's ``uncertainty:`` block, every
  sample solved exactly by the batch closed form (:func:`~harp_nlp.payload_batch` with
  per-problem ``params``). Mean, std, the 5/50/95 % quantiles with their Monte Carlo standard
  errors, the probability of holding a load, how often each link is the weakest and by which
  constraint, and which parameter matters most (standardised rank regression).
- :func:`guarantee_payload`: the least payload over the box of the bounded parameters, found
  by optimisation (quasi-random and vertex starts, projected L-BFGS-B on the closed form,
  snapping to the box's faces), the closed form certifying the value at the minimiser.

Each uncertain parameter becomes one or more scalar *inputs* (friction: one; tensions: one per
tendon; joint angles: two per joint). A sample is a row of input values; :func:`evaluate`
turns rows into payload_batch arguments, so Monte Carlo, the guarantee and the tests share one
mapping from parameters to problems.
"""
from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from ..errors import ProblemError, deprecated
from ..limits import MAX_BATCH_JOINTS, MAX_BOX_DIMENSIONS, MAX_BOX_JOINTS, MAX_SAMPLE_VALUES, MAX_SAMPLES
from ..model import _checks as check
from ..model.problem import Problem
from ..model.reader import read_text
from ..model.shapes import Shape
from ..model.uncertainty import INNER_PARAMETERS, ROBOT_PARAMETERS, Spec, Uncertainty
from ..model.tendons import WORST
from ..model.body_contacts import refuse_contacts
from ..solvers.closed_form import payload_batch

#: The quantiles reported, in percent (JSON keys "5", "50", "95").
QUANTILES = (5, 50, 95)
#: Parameters whose increase never lowers the payload (docs/guide/uncertainty.md: the contact state does not depend
#: on them, and every no-slip condition relaxes as they grow); their box minimum is at lo.
MONOTONE = ("friction", "ring_radius", "inner.friction", "inner.ring_radius")


@dataclass(frozen=True)
class Input:
    """One scalar uncertain input: ``value = shift + scale * e``, e drawn from ``spec`` and
    truncated so that ``value >= low``."""

    name: str           #: e.g. "friction", "T2", "joint_angles_deg[3].y"
    group: str          #: its key in the uncertainty block
    spec: Spec
    shift: float = 0.0
    scale: float = 1.0
    low: float = -math.inf

    @property
    def e_low(self) -> float:
        """The least error e that keeps the value within range."""
        return (self.low - self.shift) / self.scale if self.scale > 0 else -math.inf

    @property
    def range(self) -> tuple[float, float]:
        """[lo, hi] of the value (bounded specs)."""
        lo, hi = self.spec.range
        return (self.shift + self.scale * lo, self.shift + self.scale * hi)

    @property
    def truncated(self) -> float:
        """Probability mass of a normal spec that the range cuts off (0 for bounded specs)."""
        if self.spec.kind != "normal" or not math.isfinite(self.e_low):
            return 0.0
        if self.spec.b == 0:
            return float(self.spec.a < self.e_low)
        return 0.5 * math.erfc(-(self.e_low - self.spec.a) / (self.spec.b * math.sqrt(2)))


def inputs(problem: Problem, uncertainty: Uncertainty | None = None) -> list[Input]:
    """The scalar inputs of ``uncertainty`` (default: the problem's block), in draw order."""
    unc = problem.uncertainty if uncertainty is None else uncertainty
    if not unc:
        raise ProblemError("no uncertain parameters: add an 'uncertainty:' block to the file, or an "
                           "option such as --friction-normal 0.58,0.03", key="uncertainty")
    unc.check(problem.tensions, len(problem.loads))
    out: list[Input] = []
    for name, spec in unc.items():
        if name in INNER_PARAMETERS:
            if problem.robot.inner is None:
                raise ProblemError("needs a robot.inner block (the inner snake; every key of it is optional)",
                                   key=f"uncertainty.{name}")
            if name == "inner.channel_length" and spec.bounded and spec.range[1] >= problem.robot.link_length:
                raise ProblemError(f"hi must be < robot.link_length ({problem.robot.link_length:g} m)",
                                   key=f"uncertainty.{name}.{spec.kind}")
            low = INNER_PARAMETERS[name]
            out.append(Input(name, name, spec, low=np.nextafter(low, 1.0) if name == "inner.friction" else low))
        elif name in ROBOT_PARAMETERS:
            low = ROBOT_PARAMETERS[name]
            out.append(Input(name, name, spec, low=np.nextafter(low, 1.0) if name == "friction" else low))
        elif name == "tensions":
            for k, (s, T) in enumerate(zip(unc.tension_specs(problem.robot.tendons), problem.tensions)):
                if s is not None:
                    out.append(Input(f"T{k + 1}", name, s, shift=T, scale=T if s.relative else 1.0, low=0.0))
        elif name == "loads":                         # docs/model.md §3.1: each known load's force
            for l, (s, q) in enumerate(zip(unc.load_specs(len(problem.loads)), problem.loads)):
                if s is None:
                    continue
                if s.relative:                        # one factor per load: f (1 + e)
                    out.append(Input(f"loads[{l + 1}].factor", name, s, shift=1.0))
                else:                                 # each component: f_a + e, N
                    out += [Input(f"loads[{l + 1}].force_{ax}", name, s, shift=q.force[a])
                            for a, ax in enumerate("xyz")]
        else:                                         # joint_angles_deg
            for i in range(problem.robot.links):
                out += [Input(f"joint_angles_deg[{i + 1}].{ax}", name, spec) for ax in "yz"]
    return out


def draw(ins: list[Input], samples: int, rng: np.random.Generator) -> np.ndarray:
    """Input values of ``samples`` draws, (samples, inputs): one uniform stream per input in
    order, normals by the inverse CDF truncated to the input's range."""
    from scipy.special import ndtr, ndtri

    X = np.empty((samples, len(ins)))
    for j, x in enumerate(ins):
        r = rng.random(samples)
        a, b = x.spec.a, x.spec.b
        if x.spec.kind == "normal":
            cut = float(ndtr((x.e_low - a) / b)) if b > 0 and math.isfinite(x.e_low) else 0.0
            e = a + b * ndtri(cut + (1.0 - cut) * r) if b > 0 else np.full(samples, a)
        else:
            e = a + (b - a) * r
        X[:, j] = np.maximum(x.shift + x.scale * e, x.low)
    return X


def evaluate(problem: Problem, ins: list[Input], X: np.ndarray, rows: int | None = None
             ) -> dict[str, np.ndarray]:
    """Closed-form payload, weakest link and binding of the problems whose inputs are the rows
    of ``X`` (the problem's other values fixed); in calls of at most ``rows`` problems (default:
    about 2e6 joints each, to bound the per-link arrays)."""
    X = np.atleast_2d(np.asarray(X, dtype=float))
    B, n = X.shape[0], problem.robot.links
    rows = rows or max(1, 2_000_000 // n)
    out = {"payload": np.empty(B), "weakest_link": np.empty(B, dtype=int), "binding": np.empty(B, dtype=object)}
    if problem.robot.inner is not None:         # a whole HARP: each sample in the problem's locked state
        from .whole import whole_payloads
        res = whole_payloads(sample_problems(problem, X, ins))
        return {k: res[k] for k in out}
    for s in range(0, B, rows):
        r = batch_arguments(problem, ins, X[s:s + rows])
        res = payload_batch(problem.robot, r.pop("phi"), r.pop("theta"), r.pop("tensions"),
                            problem.load_direction, problem.gravity, problem.load_point,
                            tendon_state=problem.tendon_state, load_link=problem.load_link, **r)
        for k in out:
            out[k][s:s + rows] = res[k]
    out["binding"] = out["binding"].astype(str)
    return out


def batch_arguments(problem: Problem, ins: list[Input], X: np.ndarray) -> dict[str, Any]:
    """``phi``, ``theta``, ``tensions``, ``params`` and ``loads`` of :func:`payload_batch` for the
    rows of X (the known loads with their sampled forces, (B, L, 3))."""
    B = X.shape[0]
    col = {x.name: j for j, x in enumerate(ins)}
    params = {x.name: X[:, j] for j, x in enumerate(ins) if x.group in ROBOT_PARAMETERS}
    tensions = np.tile(np.asarray(problem.tensions, dtype=float), (B, 1))
    for k in range(problem.robot.tendons):
        if f"T{k + 1}" in col:
            tensions[:, k] = X[:, col[f"T{k + 1}"]]
    phi = np.broadcast_to(problem.shape.phi, (B, problem.robot.links))
    theta = np.broadcast_to(problem.shape.theta, (B, problem.robot.links))
    if "joint_angles_deg[1].y" in col:                    # 2n contiguous inputs, (y, z) per joint
        j = col["joint_angles_deg[1].y"]
        phi, theta = perturbed_angles(problem, X[:, j:j + 2 * problem.robot.links])
    out: dict[str, Any] = {"phi": phi, "theta": theta, "tensions": tensions}
    if params:
        out["params"] = params
    body = problem.body_loads
    if body is not None:
        force = np.tile(body.force, (B, 1, 1))
        for l in range(len(body.link)):
            if f"loads[{l + 1}].factor" in col:
                force[:, l] *= X[:, col[f"loads[{l + 1}].factor"], None]
            for a, ax in enumerate("xyz"):
                if f"loads[{l + 1}].force_{ax}" in col:
                    force[:, l, a] = X[:, col[f"loads[{l + 1}].force_{ax}"]]
        out["loads"] = body.with_force(force)
    return out


def perturbed_angles(problem: Problem, errors_deg: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Joint angles with bend errors (B, 2n) deg, (y, z) per joint: the bend vector
    phi_i (cos theta_i, sin theta_i) (the joint rotates by phi_i about (0, cos theta_i,
    sin theta_i), eq. 4) plus the errors; a bend beyond ``robot.max_bend_deg`` stops there."""
    n = problem.robot.links
    e = np.deg2rad(errors_deg).reshape(-1, n, 2)
    phi, theta = problem.shape.phi, problem.shape.theta
    by = phi * np.cos(theta) + e[..., 0]
    bz = phi * np.sin(theta) + e[..., 1]
    new_phi = np.hypot(by, bz)
    if problem.robot.max_bend_deg is not None:
        new_phi = np.minimum(new_phi, np.deg2rad(problem.robot.max_bend_deg))
    return new_phi, np.arctan2(bz, by)


def sample_problems(problem: Problem, X: np.ndarray, ins: list[Input]) -> list[Problem]:
    """The rows of X as :class:`Problem` objects (for checks with the per-problem solvers; a whole
    HARP's samples, with ``inner.*`` set in ``robot.inner`` and ``inner_tension`` in the problem)."""
    X = np.atleast_2d(X)
    r = batch_arguments(problem, ins, X)
    params = r.get("params", {})
    inner = [(j, x.name) for j, x in enumerate(ins) if x.group in INNER_PARAMETERS]
    out = []
    for b in range(len(r["tensions"])):
        robot = replace(problem.robot, **{k: float(v[b]) for k, v in params.items()})
        extra = {}
        for j, name in inner:
            if name == "inner_tension":
                extra["inner_tension"] = float(X[b, j])
            else:
                robot = replace(robot, inner=replace(robot.inner, **{name[len("inner."):]: float(X[b, j])}))
        loads = problem.loads if "loads" not in r else tuple(
            replace(q, force=tuple(r["loads"].force[b, l])) for l, q in enumerate(problem.loads))
        out.append(replace(problem, robot=robot, shape=Shape.from_radians(r["phi"][b], r["theta"][b]),
                           tensions=tuple(r["tensions"][b]), uncertainty=None, loads=loads, **extra))
    return out


# -- Monte Carlo ---------------------------------------------------------------------------
@dataclass
class PayloadDistribution:
    """The payload's distribution from ``samples`` Monte Carlo draws (N; None where unbounded).

    ``*_se`` are Monte Carlo standard errors: of the mean s/sqrt(N); of the std from the
    sample's fourth moment, sqrt((m4 - s^4) / N) / (2 s); of a quantile, half the spread of
    the order statistics N p -+ sqrt(N p (1-p)) (distribution-free); of a probability
    sqrt(p (1-p) / N).

    Attributes
    ----------
    samples, seed : int
        The draws and their seed.
    mean, std : float or None
        N, with ``mean_se`` and ``std_se``.
    quantiles : dict
        ``"5"``, ``"50"``, ``"95"`` -> N, with ``quantiles_se``.
    unbounded_fraction : float
        The share of samples that hold every load.
    probability_holds : float or None
        With a load to hold: the share of samples that hold it, with ``probability_holds_se``.
    weakest_link_fractions : list of dict
        How often each link is the weakest, and by which constraint.
    importance : list of dict
        Per input: Spearman correlation and ``share`` of the payload's rank variance (SRRC^2).
    most_important : str or None
        The input with the largest share.
    predictive : dict or None
        With ``noise_std``: the quantiles of a new measurement, payload plus noise.
    payloads : numpy.ndarray
        (N,) per sample, inf where unbounded.

    Examples
    --------
    >>> import harp_nlp
    >>> from harp_nlp.model.uncertainty import Spec, Uncertainty
    >>> p = harp_nlp.load_problem("problems/straight.yaml")
    >>> friction = Uncertainty((("friction", Spec("normal", 0.58, 0.03)),))
    >>> d = harp_nlp.sample_payload(p, samples=1000, uncertainty=friction)
    >>> d.samples, d.most_important, sorted(d.quantiles)
    (1000, 'friction', ['5', '50', '95'])
    """

    samples: int
    seed: int
    mean: float | None
    mean_se: float | None
    std: float | None
    std_se: float | None
    quantiles: dict[str, float | None]
    quantiles_se: dict[str, float | None]
    unbounded_fraction: float
    weakest_link_fractions: list[dict[str, Any]]   #: how often each (link, binding) is the weakest
    importance: list[dict[str, Any]]
    most_important: str | None
    truncated: dict[str, float]
    uncertainty: dict[str, Any]
    require_payload: float | None = None
    probability_holds: float | None = None
    probability_holds_se: float | None = None
    noise_std: float | None = None
    predictive: dict[str, float | None] | None = None
    payloads: np.ndarray = field(default=None, repr=False)       #: (N,) per sample, inf unbounded
    inputs: np.ndarray = field(default=None, repr=False)         #: (N, d) input values
    input_names: list[str] = field(default_factory=list, repr=False)

    @property
    def load(self) -> float | None:
        """Deprecated: :attr:`require_payload`."""
        deprecated("PayloadDistribution.load", "PayloadDistribution.require_payload")
        return self.require_payload

    @property
    def weakest_links(self) -> list[dict[str, Any]]:
        """Deprecated: :attr:`weakest_link_fractions`."""
        deprecated("PayloadDistribution.weakest_links", "PayloadDistribution.weakest_link_fractions")
        return self.weakest_link_fractions

    def to_dict(self) -> dict[str, Any]:
        out = {k: v for k, v in vars(self).items() if k not in ("payloads", "inputs", "input_names")}
        for k in ("require_payload", "probability_holds", "probability_holds_se"):
            if self.require_payload is None:
                out.pop(k)
        for k in ("noise_std", "predictive"):
            if self.noise_std is None:
                out.pop(k)
        return out


def sample_payload(problem: Problem, samples: int = 10_000, seed: int = 0,
                   require_payload: float | None = None, uncertainty: Uncertainty | None = None,
                   noise_std: float | None = None, *, load: float | None = None) -> PayloadDistribution:
    """Monte Carlo of the payload over the uncertain parameters, each sample solved exactly by the
    batch closed form.

    Parameters
    ----------
    problem : Problem
        The problem.
    samples : int
        Draws, at most ``MAX_SAMPLES``.
    seed : int
        ``numpy.random.default_rng(seed)``: the same seed gives the same result.
    require_payload : float, optional
        N: also the probability that the snake holds it (payload >= require_payload).
    uncertainty : harp_nlp.model.uncertainty.Uncertainty, optional
        Default ``problem.uncertainty``.
    noise_std : float, optional
        N, e.g. a calibration's residual rms: also the ``predictive`` quantiles of a new
        measurement (payload plus Gaussian noise).
    load : float, optional
        The old name of ``require_payload`` (deprecated: it warns once).

    Returns
    -------
    PayloadDistribution
        ``mean``, ``std``, ``quantiles`` (``"5"``, ``"50"``, ``"95"``) with their Monte Carlo
        standard errors, ``probability_holds``, ``weakest_link_fractions``, ``importance``, ``payloads``;
        ``to_dict()`` is the JSON of ``harp-nlp uncertainty``.

    Raises
    ------
    ProblemError
        If nothing is uncertain, or the run is beyond the limits.

    Examples
    --------
    >>> import harp_nlp
    >>> from harp_nlp.model.uncertainty import Spec, Uncertainty
    >>> p = harp_nlp.load_problem("problems/straight.yaml")
    >>> friction = Uncertainty((("friction", Spec("uniform", 0.52, 0.64)),))
    >>> d = harp_nlp.sample_payload(p, samples=2000, uncertainty=friction)
    >>> bool(1.71 < d.quantiles["5"] < d.quantiles["95"] < 2.07), d.samples
    (True, 2000)
    """
    refuse_contacts(problem, "uncertainty", "each sample is solved by the closed-form batch, which has "
                    "no contact forces")
    samples = check.integer(samples, "samples", minimum=2, maximum=MAX_SAMPLES)
    seed = check.integer(seed, "seed", minimum=0)
    if samples * problem.robot.links > MAX_BATCH_JOINTS:
        raise ProblemError(f"{samples} samples x {problem.robot.links} links is more than "
                           f"{MAX_BATCH_JOINTS} joints, the limit of one distribution", key="samples")
    if load is not None:
        deprecated("sample_payload(load=)", "require_payload=")
        require_payload = load if require_payload is None else require_payload
    load = require_payload
    if load is not None:
        load = check.number(load, "require_payload", nonnegative=True)
    if noise_std is not None:
        noise_std = check.number(noise_std, "noise_std", nonnegative=True)
    unc = problem.uncertainty if uncertainty is None else uncertainty
    ins = inputs(problem, unc)
    if samples * max(len(ins), 1) > MAX_SAMPLE_VALUES:         # draws, ranks and regression
        raise ProblemError(f"{samples} samples x {len(ins)} uncertain inputs is more than "
                           f"{MAX_SAMPLE_VALUES} sampled values, the limit of one distribution", key="samples")
    rng = np.random.default_rng(seed)
    X = draw(ins, samples, rng)
    res = evaluate(problem, ins, X)
    p = res["payload"]
    finite = np.isfinite(p)
    stats = _moments(p) if finite.all() else (None, None, None, None)
    xs = np.sort(p)
    q = {str(k): _plain(_quantile(xs, k / 100)) for k in QUANTILES}
    qse = {str(k): _plain(_quantile_se(xs, k / 100)) for k in QUANTILES}
    out = PayloadDistribution(
        samples=samples, seed=seed, mean=stats[0], mean_se=stats[1], std=stats[2], std_se=stats[3],
        quantiles=q, quantiles_se=qse, unbounded_fraction=float(1 - finite.mean()),
        weakest_link_fractions=_weakest(res["weakest_link"], res["binding"]),
        importance=(imp := importance(X, p, ins)),
        most_important=imp[0]["parameter"] if imp and imp[0]["share"] is not None else None,
        truncated={x.name: x.truncated for x in ins if x.truncated > 0},
        uncertainty=unc.to_dict(), payloads=p, inputs=X, input_names=[x.name for x in ins])
    if load is not None:
        h = float((p >= load).mean())
        out.require_payload, out.probability_holds = load, h
        out.probability_holds_se = math.sqrt(h * (1 - h) / samples)
    if noise_std is not None:
        noisy = np.sort(p + noise_std * rng.standard_normal(samples))
        out.noise_std = noise_std
        out.predictive = {str(k): _plain(_quantile(noisy, k / 100)) for k in QUANTILES}
    return out


def _moments(p: np.ndarray) -> tuple[float, float, float, float]:
    N = p.size
    mean = float(p.mean())
    d = p - mean
    var = float(d @ d) / (N - 1)
    std = math.sqrt(var)
    m4 = float(np.mean(d**4))
    std_se = math.sqrt(max(m4 - var**2, 0.0) / N) / (2 * std) if std > 0 else 0.0
    return mean, std / math.sqrt(N), std, std_se


def _quantile(xs: np.ndarray, p: float) -> float:
    """The p-quantile of sorted xs, linear between order statistics (numpy's default); inf
    where it touches an unbounded sample."""
    pos = p * (xs.size - 1)
    lo = int(math.floor(pos))
    g = pos - lo
    hi = min(lo + 1, xs.size - 1)
    if g == 0 or xs[hi] == xs[lo]:
        return float(xs[lo])
    return float(xs[lo] + g * (xs[hi] - xs[lo]))


def _quantile_se(xs: np.ndarray, p: float) -> float:
    """Half the spread of the order statistics N p -+ sqrt(N p (1 - p))."""
    N = xs.size
    w = math.sqrt(N * p * (1 - p))
    lo = max(int(math.floor(N * p - w)), 0)
    hi = min(int(math.ceil(N * p + w)), N - 1)
    return 0.5 * (xs[hi] - xs[lo]) if np.isfinite(xs[hi]) else math.inf


def _plain(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def _weakest(link: np.ndarray, binding: np.ndarray) -> list[dict[str, Any]]:
    """How often each (weakest link, binding) occurs, most frequent first; unbounded samples
    appear as link None, binding "unbounded"."""
    keys = np.char.add(np.char.add(link.astype(str), "|"), binding.astype(str))
    uniq, counts = np.unique(keys, return_counts=True)
    order = np.lexsort((uniq, -counts))
    out = []
    for i in order:
        k, b = uniq[i].split("|", 1)
        out.append({"link": int(k) or None, "binding": b or "unbounded", "fraction": counts[i] / link.size})
    return [{**d, "fraction": float(d["fraction"])} for d in out]


def importance(X: np.ndarray, payload: np.ndarray, ins: list[Input]) -> list[dict[str, Any]]:
    """Which parameter matters most, by rank statistics (robust to the payload's nonlinearity
    and to unbounded samples, which rank highest).

    Per input the Spearman rank correlation with the payload; per parameter its ``share``: the
    sum of its inputs' squared standardised rank regression coefficients (SRRC), i.e. the part of
    the payload's rank variance a monotone additive model gives it (the inputs are drawn
    independently). ``r2`` of that model says how much it explains. Sorted by share.
    """
    from scipy.stats import rankdata

    N = X.shape[0]
    rp = rankdata(payload)
    rp = rp - rp.mean()
    rx = rankdata(X, axis=0) - (N + 1) / 2
    sx = np.sqrt((rx**2).sum(axis=0))
    sp = math.sqrt(float(rp @ rp))
    live = sx > 0
    groups: dict[str, list[int]] = {}
    for j, x in enumerate(ins):
        groups.setdefault(x.group, []).append(j)
    if sp == 0 or not live.any():
        return [{"parameter": g, "share": None, "spearman": {ins[j].name: None for j in js}, "r2": None}
                for g, js in groups.items()]
    rho = np.where(live, (rx.T @ rp) / np.where(live, sx, 1.0) / sp, np.nan)
    Z = rx[:, live] / sx[live]
    beta_live, *_ = np.linalg.lstsq(Z, rp / sp, rcond=None)
    beta = np.zeros(len(ins))
    beta[live] = beta_live
    r2 = float(1 - np.sum((rp / sp - Z @ beta_live) ** 2))
    out = [{"parameter": g, "share": float(np.sum(beta[js] ** 2)),
            "spearman": {ins[j].name: (None if np.isnan(rho[j]) else float(rho[j])) for j in js},
            "r2": r2} for g, js in groups.items()]
    return sorted(out, key=lambda d: -d["share"])


# -- calibration -> friction ---------------------------------------------------------------
@dataclass(frozen=True)
class CalibratedFriction:
    """What ``calibrate --json`` says of friction: mean, 1-sigma and the fit's residual rms."""

    spec: Spec
    rms: float | None
    file: str


def friction_from_calibration(path: str | os.PathLike) -> CalibratedFriction:
    """The friction distribution normal(friction, friction_std) of ``calibrate --json``'s output
    (the estimate and its standard error), and the fit's residual rms (N) if given."""
    file = str(path)
    text = read_text(path)
    try:
        data = json.loads(text)
    except json.JSONDecodeError as e:
        raise ProblemError(f"not JSON (line {e.lineno}, column {e.colno}: {e.msg}); expected the "
                           "output of harp-nlp calibrate --json", file=file) from None
    if not isinstance(data, dict):
        raise ProblemError("expected a JSON object (the output of harp-nlp calibrate --json)", file=file)
    try:
        for k in ("friction", "friction_std"):
            if k not in data:
                raise ProblemError("missing (the output of harp-nlp calibrate --json has it)", key=k)
        mu = check.number(data["friction"], "friction", positive=True)
        std = check.number(data["friction_std"], "friction_std", nonnegative=True)
        rms = check.number(data["rms"], "rms", nonnegative=True) if data.get("rms") is not None else None
    except ProblemError as e:
        raise e.with_file(file) from None
    return CalibratedFriction(Spec("normal", mu, std), rms, file)


# -- guaranteed payload --------------------------------------------------------------------
@dataclass
class GuaranteedPayload:
    """The least payload over the box of the bounded parameters, and where it is attained.

    Attributes
    ----------
    payload : float or None
        N, the closed form's value at the minimiser (the certificate); None if unbounded.
    weakest_link, binding
        Where and how the snake slips there.
    parameters : dict
        Input -> value at the minimiser.
    at_bound : dict
        Input -> ``"lo"`` or ``"hi"``, for the inputs on a face of the box.
    box : dict
        Input -> [lo, hi].
    sampled_minimum : float or None
        N, the best of the optimiser's start points.
    evaluations : int
        Closed-form evaluations.
    fixed_by_monotonicity : list of str
        Inputs set to their lower bound without search (the payload never decreases with them).

    Examples
    --------
    >>> import harp_nlp
    >>> from harp_nlp.model.uncertainty import Spec, Uncertainty
    >>> p = harp_nlp.load_problem("problems/straight.yaml")
    >>> g = harp_nlp.guarantee_payload(p, Uncertainty((("friction", Spec("interval", 0.52, 0.64)),)))
    >>> g.at_bound, g.fixed_by_monotonicity
    ({'friction': 'lo'}, ['friction'])
    """

    payload: float | None
    weakest_link: int | None
    binding: str | None
    parameters: dict[str, float]
    at_bound: dict[str, str]
    box: dict[str, list[float]]
    sampled_minimum: float | None
    evaluations: int
    fixed_by_monotonicity: list[str]

    def to_dict(self) -> dict[str, Any]:
        return dict(vars(self))


def guarantee_payload(problem: Problem, uncertainty: Uncertainty | None = None, starts: int = 2,
                      candidates: int = 1024, seed: int = 0) -> GuaranteedPayload:
    """The least payload over the box of the bounded parameters (``uniform`` and ``interval``
    specs), found by optimisation, not by sampling.

    ``candidates`` scrambled Sobol points (seeded) and, for up to 10 free inputs, every vertex
    are scored; projected L-BFGS-B (scipy) runs from the ``starts`` best, with central-difference
    gradients batched in one closed-form call; then the face of the box that lowers the payload
    most is taken while any does. ``friction`` and ``ring_radius`` sit at their lower bounds: the
    payload never decreases with them (docs/guide/uncertainty.md). The reported payload is the
    closed form's at the minimiser.

    Parameters
    ----------
    problem : Problem
        The problem.
    uncertainty : harp_nlp.model.uncertainty.Uncertainty, optional
        Default ``problem.uncertainty``.
    starts : int
        Local searches.
    candidates : int
        Sobol points scored first.
    seed : int
        The Sobol points' seed.

    Returns
    -------
    GuaranteedPayload
        ``payload`` (N), ``parameters`` (the minimiser), ``at_bound`` (the inputs on a face),
        ``weakest_link``, ``binding``.

    Raises
    ------
    ProblemError
        If a spec is ``normal`` (no box), or the box is beyond ``MAX_BOX_DIMENSIONS``.

    Examples
    --------
    >>> import harp_nlp
    >>> from harp_nlp.model.uncertainty import Spec, Uncertainty
    >>> p = harp_nlp.load_problem("problems/straight.yaml")
    >>> friction = Uncertainty((("friction", Spec("interval", 0.52, 0.64)),))
    >>> g = harp_nlp.guarantee_payload(p, friction)
    >>> round(g.payload, 4), g.parameters
    (1.7117, {'friction': 0.52})
    """
    refuse_contacts(problem, "uncertainty", "the guarantee searches the box by the closed-form batch, "
                    "which has no contact forces")
    starts = check.integer(starts, "starts", minimum=1, maximum=64)
    candidates = check.integer(candidates, "candidates", minimum=1, maximum=1 << 16)
    unc = problem.uncertainty if uncertainty is None else uncertainty
    ins = inputs(problem, unc)
    for x in ins:
        if not x.spec.bounded:
            raise ProblemError("a normal distribution has no bounded range: the guaranteed payload "
                               "needs {interval: [lo, hi]} or {uniform: [lo, hi]}", key=f"uncertainty.{x.group}")
    check_box_size(len(ins), problem.robot.links)
    from scipy.optimize import minimize
    from scipy.stats import qmc

    lo = np.array([x.range[0] for x in ins], dtype=float)
    hi = np.array([x.range[1] for x in ins], dtype=float)
    # worst tendon state: the boxes of docs/model.md §8.3 nest as mu_t grows, so the least
    # payload over a mu_t interval is at its upper end
    at_hi = np.array([x.group == "tendon_friction" and problem.tendon_state == WORST for x in ins], dtype=bool)
    monotone = [x.name for x, h, l, up in zip(ins, hi, lo, at_hi) if (x.group in MONOTONE or up) and h > l]
    free = np.array([(h > l) and x.group not in MONOTONE and not up for x, l, h, up in zip(ins, lo, hi, at_hi)],
                    dtype=bool)
    d = int(free.sum())
    count = [0]
    start = np.where(at_hi, hi, lo)

    def values(U: np.ndarray) -> np.ndarray:             # unit box of the free inputs -> X
        X = np.tile(start, (U.shape[0], 1))
        X[:, free] = lo[free] + U * (hi[free] - lo[free])
        return X

    def f(U: np.ndarray) -> np.ndarray:
        count[0] += U.shape[0]
        return evaluate(problem, ins, values(U))["payload"]

    if d == 0:
        best = np.zeros((1, 0))
        sampled = None
    else:
        U = qmc.Sobol(d, scramble=True, seed=seed).random(candidates)
        if d <= 10:
            U = np.vstack([U, (np.arange(2**d)[:, None] >> np.arange(d) & 1).astype(float)])
        U = np.vstack([U, np.full((1, d), 0.5)])
        P = f(U)
        sampled = float(P.min())
        big = float(np.max(P[np.isfinite(P)], initial=1.0)) * 10 + 1.0
        order = np.argsort(P, kind="stable")
        finals = []
        h = 1e-6
        for u0 in U[order[:starts]]:
            def fun(u: np.ndarray) -> tuple[float, np.ndarray]:
                E = np.eye(d) * h
                up, dn = np.clip(u + E, 0, 1), np.clip(u - E, 0, 1)
                v = f(np.vstack([u[None], up, dn]))
                v = np.where(np.isfinite(v), v, big)
                step = (up - dn).diagonal()
                return float(v[0]), (v[1:d + 1] - v[d + 1:]) / np.where(step > 0, step, 1.0)
            r = minimize(fun, u0, jac=True, method="L-BFGS-B", bounds=[(0.0, 1.0)] * d,
                         options={"ftol": 1e-12, "gtol": 1e-10, "maxiter": 200, "maxfun": 400})
            finals.append(_to_faces(np.clip(r.x, 0, 1), f))
        best = min(finals, key=lambda t: t[1])[0][None]
    X = values(best)
    cert = evaluate(problem, ins, X)
    count[0] += 1
    payload = float(cert["payload"][0])
    at_bound = {}
    for j, x in enumerate(ins):
        if hi[j] > lo[j]:
            if X[0, j] == lo[j]:
                at_bound[x.name] = "lo"
            elif X[0, j] == hi[j]:
                at_bound[x.name] = "hi"
    bounded = math.isfinite(payload)
    return GuaranteedPayload(
        payload=payload if bounded else None,
        weakest_link=int(cert["weakest_link"][0]) if bounded else None,
        binding=str(cert["binding"][0]) if bounded else None,
        parameters={x.name: float(X[0, j]) for j, x in enumerate(ins)},
        at_bound=at_bound, box={x.name: [float(lo[j]), float(hi[j])] for j, x in enumerate(ins)},
        sampled_minimum=sampled if sampled is None or math.isfinite(sampled) else None,
        evaluations=count[0], fixed_by_monotonicity=monotone)


def check_box_size(inputs: int, links: int) -> None:
    """ProblemError if a box of ``inputs`` dimensions on ``links`` links is beyond the limits."""
    if inputs > MAX_BOX_DIMENSIONS or inputs * links > MAX_BOX_JOINTS:
        raise ProblemError(f"{inputs} uncertain inputs x {links} links is beyond the limits of one guaranteed "
                           f"payload ({MAX_BOX_DIMENSIONS} inputs, {MAX_BOX_JOINTS} inputs x links)",
                           key="uncertainty")


def _to_faces(u: np.ndarray, f) -> tuple[np.ndarray, float]:
    """From u, move one coordinate at a time to the face (0 or 1) that lowers the payload most,
    while one does (a payload minimal on a face or vertex gets that face's exact value)."""
    best = float(f(u[None])[0])
    for _ in range(u.size):
        trial = np.repeat(u[None], 2 * u.size, axis=0)
        idx = np.arange(u.size)
        trial[idx, idx] = 0.0
        trial[u.size + idx, idx] = 1.0
        v = f(trial)
        k = int(np.argmin(v))
        if not v[k] < best:
            break
        u, best = trial[k], float(v[k])
    return u, best


#: The old name of :func:`sample_payload` (harp_nlp.deprecations): ``harp_nlp.payload_distribution`` warns; this
#: module-level one stays silent for code written against it, until the next release.
payload_distribution = sample_payload


#: The old name of :func:`guarantee_payload` (harp_nlp.deprecations): ``harp_nlp.guaranteed_payload`` warns; this
#: module-level one stays silent for code written against it, until the next release.
guaranteed_payload = guarantee_payload
