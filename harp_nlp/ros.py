"""A ROS 2 node: joint states in; payload, utilisation, weakest link and RViz markers out
(docs/guide/ros2.md).

Needs ``rclpy`` and the message packages: the ``ros`` extra (``pip install '.[ros]'``,
unofficial pinned wheels of ROS 2 Kilted) or a sourced ROS 2 installation. This module imports
without them; :func:`why_unavailable` says what is missing and :func:`create_node` raises
:class:`~harp_nlp.errors.MissingDependencyError` naming the extra. The top layer beside the
viewer: it imports the model and the solvers, and only the CLI (``harp-nlp ros2 FILE``) imports it.

The node (its topics and services are private, ``~/``, under the node's name):

- subscribes to ``~/joint_state`` (``sensor_msgs/JointState``, positions in rad named
  ``phi_1, theta_1, ..., phi_n, theta_n``, in any order) and ``~/tensions``
  (``std_msgs/Float64MultiArray``, K base tendon tensions in N; until one arrives, the problem
  file's). A message with other names, other sizes or values the problem's checks refuse
  (non-finite, a bend beyond ``robot.max_bend_deg``, a negative tension) is refused with one
  logged line and the node keeps running;
- for each shape (and again for the last shape when new tensions arrive) publishes
  ``~/payload`` (``std_msgs/Float64``, N, ``inf`` when unbounded), ``~/utilisation``
  (``std_msgs/Float64MultiArray``, one per joint, see :func:`utilisation`), ``~/weakest_link``
  (``std_msgs/Int32``, 1-based, 0 when unbounded), in that order; and ``~/markers``
  (``visualization_msgs/MarkerArray``: one cylinder per link coloured by utilisation, viridis
  0..1, and a red sphere on the weakest joint, in the frame of the ``frame_id`` parameter) for
  the latest shape, at most ``marker_rate`` times a second: a MarkerArray of 21 markers costs
  several milliseconds to build and serialise in rclpy, ten times the payload's latency
  budget, and RViz needs no more (and none while nobody subscribes);
- parameters ``frame_id`` (``"harp_base"``), ``require_payload`` (N, 0.0), ``method``
  (``"closed-form"``, the C library through :func:`harp_nlp.solve_batch`; or any of
  :data:`harp_nlp.METHODS`) and ``marker_rate`` (Hz, 10.0; read when the node starts);
- a ``std_srvs/Trigger`` service ``~/check``: ``success`` is whether the last shape's payload is
  at least ``require_payload``, ``message`` says the numbers.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from .errors import HarpError, MissingDependencyError, ProblemError
from .model.kinematics import link_origins
from .model.problem import Problem
from .model.shapes import Shape

#: what a user without rclpy installs
MISSING = ("ROS 2's rclpy and message packages are not importable: pip install '.[ros]' "
           "(unofficial wheels of ROS 2 Kilted), or source a ROS 2 installation")
#: the parameters and their defaults
PARAMETERS = {"frame_id": "harp_base", "require_payload": 0.0, "method": "closed-form", "marker_rate": 10.0}


def why_unavailable() -> str | None:
    """None where rclpy and the message packages import, else one line saying what is missing.

    Examples
    --------
    >>> from harp_nlp import ros
    >>> ros.why_unavailable() is None or "rclpy" in ros.why_unavailable()
    True
    """
    try:
        import rclpy  # noqa: F401
        from sensor_msgs.msg import JointState  # noqa: F401
        from std_msgs.msg import Float64, Float64MultiArray, Int32  # noqa: F401
        from std_srvs.srv import Trigger  # noqa: F401
        from visualization_msgs.msg import MarkerArray  # noqa: F401
    except ImportError as e:
        return f"{MISSING} ({e})"
    return None


def joint_names(n: int) -> list[str]:
    """The joint state's names: ``phi_1, theta_1, ..., phi_n, theta_n``.

    Examples
    --------
    >>> joint_names(2)
    ['phi_1', 'theta_1', 'phi_2', 'theta_2']
    """
    return [f"{a}_{i}" for i in range(1, n + 1) for a in ("phi", "theta")]


@dataclass(frozen=True)
class Evaluation:
    """One shape's answer, as the node publishes it."""

    payload: float                 #: N; inf when unbounded
    weakest_link: int              #: 1-based; 0 when unbounded
    binding: str                   #: the JSON's words ("" when unbounded)
    per_link: np.ndarray           #: (n,) each joint's payload, N
    utilisation: np.ndarray        #: (n,) see :func:`utilisation`


