"""Payload sensitivities for planners: d payload / d (T_k, mu_f, phi_i, theta_i) at the weakest link.

The payload F* of a joint depends on the parameters only through that joint's wrench pieces
W = (F0, F1, M0, M1, x_{i-1}) (docs/model.md §3) and on mu_f (and mu_m = mu_f r_c). So

    dF*/d(theta) = dW/d(theta) . dF*/dW,

with dW/d(theta) by complex-step differentiation of :func:`joint_wrenches` (exact to rounding)
and dF*/dW from one of two independent routes:

- ``method="nlp"``: the NLP's parametric sensitivity (CasADi's ``lam_p``, minus the derivative
  of the optimal objective with respect to the parameter vector), by the envelope theorem;
- ``method="closed-form"``: implicit differentiation of the binding margin g(F, W) = 0 of
  docs/model.md §4 (the force quartic, the torsion quadratic, the rim condition, or the zero-force
  point), dF* = -dg/dW / dg/dF, with complex-step partial derivatives.

The derivative is that of the weakest link's payload, which is the snake's payload wherever
the weakest link and its binding constraint do not change.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..model.contact import FORCE_SLIP, LIFT_OFF, TORSION_SLIP, dot, normal_force_squared
from ..errors import ProblemError, SolverError
from ..options import Options
from ..model.problem import Problem, expect_problem
from ..solvers.result import SOLVED
from ..model.robot import Robot
from ..solvers.solve import solve
from ..model.wrench import JointWrench, joint_wrenches, wraps_of

_H = 1e-30                      # complex step


@dataclass
class Sensitivity:
    """Derivatives of the weakest link's payload, N per unit of each parameter.

    Attributes
    ----------
    method : str
        ``nlp`` (the NLP's parametric sensitivity) or ``closed-form`` (implicit differentiation).
    link : int
        The weakest link, whose payload is differentiated.
    payload : float
        Its payload, N.
    binding : str
        Its binding constraint.
    d_tensions : numpy.ndarray
        d payload / d T_k, (K,), N/N.
    d_friction : float
        d payload / d mu_f, N.
    d_phi, d_theta : numpy.ndarray
        d payload / d phi_i and d theta_i, (n,), N/rad.

    Examples
    --------
    >>> import harp_nlp
    >>> s = harp_nlp.differentiate_payload(harp_nlp.load_problem("problems/straight.yaml"), "closed-form")
    >>> s.link, [round(float(x), 4) for x in s.d_tensions]
    (1, [-0.0104, 0.0333, 0.0333])
    """

    method: str
    link: int                    #: the weakest link (1-based)
    payload: float               #: N
    binding: str
    d_tensions: np.ndarray       #: dP/dT_k, (K,), N/N
    d_friction: float            #: dP/dmu_f, N
    d_phi: np.ndarray            #: dP/dphi_i, (n,), N/rad
    d_theta: np.ndarray          #: dP/dtheta_i, (n,), N/rad
    d_tendon_friction: float | None = None   #: dP/dmu_t, N (docs/model.md §8); None: undefined

    def to_dict(self) -> dict[str, Any]:
        """The JSON form: the same names as the attributes."""
        return {"method": self.method, "link": self.link, "payload": self.payload,
                "binding": self.binding, "d_tensions": self.d_tensions.tolist(),
                "d_friction": self.d_friction, "d_phi": self.d_phi.tolist(), "d_theta": self.d_theta.tolist(),
                "d_tendon_friction": self.d_tendon_friction}


class _Friction:
    """``robot`` with another (complex) tendon friction, for a complex step in mu_t."""

    def __init__(self, robot: Robot, mu: Any):
        self._robot, self.tendon_friction = robot, mu

    def __getattr__(self, name: str) -> Any:
        return getattr(self._robot, name)


def tension_exponents(problem: Problem, wrench: JointWrench) -> np.ndarray | None:
    """s_{k,i} with T_{k,i} = T_k exp(s mu_t W_{k,i}) (docs/model.md §8): -1 pulled, +1 released,
    and in ``worst`` where in its box the search put each tension (log(T*/T) / (mu_t W), 0 where
    W = 0); None without tendon friction."""
    t = wrench.tendons
    mu = problem.robot.tendon_friction
    if t is None or mu == 0:
        return None
    T = np.asarray(problem.tensions, dtype=float)[None, :]
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.log(t.tensions / T) / (mu * t.wraps)
    return np.where((t.wraps > 0) & (T > 0), np.clip(s, -1.0, 1.0), 0.0)


def wrench_jacobian(problem: Problem, joint: int, wrench: JointWrench | None = None) -> np.ndarray:
    """dW/d(T_1..T_K, phi_1..phi_n, theta_1..theta_n, mu_t) of joint ``joint`` (0-based):
    (K+2n+1, 15). With tendon friction the segment tensions T_k exp(s mu_t W_{k,i}(phi, theta))
    are differentiated at fixed exponents s (:func:`tension_exponents`; in ``worst``, the box
    search's point: where it lies at a vertex, as that vertex moves with mu_t)."""
    K, n = problem.robot.tendons, problem.robot.links
    P = K + 2 * n
    eye = 1j * _H * np.eye(P)
    T = np.asarray(problem.tensions) + eye[:, :K]
    phi = problem.shape.phi + eye[:, K:K + n]
    theta = problem.shape.theta + eye[:, K + n:]
    args = (problem.load_direction, problem.gravity, problem.load_point)
    wrench = problem.wrenches() if wrench is None else wrench
    s = tension_exponents(problem, wrench)
    mu = problem.robot.tendon_friction
    if s is None:
        w = joint_wrenches(problem.robot, phi, theta, T, *args)
        s = {"pulled": -1.0, "released": 1.0}.get(problem.tendon_state, np.nan)
    else:
        seg = T[:, None, :] * np.exp(s * mu * wraps_of(problem.robot, phi, theta))
        w = joint_wrenches(problem.robot, phi, theta, T, *args, segment_tensions=seg)
    # d/dmu_t: a complex step in mu_t at the problem's shape and tensions
    T0 = np.asarray(problem.tensions, dtype=float)
    m = mu + 1j * _H
    W0 = wraps_of(problem.robot, problem.shape.phi, problem.shape.theta)
    w_mu = joint_wrenches(_Friction(problem.robot, m), problem.shape.phi, problem.shape.theta, T0 + 0j,
                          *args, segment_tensions=T0 * np.exp(s * m * W0))
    return np.vstack([_pieces(w, joint).imag / _H, _pieces(w_mu, joint).imag[None] / _H])


def differentiate_payload(problem: Problem, method: str = "nlp", options: Options = Options(),
                          result: Any = None) -> Sensitivity:
    """d payload / d (tensions, friction, joint angles) at the weakest link.

    From the NLP's parametric sensitivity (CasADi's ``lam_p``, by the envelope theorem) or by
    implicit differentiation of the closed form's binding margin; both chain with the wrench's
    Jacobian, exact by complex step.

    Parameters
    ----------
    problem : Problem
        The problem.
    method : {"nlp", "closed-form"}
        Where the derivatives come from.
    options : Options
        Solver options.
    result : Result, optional
        The problem's solve result, if at hand (it only names the weakest link).

    Returns
    -------
    Sensitivity
        The derivatives.

    Raises
    ------
    ProblemError
        If ``problem`` is not a :class:`Problem`, or ``method`` is neither.
    SolverError
        If the weakest link holds nothing (unbounded, zero or failed).

    Examples
    --------
    >>> import harp_nlp
    >>> s = harp_nlp.differentiate_payload(harp_nlp.load_problem("problems/straight.yaml"), "closed-form")
    >>> round(float(s.d_tensions[0]), 4)       # slackening the bottom tendon raises the payload
    -0.0104
    """
    from ..model.body_contacts import refuse_contacts

    problem = expect_problem(problem)
    refuse_contacts(problem, "differentiate_payload (solve --sensitivities)", "the derivative of the whole-snake program "
                    "is not built")
    if result is None:
        result = solve(problem, "closed-form" if method == "closed-form" else "nlp", options)
    link = result.weakest
    if link is None or link.status != SOLVED:
        why = "unbounded" if link is None else link.status
        raise SolverError(f"no payload sensitivity: the weakest joint's payload is {why}")
    j = link.link - 1
    from ..solvers.solve import problem_wrenches
    full = problem_wrenches(problem, options)
    w = full.joint(j)
    if bool(w.homogeneous()) or not link.payload > 0:
        raise SolverError("no payload sensitivity: the weakest joint holds no load (payload 0"
                          + (", no unloaded wrench)" if bool(w.homogeneous()) else ")"))
    if method == "nlp":
        from ..solvers.nlp import PayloadNLP
        payload, dW, dmu = PayloadNLP.shared(options).gradient(w, problem.robot)
    elif method == "closed-form":
        payload, (dW, dmu) = link.payload, _implicit(w, problem.robot, link.payload, link.binding,
                                                     link.F_N)
    else:
        raise ProblemError(f"sensitivities come from 'nlp' or 'closed-form', not '{method}'", key="method")
    d = wrench_jacobian(problem, j, full) @ dW
    K, n = problem.robot.tendons, problem.robot.links
    dmu_t = float(d[-1])
    return Sensitivity(method, link.link, float(payload), str(link.binding), d[:K], float(dmu),
                       d[K:K + n], d[K + n:-1], None if not np.isfinite(dmu_t) else dmu_t)


def _pieces(w: JointWrench, joint: int) -> np.ndarray:
    return np.concatenate([w.F0[..., joint, :], w.F1[..., joint, :], w.M0[..., joint, :],
                           w.M1[..., joint, :], w.axis[..., joint, :]], axis=-1)


def margin(load: Any, W: np.ndarray, mu_f: Any, mu_m: Any, contact_radius: float,
           binding: str, lifted: bool = False) -> np.ndarray:
    """The binding margin g(F, W) of docs/model.md §4 in SI units, analytic (complex-safe).

    FORCE_SLIP: mu^2 r_o^2 FF^2 - (1 + mu^2) MM FF + (1 + mu^2)^2 FM^2;
    TORSION_SLIP: r_o^2 FF - MM + (mu_m - r_o^2 / mu_m) |FM|;
    LIFT_OFF through the rim: -r_o v (F.e) - F_N ((M x F).e) - FM (M.e) / r_o (the sign of n.e);
    LIFT_OFF where the force vanishes (``lifted``): d|F|^2/dF / 2 = F.F1.
    """
    F0, F1, M0, M1, e = (W[..., 3 * k:3 * k + 3] for k in range(5))
    F, M = F0 + load[..., None] * F1, M0 + load[..., None] * M1
    FF, MM, FM, ro = dot(F, F), dot(M, M), dot(F, M), contact_radius
    if binding == FORCE_SLIP:
        return mu_f**2 * ro**2 * FF**2 - (1 + mu_f**2) * MM * FF + (1 + mu_f**2) ** 2 * FM**2
    if binding == TORSION_SLIP:
        return ro**2 * FF - MM + (mu_m - ro**2 / mu_m) * FM * np.sign(FM.real)
    if binding == LIFT_OFF and lifted:
        return dot(F, F1)
    v = normal_force_squared(FF, MM, FM, ro)[0]
    return -ro * v * dot(F, e) - np.sqrt(v) * dot(np.cross(M, F), e) - FM * dot(M, e) / ro


def _implicit(w: JointWrench, robot: Robot, payload: float, binding: str, FN: float
              ) -> tuple[np.ndarray, float]:
    """dF*/dW (15,) and dF*/dmu_f by implicit differentiation of the binding margin."""
    W = np.concatenate([w.F0, w.F1, w.M0, w.M1, w.axis])
    lifted = binding == LIFT_OFF and FN <= 1e-6 * float(w.scale(robot.contact_radius))
    rc, mu = robot.ring_radius, robot.friction
    g = lambda F, Wc, m: margin(F, Wc, m, m * rc, robot.contact_radius, binding, lifted)  # noqa: E731
    step = 1j * _H
    dg_dF = g(np.array(payload + step), W, mu).imag / _H
    dg_dW = g(np.full(15, payload), W + step * np.eye(15), mu).imag / _H
    dg_dmu = g(np.array(payload), W, mu + step).imag / _H
    if lifted:
        dg_dmu = 0.0
    return -dg_dW / dg_dF, float(-dg_dmu / dg_dF)


#: The old name of :func:`differentiate_payload` (harp_nlp.deprecations): ``harp_nlp.sensitivities`` warns; this
#: module-level one stays silent for code written against it, until the next release.
sensitivities = differentiate_payload
