"""The ROS 2 node (harp_nlp.ros, ``harp-nlp ros2 FILE``, docs/guide/ros2.md).

Two nodes in one process, the payload node and a probe that publishes shapes and tensions and
listens, on loopback only (``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``, and a domain of this
process's own so that parallel runs do not hear each other); every wait is bounded by a
timeout. The reference is the numpy closed form (the compiled kernel switched off). Where the
``ros`` extra is not installed (rclpy or a message package does not import) these tests skip,
with one line naming why.
"""
from __future__ import annotations

import os

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"       # before rclpy reads it
os.environ["ROS_DOMAIN_ID"] = str(10 + os.getpid() % 90)

import math  # noqa: E402
import signal  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
import pytest  # noqa: E402

import harp_nlp  # noqa: E402
from harp_nlp import ProblemError, ros  # noqa: E402
from harp_nlp.solvers import kernel  # noqa: E402

from conftest import ROOT  # noqa: E402

WHY = ros.why_unavailable()
needs_ros = pytest.mark.skipif(WHY is not None, reason=f"the ros extra is not installed: {WHY}")
STRAIGHT = ROOT / "problems" / "straight.yaml"
TIMEOUT = 10.0          #: s, the bound of every wait for a message


# -- without ROS: the node's pure parts ----------------------------------------------------------
def test_joint_state_names_sizes_and_order():
    """Names in any order map to their joints; other names, sizes or values are refused naming
    what is wrong."""
    s = ros.shape_from_joint_state(["theta_2", "phi_1", "phi_2", "theta_1"], [0.4, 0.1, 0.2, 0.3], 2)
    assert s.phi.tolist() == [0.1, 0.2] and s.theta.tolist() == [0.3, 0.4]
    for names, positions, words in (
            (["phi_1", "theta_1"], [0.0, 0.0], "expected 4 names"),
            (ros.joint_names(2), [0.0] * 3, "got 4 names and 3 positions"),
            (["phi_1", "theta_1", "phi_2", "phi_3"], [0.0] * 4, "unknown: 'phi_3'"),
            (["phi_1", "theta_1", "phi_2", "phi_2"], [0.0] * 4, "missing: 'theta_2'"),
            (ros.joint_names(2), [0.0, math.nan, 0.0, 0.0], "theta must be finite")):
        with pytest.raises(ProblemError) as e:
            ros.shape_from_joint_state(names, positions, 2)
        assert words in str(e.value), (words, str(e.value))


def test_utilisation_is_the_share_of_each_joints_capacity():
    """1 at the weakest joint, payload / capacity elsewhere, 0 where a joint or the snake is
    unbounded, 1 at a joint that slips unloaded."""
    p = harp_nlp.load_problem(STRAIGHT)
    e = ros.evaluate(p)
    out = harp_nlp.solve(p, "closed-form")
    assert e.payload == pytest.approx(out.payload, rel=1e-12) and e.weakest_link == out.weakest_link == 1
    assert np.allclose(e.utilisation, out.payload / np.array(out.per_link), rtol=1e-12, atol=0)
    assert e.utilisation[0] == 1.0 and (np.diff(e.utilisation) < 0).all()     # straight: weakest at the base
    assert ros.utilisation(0.0, np.array([0.0, 2.0])).tolist() == [1.0, 0.0]
    assert ros.utilisation(math.inf, np.array([math.inf, math.inf])).tolist() == [0.0, 0.0]


def test_the_cylinders_axes_are_the_links():
    """The quaternion of each cylinder turns its axis (+z) onto its link's direction, -z included."""
    rng = np.random.default_rng(3)
    d = rng.normal(size=(50, 3))
    d = np.r_[d / np.linalg.norm(d, axis=1, keepdims=True), [[0, 0, -1.0], [0, 0, 1.0]]]
    q = ros._quaternions(d)
    x, y, z, w = q.T                                  # R(q) e_z, the rotation's third column
    axis = np.c_[2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)]
    assert np.allclose(axis, d, atol=1e-12) and np.allclose(np.linalg.norm(q, axis=1), 1)


