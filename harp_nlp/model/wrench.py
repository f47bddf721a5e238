"""The wrench on the distal sub-chain at each joint, eqs. (6)-(11) corrected (docs/model.md §3).

Cutting the snake at joint i and keeping links i..n as one free body, the wrench about the
rotation centre c = O_{i-1} is affine in the load magnitude F:

    F_i(F) = F0_i + F F1_i,     M_i(F) = M0_i + F M1_i.

Errata applied: tendons pull, tau = T (b - a)/|b - a| from the entry point a = p_{i,k} toward
the exit point b = p'_{i-1,k} (the paper's (6), (8) have the sign reversed); gravity is summed
over links i..n only (the paper's (9)-(11) sum over 1..n).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .kinematics import _real_or_complex, link_frames, tendon_points, to_world
from .loads import BodyLoads, apply, force_map, known_wrench
from .robot import Robot
from .tendons import PULLED, RELEASED, TENDON_STATES, WORST, tendon_wraps
from .tendons import segment_tensions as segment_tensions_of


#: The wrench scale's floor, relative to the snake's largest unloaded wrench: the model is
#: positively homogeneous (every force times lambda scales the payload by lambda; every length
#: times lambda leaves it unchanged), so no floor in newtons is scale-free. Only an exactly
#: vanishing unloaded wrench makes a joint homogeneous in the load (:meth:`JointWrench.homogeneous`).
RELATIVE_FLOOR = 1e-12


@dataclass(frozen=True, eq=False)
class TendonLoads:
    """The tendons' share of the joint wrenches with tendon friction (docs/model.md §8), arrays
    over the joints' leading axes (..., n): ``tensions`` T_{k,i} of the segment crossing each
    joint and ``wraps`` W_{k,i} (rad), (..., n, K); ``state`` one of ``TENDON_STATES``;
    ``friction`` mu_t per joint (..., n).

    In ``worst`` before the box search (``resolved`` False) ``tensions`` are the box's lower
    ends (pulled) and ``upper`` its upper ends (released); ``unit_force``/``unit_moment``
    (..., n, K, 3) are each segment's force and moment about c per newton of tension, and
    ``rest_force``/``rest_moment`` (..., n, 3) the rest of the unloaded wrench (gravity), so
    that F0(T) = rest_force + sum_k T_k unit_force_k (and M0 alike) for any segment tensions.
    """

    tensions: np.ndarray
    wraps: np.ndarray
    friction: np.ndarray
    state: str = PULLED
    resolved: bool = True
    upper: np.ndarray | None = None
    unit_force: np.ndarray | None = None
    unit_moment: np.ndarray | None = None
    rest_force: np.ndarray | None = None
    rest_moment: np.ndarray | None = None

    _CORE = {"tensions": 1, "wraps": 1, "friction": 0, "upper": 1, "unit_force": 2,
             "unit_moment": 2, "rest_force": 1, "rest_moment": 1}

    def map(self, fn) -> "TendonLoads":
        """Apply ``fn(array, core)`` to every array (``core``: its per-joint rank)."""
        new = {k: None if getattr(self, k) is None else fn(getattr(self, k), c) for k, c in self._CORE.items()}
        return TendonLoads(state=self.state, resolved=self.resolved, **new)

    def wrench_at(self, T: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(F0, M0) with segment tensions ``T`` (..., n, K) (needs the unit parts)."""
        return (self.rest_force + (T[..., None] * self.unit_force).sum(axis=-2),
                self.rest_moment + (T[..., None] * self.unit_moment).sum(axis=-2))