def utilisation(payload: float, per_link: np.ndarray) -> np.ndarray:
    """The share of each joint's holding capacity that the snake's payload uses,
    ``payload / per_link[i]``: 1 at the weakest joint (and at a joint that slips unloaded), 0
    at a joint that holds any load, and 0 everywhere when the snake is unbounded.

    This is cheaper than the figures' friction utilisation (max(F_f / mu_f F_N, |M_t| / mu_m
    F_N) at the payload, which needs each joint's contact state: about a millisecond in numpy
    for 20 links, the node's whole latency budget), and it orders the joints the same way at
    the weakest one.

    Examples
    --------
    >>> utilisation(2.0, np.array([2.0, 4.0, np.inf])).tolist()
    [1.0, 0.5, 0.0]
    """
    per_link = np.asarray(per_link, dtype=float)
    if not math.isfinite(payload):
        return np.zeros_like(per_link)
    with np.errstate(divide="ignore", invalid="ignore"):
        u = payload / per_link
    return np.where(per_link > 0, u, 1.0)


def evaluate(problem: Problem, method: str = "closed-form") -> Evaluation:
    """The payload of ``problem`` as the node publishes it: closed form through the C library
    (:func:`harp_nlp.solve_batch`, about 10 us for 20 links), or another solver.

    Raises
    ------
    SolverError
        If ``method`` is another solver and a joint fails.

    Examples
    --------
    >>> import harp_nlp
    >>> e = evaluate(harp_nlp.load_problem("problems/straight.yaml"))
    >>> round(e.payload, 4), e.weakest_link, e.binding, e.utilisation[0]
    (1.87, 1, 'force slip', 1.0)
    """
    from .errors import SolverError
    from .solvers.closed_form import payload_batch
    from .solvers.solve import solve

    if method == "closed-form":
        out = payload_batch(problem.robot, problem.shape.phi[None], problem.shape.theta[None],
                            np.asarray(problem.tensions), np.asarray(problem.load_direction),
                            np.asarray(problem.gravity), np.asarray(problem.load_point),
                            tendon_state=problem.tendon_state)
        payload, weakest, binding = float(out["payload"][0]), int(out["weakest_link"][0]), str(out["binding"][0])
        per_link = out["per_link"][0]
    else:
        result = solve(problem, method)
        if result.status == "failed":
            raise SolverError(f"method {method}: a joint failed ({result.status})")
        payload = math.inf if result.payload is None else float(result.payload)
        weakest, binding = result.weakest_link or 0, result.binding or ""
        per_link = np.array(result.per_link, dtype=float)
    return Evaluation(payload, weakest, binding, per_link, utilisation(payload, per_link))


def shape_from_joint_state(names: Any, positions: Any, n: int) -> Shape:
    """The shape of a joint state: ``names`` must be the :func:`joint_names` of ``n`` joints
    (in any order) and ``positions`` one number each, rad.

    Raises
    ------
    ProblemError
        On other names or sizes, naming what is wrong (key ``joint_state``), or on angles the
        shape refuses (key ``shape``).

    Examples
    --------
    >>> shape_from_joint_state(["theta_1", "phi_1"], [0.5, 0.1], 1).phi.tolist()
    [0.1]
    """
    names, positions = list(names), list(positions)
    if len(names) != 2 * n or len(positions) != len(names):
        raise ProblemError(f"expected {2 * n} names and positions (phi_1, theta_1, ..., phi_{n}, theta_{n}), "
                           f"got {len(names)} names and {len(positions)} positions", key="joint_state")
    index = {name: i for i, name in enumerate(joint_names(n))}
    if set(names) != set(index):
        unknown = sorted(set(names) - set(index))[:3] or sorted(set(index) - set(names))[:3]
        raise ProblemError(f"the names must be phi_1, theta_1, ..., phi_{n}, theta_{n} once each; "
                           f"{'unknown' if set(names) - set(index) else 'missing'}: {', '.join(map(repr, unknown))}",
                           key="joint_state")
    a = np.empty(2 * n)
    a[[index[name] for name in names]] = np.asarray(positions, dtype=float)
    return Shape.from_radians(a[0::2], a[1::2])


