"""Latency of the ROS 2 node (docs/guide/ros2.md, "Latency"; the issue's target: a shape message
to its payload message within 1 ms median on loopback, closed form, 20 links).

A probe node publishes SHAPES random 20-link shapes (bends up to 8 deg) to ~/joint_state, one at
a time, and times each until its ~/payload arrives, in two set-ups: the payload node in this
process (two nodes on one executor), and `harp-nlp ros2 problems/straight.yaml` in a process of
its own. Loopback only (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST), a domain of its own. Prints
the median, the 90th percentile and the best, in ms, and checks every payload against
harp_nlp.solve_batch. Needs the ros extra. Run: `python .ci/bench_ros2.py`.
"""
from __future__ import annotations

import os

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.setdefault("ROS_DOMAIN_ID", str(10 + os.getpid() % 90))

import subprocess  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

import harp_nlp  # noqa: E402
from harp_nlp import ros  # noqa: E402

SHAPES = 1000
ROOT = Path(__file__).resolve().parents[1]
PROBLEM = ROOT / "problems" / "straight.yaml"


def measure(executor, probe, name: str, problem) -> np.ndarray:
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64

    got: list[tuple[float, float]] = []
    sub = probe.create_subscription(Float64, f"/{name}/payload", lambda m: got.append((time.perf_counter(), m.data)), 10)
    pub = probe.create_publisher(JointState, f"/{name}/joint_state", 10)
    end = time.monotonic() + 60
    while not (pub.get_subscription_count() and sub.get_publisher_count()):
        if time.monotonic() > end:
            sys.exit(f"{name}: not discovered in 60 s")
        executor.spin_once(timeout_sec=0.01)
    rng = np.random.default_rng(0)
    names, latency, shapes = ros.joint_names(20), [], []
    for k in range(SHAPES + 20):                      # the first 20 warm up
        phi, theta = np.deg2rad(rng.uniform(-8, 8, 20)), rng.uniform(-np.pi, np.pi, 20)
        pos = np.empty(40)
        pos[0::2], pos[1::2] = phi, theta
        msg = JointState(name=names, position=pos.tolist())
        n = len(got)
        start = time.perf_counter()
        pub.publish(msg)
        end = time.monotonic() + 5
        while len(got) == n:
            if time.monotonic() > end:
                sys.exit(f"{name}: no payload for shape {k} in 5 s")
            executor.spin_once(timeout_sec=0.005)
        if k >= 20:
            latency.append(got[-1][0] - start)
            shapes.append((phi, theta, got[-1][1]))
    phis, thetas, payloads = (np.array(x) for x in zip(*shapes))
    want = harp_nlp.solve_batch(problem.robot, phis, thetas, np.asarray(problem.tensions), [0, 0, -1.0])["payload"]
    assert np.allclose(payloads, want, rtol=1e-12, atol=0), "a published payload is not the closed form's"
    probe.destroy_subscription(sub)
    probe.destroy_publisher(pub)
    return np.array(latency) * 1e3


def report(label: str, ms: np.ndarray) -> None:
    print(f"  {label:<34} median {np.median(ms):.3f} ms, 90th percentile {np.percentile(ms, 90):.3f} ms, "
          f"best {ms.min():.3f} ms")


def work(problem) -> np.ndarray:
    """The node's own work per shape without ROS (the names, the problem's checks, the closed
    form), ms, on the same shapes."""
    from dataclasses import replace

    rng = np.random.default_rng(0)
    names, out = ros.joint_names(20), []
    for _ in range(SHAPES):
        pos = np.empty(40)
        pos[0::2], pos[1::2] = np.deg2rad(rng.uniform(-8, 8, 20)), rng.uniform(-np.pi, np.pi, 20)
        start = time.perf_counter()
        ros.evaluate(replace(problem, shape=ros.shape_from_joint_state(names, pos.tolist(), 20)))
        out.append(time.perf_counter() - start)
    return np.array(out) * 1e3


def main() -> None:
    why = ros.why_unavailable()
    if why:
        sys.exit(why)
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node

    problem = harp_nlp.load_problem(PROBLEM)
    rclpy.init()
    node, probe = ros.create_node(problem, "harp_bench"), Node("bench_probe")
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    executor.add_node(probe)
    print(f"{SHAPES} random 20-link shapes, closed form, loopback (Fast DDS), shape message to payload message "
          f"(load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores):")
    report("node in this process", measure(executor, probe, "harp_bench", problem))
    executor.remove_node(node)
    node.destroy_node()
    proc = subprocess.Popen([sys.executable, "-m", "harp_nlp", "ros2", str(PROBLEM), "--name", "harp_bench_cli"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        report("harp-nlp ros2 in its own process", measure(executor, probe, "harp_bench_cli", problem))
    finally:
        proc.terminate()
        proc.wait(timeout=30)
    probe.destroy_node()
    rclpy.shutdown()
    report("the node's work alone (no ROS)", work(problem))


if __name__ == "__main__":
    main()