@dataclass(frozen=True, eq=False)
class JointWrench:
    """F0, F1, M0, M1 of every joint: the wrench at joint i is F0 + F F1, M0 + F M1 (§3).

    World frame, shape (..., n, 3); N and N m. Made by :func:`compute_joint_wrenches` and
    :meth:`Problem.wrenches`.

    Attributes
    ----------
    F0, M0 : numpy.ndarray
        The unloaded wrench (tendons and link weights), (..., n, 3).
    F1, M1 : numpy.ndarray
        The wrench of a unit load along the load direction, (..., n, 3).
    frame : numpy.ndarray
        The world rotation of link i-1, (..., n, 3, 3): the frame the paper's contact angles
        alpha, beta, gamma are read in (eq. 12), and whose x-axis is the axis of joint i's socket
        (the lift-off test, docs/model.md §4.3).
    reference : numpy.ndarray or None
        The largest unloaded wrench of each snake, the floor of the joints' scales (§6).

    Examples
    --------
    >>> import harp_nlp
    >>> w = harp_nlp.load_problem("problems/straight.yaml").wrenches()
    >>> w.F0.shape, w.frame.shape
    ((20, 3), (20, 3, 3))
    """

    F0: np.ndarray
    F1: np.ndarray
    M0: np.ndarray
    M1: np.ndarray
    frame: np.ndarray
    #: the snake's largest unloaded wrench as a force, max_j max(|F0_j|, |M0_j|/r_o), repeated
    #: for each joint (..., n); None: computed from these joints (see :meth:`scale`)
    reference: np.ndarray | None = None
    #: the segment tensions and wraps (docs/model.md §8); None: the tensions of the problem,
    #: unchanged along the tendons (no tendon friction)
    tendons: TendonLoads | None = None

    @property
    def axis(self) -> np.ndarray:
        """x-axis of link i-1, world frame, (..., n, 3)."""
        return self.frame[..., :, 0]

    def at(self, load: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """(F_i, M_i) at load magnitude ``load`` (broadcast against the joint axis)."""
        load = np.asarray(load, dtype=float)[..., None]
        return self.F0 + load * self.F1, self.M0 + load * self.M1

    @property
    def joints(self) -> int:
        return self.F0.shape[-2]

    def unloaded(self, contact_radius: float | np.ndarray) -> np.ndarray:
        """max(|F0|, |M0|/r_o) per joint (N): the size of each joint's unloaded wrench."""
        return np.maximum(np.linalg.norm(self.F0, axis=-1),
                          np.linalg.norm(self.M0, axis=-1) / contact_radius)

    def scale(self, contact_radius: float | np.ndarray) -> np.ndarray:
        """The force that sizes each joint's wrench, f_s (N): its unloaded wrench
        (:meth:`unloaded`), at least :data:`RELATIVE_FLOOR` times the snake's largest
        (:attr:`reference`). Where the whole snake has no unloaded wrench, every joint is
        homogeneous and its answer (0 or unbounded) is the same at any scale: 1 N."""
        own = self.unloaded(contact_radius)
        ref = self.reference
        if ref is None:
            ref = own.max(axis=-1, keepdims=True) if own.ndim else own
        f = np.maximum(own, RELATIVE_FLOOR * ref)
        return np.where(f > 0, f, 1.0)

    def referenced(self, contact_radius: float | np.ndarray) -> "JointWrench":
        """This wrench with :attr:`reference` set (from its own joints if it had none), so that
        subsets of its joints keep the snake's scale floor."""
        if self.reference is not None:
            return self
        own = self.unloaded(contact_radius)
        ref = np.broadcast_to(own.max(axis=-1, keepdims=True), own.shape) if own.ndim else own
        return JointWrench(self.F0, self.F1, self.M0, self.M1, self.frame, reference=ref, tendons=self.tendons)

    def with_segment_tensions(self, T: np.ndarray) -> "JointWrench":
        """This wrench with the segment tensions ``T`` (..., n, K) in place of its own (a
        ``worst`` wrench's box search; the scale floor :attr:`reference` is kept)."""
        t = self.tendons
        F0, M0 = t.wrench_at(T)
        loads = TendonLoads(T, t.wraps, t.friction, t.state, True)
        return JointWrench(F0, self.F1, M0, self.M1, self.frame, self.reference, loads)

    def flat(self) -> "JointWrench":
        """The first two leading axes (problems, joints) merged into one."""
        return self._map(lambda a, core: a.reshape((-1,) + a.shape[2:]))

    def unreached(self) -> np.ndarray:
        """Joints the payload does not reach (F1 = M1 = 0: beyond ``load.link``, docs/model.md
        §3.1): their wrench does not depend on the load, so they hold every load or none."""
        return ~(self.F1 != 0).any(axis=-1) & ~(self.M1 != 0).any(axis=-1)

    def homogeneous(self) -> np.ndarray:
        """Joints whose unloaded wrench vanishes exactly (F0 = M0 = 0): their contact problem
        is homogeneous in the load, so they hold every load or none (docs/model.md §5)."""
        return ~(self.F0 != 0).any(axis=-1) & ~(self.M0 != 0).any(axis=-1)

    def _map(self, fn) -> "JointWrench":
        """Apply ``fn(array, core)`` to every array; ``core`` is its per-joint rank (0, 1 or 2)."""
        return JointWrench(*(fn(a, 2 if a is self.frame else 1)
                             for a in (self.F0, self.F1, self.M0, self.M1, self.frame)),
                           reference=None if self.reference is None else fn(self.reference, 0),
                           tendons=None if self.tendons is None else self.tendons.map(fn))

    def __getitem__(self, index) -> "JointWrench":
        """Index the leading (batch and joint) axes: ``w[rows, cols]``, ``w[mask]``."""
        return self._map(lambda a, core: a[index])

    def take(self, joints: np.ndarray) -> "JointWrench":
        """The joints at 0-based indices ``joints`` along the joint axis."""
        return self._map(lambda a, core: np.take(a, joints, axis=a.ndim - core - 1))

    def joint(self, i: int) -> "JointWrench":
        """Joint ``i`` (0-based) alone, batch axes kept: arrays (..., 3)."""
        return self._map(lambda a, core: np.take(a, i, axis=a.ndim - core - 1))

    def expand(self, axis: int = 0) -> "JointWrench":
        """A new length-1 axis at position ``axis`` of the leading axes (-1: just before the
        per-joint data), so that loads of another shape broadcast against the joints."""
        return self._map(lambda a, core: np.expand_dims(a, axis if axis >= 0 else a.ndim - core + axis + 1))


def _tendon_ends(robot: Robot, phi: np.ndarray, theta: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Link frames (..., n+1, 3, 3), origins (..., n+1, 3), and the ends of every segment
    crossing a joint, world: link i's entry p_{i,k} and link i-1's exit p'_{i-1,k}, (..., n, K, 3)."""
    rot, org = link_frames(phi, theta, robot.link_length)          # (..., n+1, 3, 3), (..., n+1, 3)
    entry, exit_ = tendon_points(robot)
    a = to_world(rot[..., 1:, :, :], org[..., 1:, :], entry)       # p_{i,k}, (..., n, K, 3)
    b = to_world(rot[..., :-1, :, :], org[..., :-1, :], exit_)     # p'_{i-1,k}
    return rot, org, a, b


def wraps_of(robot: Robot, phi: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """W_{k,i} (rad), (..., n, K), of a shape (docs/model.md §8.2), whatever the friction."""
    rot, _, a, b = _tendon_ends(robot, _real_or_complex(phi), theta)
    return tendon_wraps(a, b, rot)


def joint_wrenches(robot: Robot, phi: np.ndarray, theta: np.ndarray, tensions: np.ndarray,
                   direction: np.ndarray, gravity: np.ndarray = (0.0, 0.0, -9.81),
                   load_point: np.ndarray = (0.0, 0.0, 0.0), tendon_state: str = PULLED,
                   segment_tensions: np.ndarray | None = None, load_link: int | None = None,
                   loads: BodyLoads | None = None) -> JointWrench:
    """The affine joint wrenches of docs/model.md §3 (eqs. 6-11, corrected), vectorised over
    leading batch axes, with the segment tensions of §8 where ``robot.tendon_friction`` > 0.

    With ``robot.tendon_friction == 0`` and no ``segment_tensions`` this is exactly the
    frictionless wrench (the same operations).

    Analytic in every input: complex inputs give complex-step derivatives.

    Parameters
    ----------
    robot : Robot or harp_nlp.model.batch.RobotBatch
        The robot; a ``RobotBatch`` has arrays that run over the batch axes (one robot per problem).
    phi, theta : numpy.ndarray
        Joint angles, (..., n), rad (eq. 4).
    tensions : numpy.ndarray
        T_k, (..., K), N.
    direction : numpy.ndarray
        The load's unit direction, (..., 3), world frame.
    gravity : numpy.ndarray, optional
        (..., 3), m/s^2; default [0, 0, -9.81].
    load_point : numpy.ndarray, optional
        Where the load acts, (..., 3), m, in link ``load_link``'s frame; default its origin.
    tendon_state : {"pulled", "released", "worst"}
        With ``robot.tendon_friction`` > 0 (docs/model.md §8): the segment tensions
        T_{k,i} = T_k exp(-/+ mu_t W_{k,i}) of ``pulled`` or ``released``, or ``worst``: the pulled
        wrench with the tension box of §8.4 attached, which the solvers search.
    segment_tensions : numpy.ndarray, optional
        (..., n, K) N, given tensions of the segment crossing each joint (then ``tensions`` and the
        state only label the result).
    load_link : int, optional
        The link the payload acts on, 1..n (docs/model.md §3.1); default n, the distal link. The
        joints beyond it get F1 = M1 = 0.
    loads : harp_nlp.model.loads.BodyLoads, optional
        Known point loads (§3.1), added to F0 and M0 of every joint they reach.

    Returns
    -------
    JointWrench
        F0, F1, M0, M1 and the frames of every joint.

    Raises
    ------
    ProblemError
        If the robot is not a robot.

    Examples
    --------
    >>> import numpy as np
    >>> import harp_nlp
    >>> robot = harp_nlp.Robot(links=3)
    >>> w = harp_nlp.compute_joint_wrenches(robot, np.zeros(3), np.zeros(3), [10.0, 10.0, 10.0], [0, 0, -1.0])
    >>> w.F1[0].tolist()                    # a unit load along -z reaches every joint
    [0.0, 0.0, -1.0]
    """
    if tendon_state not in TENDON_STATES:
        raise ValueError(f"unknown tendon state {tendon_state!r}")
    phi, tensions = _real_or_complex(phi), _real_or_complex(tensions)
    u = _real_or_complex(direction)[..., None, :]                 # (..., 1, 3)
    g = _real_or_complex(gravity)[..., None, :]
    rot, org, a, b = _tendon_ends(robot, phi, theta)
    n = phi.shape[-1]
    centre = org[..., :-1, :]                                      # c_i = O_{i-1}, (..., n, 3)
    seg = b - a
    norm = np.sqrt((seg * seg).sum(axis=-1, keepdims=True))
    mu = np.asarray(getattr(robot, "tendon_friction", 0.0))
    tendon_loads = None
    if segment_tensions is None and not (mu != 0).any():
        tau = tensions[..., None, :, None] * seg / norm          # frictionless: T_k everywhere
    else:
        W = tendon_wraps(a, b, rot)
        state = PULLED if tendon_state == WORST else tendon_state
        T_seg = (segment_tensions if segment_tensions is not None
                 else segment_tensions_of(tensions, W, mu, state))
        tau = T_seg[..., None] * seg / norm
        per_joint = np.broadcast_to(mu[..., None], W.shape[:-1])
        tendon_loads = TendonLoads(T_seg, W, per_joint, tendon_state)
    tendon_moment = np.cross(a - centre[..., None, :], tau).sum(axis=-2)

    # gravity on links j = i..n: reverse cumulative sums of count and of com position
    com = org[..., 1:, :] + (rot[..., 1:, :, :] @ np.asarray(robot.center_of_mass)[..., None, :, None])[..., 0]
    count = np.arange(n, 0, -1, dtype=float)[:, None]             # n - i + 1
    com_sum = np.flip(np.cumsum(np.flip(com, axis=-2), axis=-2), axis=-2)
    weight = np.asarray(robot.link_mass)[..., None, None] * g

    k = n if load_link is None else load_link
    F1, M1 = apply(force_map(rot, org, k, _real_or_complex(load_point)), u[..., 0, :])
    rest_F = count * weight
    rest_M = np.cross(com_sum - count * centre, weight)
    if loads is not None:                                          # §3.1: known loads, in F0, M0
        F_known, M_known = known_wrench(rot, org, loads)
        rest_F, rest_M = rest_F + F_known, rest_M + M_known
    F0 = tau.sum(axis=-2) + rest_F
    M0 = tendon_moment + rest_M
    ro = np.asarray(robot.contact_radius)[..., None]
    own = np.maximum(np.linalg.norm(F0, axis=-1), np.linalg.norm(M0, axis=-1) / ro)   # real also for complex steps
    if tendon_loads is not None and tendon_state == WORST and segment_tensions is None:
        unit = seg / norm
        t = tendon_loads
        tendon_loads = TendonLoads(t.tensions, t.wraps, t.friction, WORST, False,
                                   upper=segment_tensions_of(tensions, t.wraps, mu, RELEASED),
                                   unit_force=unit, unit_moment=np.cross(a - centre[..., None, :], unit),
                                   rest_force=np.broadcast_to(rest_F, F0.shape), rest_moment=rest_M)
    return JointWrench(F0=F0, F1=F1, M0=M0, M1=M1, frame=rot[..., :-1, :, :],
                       reference=np.broadcast_to(own.max(axis=-1, keepdims=True), own.shape), tendons=tendon_loads)