def _quaternions(directions: np.ndarray) -> np.ndarray:
    """(x, y, z, w) rotating +z onto each unit vector of ``directions`` (m, 3), the shortest
    arc (a cylinder marker's axis is its z)."""
    z = np.array([0.0, 0.0, 1.0])
    w = 1.0 + directions @ z
    q = np.c_[np.cross(z, directions), w]
    opposite = w < 1e-12                                   # -z: half a turn about x
    q[opposite] = [1.0, 0.0, 0.0, 0.0]
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def _node_class() -> type:
    """The node's class, built where rclpy imports (so that this module imports without it)."""
    import rclpy.node
    from rcl_interfaces.msg import SetParametersResult
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64, Float64MultiArray, Int32
    from std_srvs.srv import Trigger
    from visualization_msgs.msg import Marker, MarkerArray

    from .solvers.solve import METHODS

    class PayloadNode(rclpy.node.Node):
        """The payload node of :mod:`harp_nlp.ros` for one problem (its robot, load and
        tensions; the shape comes from ``~/joint_state``)."""

        def __init__(self, problem: Problem, node_name: str = "harp_payload", **kwargs: Any):
            super().__init__(node_name, **kwargs)
            self.problem = problem
            self.last: Evaluation | None = None
            self.refusals: list[str] = []          # every refused message's line, for tests and tools
            for name, default in PARAMETERS.items():
                self.declare_parameter(name, default)
            self.add_on_set_parameters_callback(self._check_parameters)
            bad = self._check_parameters([self.get_parameter(name) for name in PARAMETERS])
            if not bad.successful:
                raise ProblemError(bad.reason, key="parameters")
            self._payload = self.create_publisher(Float64, "~/payload", 10)
            self._utilisation = self.create_publisher(Float64MultiArray, "~/utilisation", 10)
            self._weakest = self.create_publisher(Int32, "~/weakest_link", 10)
            self._markers = self.create_publisher(MarkerArray, "~/markers", 10)
            self.create_subscription(JointState, "~/joint_state", self._on_joint_state, 10)
            self.create_subscription(Float64MultiArray, "~/tensions", self._on_tensions, 10)
            self.create_service(Trigger, "~/check", self._on_check)
            self._stale = False                    # a shape whose markers are not published yet
            self.create_timer(1.0 / self._param("marker_rate"), self._on_marker_timer)

        # -- parameters --------------------------------------------------------------------
        @staticmethod
        def _check_parameters(params: list) -> SetParametersResult:
            for p in params:
                if p.name == "method" and p.value not in METHODS:
                    return SetParametersResult(successful=False, reason=(
                        f"method: must be one of {', '.join(METHODS)}, got {p.value!r}"))
                if p.name == "require_payload" and not (isinstance(p.value, float) and 0 <= p.value < math.inf):
                    return SetParametersResult(successful=False, reason=(
                        f"require_payload: must be a finite number of N >= 0 (a float), got {p.value!r}"))
                if p.name == "marker_rate" and not (isinstance(p.value, float) and 0.01 <= p.value <= 1000):
                    return SetParametersResult(successful=False, reason=(
                        f"marker_rate: must be a number of Hz in [0.01, 1000] (a float), got {p.value!r}"))
                if p.name == "frame_id" and not (isinstance(p.value, str) and p.value):
                    return SetParametersResult(successful=False, reason="frame_id: must be a non-empty text")
            return SetParametersResult(successful=True)

        def _param(self, name: str) -> Any:
            return self.get_parameter(name).value

        # -- messages ----------------------------------------------------------------------
        def _refuse(self, topic: str, error: Exception) -> None:
            line = f"{topic}: refused: {error}"
            self.refusals.append(line)
            del self.refusals[:-100]               # bounded: the last 100
            self.get_logger().warning(line)

        def _on_joint_state(self, msg: Any) -> None:
            try:
                shape = shape_from_joint_state(msg.name, msg.position, self.problem.robot.links)
                problem = replace(self.problem, shape=shape)     # the problem's checks: the joint limit
            except (HarpError, ValueError, TypeError) as e:
                self._refuse("~/joint_state", e)
                return
            self._publish(problem)

        def _on_tensions(self, msg: Any) -> None:
            try:
                problem = replace(self.problem, tensions=tuple(float(x) for x in msg.data))
            except (HarpError, ValueError, TypeError) as e:
                self._refuse("~/tensions", e)
                return
            self.problem = problem
            if self.last is not None:              # the last shape again, at the new tensions
                self._publish(problem)

        def _publish(self, problem: Problem) -> None:
            try:
                e = evaluate(problem, self._param("method"))
            except HarpError as err:
                self._refuse("~/joint_state", err)
                return
            self.problem, self.last = problem, e
            self._payload.publish(Float64(data=e.payload))        # first: the latency that counts
            self._utilisation.publish(Float64MultiArray(data=e.utilisation.tolist()))
            self._weakest.publish(Int32(data=e.weakest_link))
            self._stale = True

        def _on_marker_timer(self) -> None:
            if self._stale and self.last is not None and self._markers.get_subscription_count():
                self._stale = False
                self._markers.publish(self.markers(self.problem, self.last))

        def markers(self, problem: Problem, e: Evaluation) -> Any:
            """The links as cylinders coloured by utilisation (viridis, 0..1) and a red sphere on
            the weakest joint (deleted when the snake is unbounded), in ``frame_id``."""
            from matplotlib import colormaps

            robot = problem.robot
            O = link_origins(problem.shape.phi, problem.shape.theta, robot.link_length)
            centres = 0.5 * (O[1:] + O[:-1])
            q = _quaternions((O[1:] - O[:-1]) / robot.link_length)
            rgba = colormaps["viridis"](np.clip(e.utilisation, 0.0, 1.0))
            stamp, frame = self.get_clock().now().to_msg(), self._param("frame_id")
            out = MarkerArray()
            for i in range(robot.links):
                m = Marker(type=Marker.CYLINDER, action=Marker.ADD, ns="links", id=i)
                m.header.frame_id, m.header.stamp = frame, stamp
                m.pose.position.x, m.pose.position.y, m.pose.position.z = (float(x) for x in centres[i])
                m.pose.orientation.x, m.pose.orientation.y, m.pose.orientation.z, m.pose.orientation.w = (
                    float(x) for x in q[i])
                m.scale.x = m.scale.y = 2 * robot.contact_radius
                m.scale.z = robot.link_length
                m.color.r, m.color.g, m.color.b, m.color.a = (float(x) for x in rgba[i])
                out.markers.append(m)
            m = Marker(type=Marker.SPHERE, ns="weakest", id=0,
                       action=Marker.ADD if e.weakest_link else Marker.DELETE)
            m.header.frame_id, m.header.stamp = frame, stamp
            if e.weakest_link:
                m.pose.position.x, m.pose.position.y, m.pose.position.z = (float(x) for x in O[e.weakest_link - 1])
                m.pose.orientation.w = 1.0
                m.scale.x = m.scale.y = m.scale.z = 3 * robot.contact_radius
                m.color.r, m.color.a = 1.0, 0.8
            out.markers.append(m)
            return out

        # -- the service -------------------------------------------------------------------
        def _on_check(self, request: Any, response: Any) -> Any:
            need = self._param("require_payload")
            if self.last is None:
                response.success, response.message = False, "no shape yet: publish one to ~/joint_state"
                return response
            e = self.last
            response.success = e.payload >= need
            response.message = (f"payload {e.payload:.4f} N {'>=' if response.success else '<'} required "
                                f"{need:.4f} N (weakest link {e.weakest_link}, {e.binding or 'unbounded'})")
            return response

    return PayloadNode


_CLASS: list[type] = []


def create_node(problem: Problem, node_name: str = "harp_payload", **kwargs: Any) -> Any:
    """The payload node for ``problem`` (an ``rclpy.node.Node``; :mod:`harp_nlp.ros` says what it
    does). ``kwargs`` go to ``Node`` (``namespace``, ``context``, ``parameter_overrides``, ...).
    ``rclpy.init`` must have been called (for the ``context`` given).

    Raises
    ------
    MissingDependencyError
        Where rclpy or a message package does not import.
    ProblemError
        On a bad parameter (``method``, ``require_payload``, ``frame_id``).

    Examples
    --------
    >>> import harp_nlp, rclpy                                  # doctest: +SKIP
    >>> rclpy.init()                                            # doctest: +SKIP
    >>> node = create_node(harp_nlp.load_problem("problems/straight.yaml"))   # doctest: +SKIP
    >>> rclpy.spin(node)                                        # doctest: +SKIP
    """
    why = why_unavailable()
    if why is not None:
        raise MissingDependencyError(why)
    if not _CLASS:
        _CLASS.append(_node_class())
    return _CLASS[0](problem, node_name, **kwargs)