def test_the_command_without_rclpy_says_what_to_install(monkeypatch, capsys):
    from harp_nlp.cli.main import main

    monkeypatch.setattr(ros, "why_unavailable", lambda: ros.MISSING)
    assert main(["ros2", str(STRAIGHT)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"harp-nlp: error: {ros.MISSING}"] and "pip install '.[ros]'" in err[0]
    assert main(["ros2", str(ROOT / "problems" / "missing.yaml")]) == 2      # the file first, as every command
    assert "missing.yaml" in capsys.readouterr().err


# -- two nodes in one process ------------------------------------------------------------------
class Graph:
    """The payload node and a probe on one context and executor; every wait bounded."""

    def __init__(self):
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.node import Node
        from rclpy.parameter import Parameter
        from sensor_msgs.msg import JointState
        from std_msgs.msg import Float64, Float64MultiArray, Int32
        from std_srvs.srv import Trigger
        from visualization_msgs.msg import MarkerArray

        self.JointState, self.Float64MultiArray, self.Trigger = JointState, Float64MultiArray, Trigger
        self.context = Context()
        rclpy.init(context=self.context)
        self.problem = harp_nlp.load_problem(STRAIGHT)
        self.node = ros.create_node(self.problem, "harp_test", context=self.context,
                                    parameter_overrides=[Parameter("frame_id", value="snake_base"),
                                                         Parameter("marker_rate", value=50.0)])
        self.probe = Node("probe", context=self.context)
        self.got = {"payload": [], "utilisation": [], "weakest_link": [], "markers": []}
        for topic, kind in (("payload", Float64), ("utilisation", Float64MultiArray), ("weakest_link", Int32),
                            ("markers", MarkerArray)):
            self.probe.create_subscription(kind, f"/harp_test/{topic}", self.got[topic].append, 10)
        self.shapes = self.probe.create_publisher(JointState, "/harp_test/joint_state", 10)
        self.tensions = self.probe.create_publisher(Float64MultiArray, "/harp_test/tensions", 10)
        self.check = self.probe.create_client(Trigger, "/harp_test/check")
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.executor.add_node(self.probe)
        assert self.spin_until(lambda: self.shapes.get_subscription_count() and self.tensions.get_subscription_count()
                               and self.node._payload.get_subscription_count() and self.check.service_is_ready()
                               and self.node._markers.get_subscription_count()), "no discovery on loopback"

    def spin_until(self, done, timeout: float = TIMEOUT) -> bool:
        end = time.monotonic() + timeout
        while not done():
            if time.monotonic() > end:
                return False
            self.executor.spin_once(timeout_sec=0.01)
        return True

    def spin_for(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.01)

    def send_shape(self, phi, theta, names=None) -> None:
        pos = np.empty(2 * len(phi))
        pos[0::2], pos[1::2] = phi, theta
        self.shapes.publish(self.JointState(name=names or ros.joint_names(len(phi)), position=pos.tolist()))

    def evaluate_shape(self, phi, theta) -> dict:
        """Publish one shape; the payload, utilisation and weakest link it brings back."""
        before = {k: len(v) for k, v in self.got.items()}
        self.send_shape(phi, theta)
        assert self.spin_until(lambda: all(len(self.got[k]) > before[k] for k in ("payload", "utilisation",
                                                                                  "weakest_link")))
        return {"payload": self.got["payload"][-1].data, "utilisation": np.array(self.got["utilisation"][-1].data),
                "weakest_link": self.got["weakest_link"][-1].data}

    def call_check(self):
        future = self.check.call_async(self.Trigger.Request())
        assert self.spin_until(future.done), "~/check did not answer"
        return future.result()

    def close(self) -> None:
        import rclpy

        self.executor.shutdown(timeout_sec=5)
        self.node.destroy_node()
        self.probe.destroy_node()
        rclpy.shutdown(context=self.context)


@pytest.fixture(scope="module")
def graph():
    g = Graph()
    yield g
    g.close()


def _numpy_closed_form(monkeypatch, problem, phi, theta, tensions=None) -> dict:
    with monkeypatch.context() as m:
        m.setattr(kernel, "_lib", None)
        return harp_nlp.solve_batch(problem.robot, phi[None], theta[None],
                                    np.asarray(problem.tensions if tensions is None else tensions),
                                    np.asarray(problem.load_direction), np.asarray(problem.gravity),
                                    np.asarray(problem.load_point))


@needs_ros
def test_the_published_payload_is_the_closed_form_on_20_random_shapes(graph, monkeypatch):
    """Payload, weakest link and utilisation of 20 random 20-link shapes (bends up to 8 deg, any
    direction) equal the numpy closed form's (1e-12 relative)."""
    rng = np.random.default_rng(26)
    for _ in range(20):
        phi, theta = np.deg2rad(rng.uniform(-8, 8, 20)), rng.uniform(-np.pi, np.pi, 20)
        want = _numpy_closed_form(monkeypatch, graph.problem, phi, theta)
        got = graph.evaluate_shape(phi, theta)
        assert got["payload"] == pytest.approx(want["payload"][0], rel=1e-12, abs=0)
        assert got["weakest_link"] == want["weakest_link"][0]
        assert np.allclose(got["utilisation"], want["payload"][0] / want["per_link"][0], rtol=1e-12, atol=1e-15)
        assert got["utilisation"][got["weakest_link"] - 1] == pytest.approx(1.0, rel=1e-15)
    assert not graph.node.refusals


@needs_ros
def test_bad_messages_are_refused_with_one_line_each_and_the_node_survives(graph, monkeypatch, capfd):
    """Wrong names, wrong sizes, NaN, angles beyond 1e6 rad, tensions of the wrong count or
    negative: nothing published, one logged line each; then a good shape is answered."""
    zero = np.zeros(20)
    names = ros.joint_names(20)
    bad_shapes = [
        (names[:-2] + ["phi_21", "theta_21"], zero, "unknown: 'phi_21'"),
        (names[:-1], zero, "expected 40 names and positions"),
        (names, np.r_[zero[:-1], math.nan], "joint 20: phi must be finite"),
        (names, np.r_[2e6, zero[1:]], "joint 1: phi must be finite and within 1e+06 rad"),
    ]
    before = len(graph.got["payload"])
    capfd.readouterr()
    for k, (n, phi, words) in enumerate(bad_shapes):
        graph.send_shape(phi, zero, names=n)
        assert graph.spin_until(lambda: len(graph.node.refusals) == k + 1, 5.0), words
        assert words in graph.node.refusals[-1] and graph.node.refusals[-1].startswith("~/joint_state: refused:")
    for k, (values, words) in enumerate((([20.0, 20.0], "expected 3 tensions"), ([20.0, -1.0, 20.0], "tensions"),
                                         ([20.0, math.nan, 20.0], "tensions"))):
        graph.tensions.publish(graph.Float64MultiArray(data=values))
        assert graph.spin_until(lambda: len(graph.node.refusals) == len(bad_shapes) + k + 1, 5.0), words
        assert words in graph.node.refusals[-1] and graph.node.refusals[-1].startswith("~/tensions: refused:")
    graph.spin_for(0.3)                               # nothing else comes
    assert len(graph.got["payload"]) == before and len(graph.node.refusals) == 7
    logged = [line for line in capfd.readouterr().err.splitlines() if "refused:" in line]
    assert len(logged) == 7, logged                   # one line each
    got = graph.evaluate_shape(zero, zero)            # still running, with the file's tensions
    assert got["payload"] == pytest.approx(_numpy_closed_form(monkeypatch, graph.problem, zero, zero)["payload"][0],
                                           rel=1e-12) and f"{got['payload']:.4f}" == "1.8700"
    graph.node.refusals.clear()


@needs_ros
def test_the_markers_are_one_cylinder_per_link_and_the_weakest_joint(graph):
    """One cylinder per link, centred on the link, as long as it, in the frame_id parameter's
    frame, coloured viridis(utilisation); a sphere on the weakest joint."""
    from matplotlib import colormaps
    from visualization_msgs.msg import Marker

    from harp_nlp.model.kinematics import link_origins

    rng = np.random.default_rng(5)
    phi, theta = np.deg2rad(rng.uniform(-8, 8, 20)), rng.uniform(-np.pi, np.pi, 20)
    graph.spin_for(0.2)                               # the earlier shapes' markers (50 Hz) come first
    n = len(graph.got["markers"])
    got = graph.evaluate_shape(phi, theta)
    assert graph.spin_until(lambda: len(graph.got["markers"]) > n)
    markers = graph.got["markers"][-1].markers
    cylinders = [m for m in markers if m.type == Marker.CYLINDER]
    spheres = [m for m in markers if m.type == Marker.SPHERE]
    assert len(cylinders) == graph.problem.robot.links == 20 and len(spheres) == 1 and len(markers) == 21
    assert [m.id for m in cylinders] == list(range(20)) and {m.header.frame_id for m in markers} == {"snake_base"}
    O = link_origins(phi, theta, graph.problem.robot.link_length)
    centres = np.array([[m.pose.position.x, m.pose.position.y, m.pose.position.z] for m in cylinders])
    assert np.allclose(centres, (O[1:] + O[:-1]) / 2, atol=1e-15)
    assert {m.scale.z for m in cylinders} == {graph.problem.robot.link_length}
    colours = np.array([[m.color.r, m.color.g, m.color.b, m.color.a] for m in cylinders])
    assert np.allclose(colours, colormaps["viridis"](np.clip(got["utilisation"], 0, 1)), atol=1e-12)
    w = spheres[0].pose.position
    assert np.allclose([w.x, w.y, w.z], O[got["weakest_link"] - 1], atol=1e-15)


@needs_ros
def test_new_tensions_answer_the_last_shape_again(graph, monkeypatch):
    """~/tensions replaces the file's tensions and the last shape is answered at them: the
    straight snake at [30, 35, 35] N is problems/straight_table2.yaml's payload."""
    zero = np.zeros(20)
    graph.evaluate_shape(zero, zero)
    n = len(graph.got["payload"])
    graph.tensions.publish(graph.Float64MultiArray(data=[30.0, 35.0, 35.0]))
    assert graph.spin_until(lambda: len(graph.got["payload"]) > n)
    table2 = harp_nlp.solve(harp_nlp.load_problem(ROOT / "problems" / "straight_table2.yaml"), "closed-form")
    assert graph.got["payload"][-1].data == pytest.approx(table2.payload, rel=1e-12)
    graph.tensions.publish(graph.Float64MultiArray(data=[35.0, 35.0, 35.0]))
    assert graph.spin_until(lambda: len(graph.got["payload"]) > n + 1)
    assert graph.got["payload"][-1].data == pytest.approx(1.8700488288908181, rel=1e-12)


@needs_ros
def test_check_answers_whether_the_last_shape_holds_require_payload(graph):
    from rclpy.parameter import Parameter

    zero = np.zeros(20)
    payload = graph.evaluate_shape(zero, zero)["payload"]
    for need, ok in ((1.5, True), (payload, True), (2.0, False)):
        assert graph.node.set_parameters([Parameter("require_payload", value=float(need))])[0].successful
        answer = graph.call_check()
        assert answer.success is ok
        assert answer.message.startswith(f"payload {payload:.4f} N {'>=' if ok else '<'} required {need:.4f} N")
    for name, value in (("method", "magic"), ("require_payload", -1.0), ("require_payload", math.nan),
                        ("frame_id", ""), ("method", 3)):
        assert not graph.node.set_parameters([Parameter(name, value=value)])[0].successful, (name, value)
    assert graph.node.get_parameter("method").value == "closed-form"
    assert graph.node.set_parameters([Parameter("require_payload", value=0.0)])[0].successful


@needs_ros
def test_another_method_gives_the_same_payload(graph):
    """method = bisection (the closed form's independent check, docs/guide/solving.md) answers
    the same shape with the same payload to its tolerance."""
    from rclpy.parameter import Parameter

    rng = np.random.default_rng(8)
    phi, theta = np.deg2rad(rng.uniform(-5, 5, 20)), rng.uniform(-np.pi, np.pi, 20)
    closed = graph.evaluate_shape(phi, theta)
    assert graph.node.set_parameters([Parameter("method", value="bisection")])[0].successful
    try:
        bisection = graph.evaluate_shape(phi, theta)
    finally:
        graph.node.set_parameters([Parameter("method", value="closed-form")])
    assert bisection["payload"] == pytest.approx(closed["payload"], rel=1e-9)
    assert bisection["weakest_link"] == closed["weakest_link"]


@needs_ros
def test_harp_nlp_ros2_runs_a_node_until_sigint(graph, tmp_path):
    """`harp-nlp ros2 FILE --name N` in its own process answers a shape from this process's
    probe over loopback, and stops on SIGINT with exit status 0."""
    from std_msgs.msg import Float64

    env = dict(os.environ)
    proc = subprocess.Popen([sys.executable, "-m", "harp_nlp", "ros2", str(STRAIGHT), "--name", "harp_cli",
                             "--frame-id", "cli_base"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=env, cwd=tmp_path)
    try:
        got = []
        sub = graph.probe.create_subscription(Float64, "/harp_cli/payload", got.append, 10)
        pub = graph.probe.create_publisher(graph.JointState, "/harp_cli/joint_state", 10)
        assert graph.spin_until(lambda: pub.get_subscription_count() and sub.get_publisher_count(), 60), \
            "the command's node was not discovered"
        zero = [0.0] * 40
        pub.publish(graph.JointState(name=ros.joint_names(20), position=zero))
        assert graph.spin_until(lambda: got, TIMEOUT)
        assert got[0].data == pytest.approx(1.8700488288908181, rel=1e-12)
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate(timeout=10)
        graph.probe.destroy_subscription(sub)
        graph.probe.destroy_publisher(pub)
    assert proc.returncode == 0, err
    assert out.startswith(f"harp-nlp ros2: {STRAIGHT}: node /harp_cli, 20 links") and "stopped" in err


@needs_ros
def test_the_guides_python_block_runs_and_prints_the_straight_snake(tmp_path):
    """docs/guide/ros2.md's example (marked not to run by tests/test_docs.py, which runs without
    the ros extra too) runs here, in a process of its own, and prints what its comment says."""
    import re

    from test_docs import blocks

    found = [body for lang, body, note in blocks(ROOT / "docs" / "guide" / "ros2.md") if lang == "python"]
    assert len(found) == 1
    (tmp_path / "problems").symlink_to(ROOT / "problems")
    (tmp_path / "example.py").write_text(found[0])
    run = subprocess.run([sys.executable, "example.py"], capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert run.returncode == 0, run.stderr[-3000:]
    shown = re.search(r"# (payload [\d.]+ N)", found[0]).group(1)
    assert run.stdout.strip() == shown == "payload 1.8700 N"
