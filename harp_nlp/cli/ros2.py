"""``harp-nlp ros2 FILE``: the payload node of :mod:`harp_nlp.ros` for one problem, until Ctrl-C
(docs/guide/ros2.md).

The command is registered whatever is installed; without rclpy (the ``ros`` extra, or a
sourced ROS 2 installation) it prints one line naming the extra and exits 2. The options set
the node's parameters; arguments after ``--ros-args`` go to rclpy as they are (remappings,
``-p name:=value``, a log level). It stops cleanly on Ctrl-C or SIGTERM (exit 0).
"""
from __future__ import annotations

import argparse
import sys

from ..errors import MissingDependencyError, ProblemError
from ..model.problem import load_problem
from ..solvers.solve import METHODS
from .common import EXIT_INPUT, EXIT_OK, add_locked, check_sweep_joints, nonnegative, with_locked


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("ros2", help="a ROS 2 node: joint states in, payload and RViz markers out (the ros extra)",
                       description=(
                           "Run a ROS 2 node for the problem's robot, load and tensions: it subscribes to "
                           "~/joint_state (phi_1, theta_1, ..., rad) and ~/tensions (N), and publishes "
                           "~/payload, ~/utilisation, ~/weakest_link and ~/markers for each shape; the "
                           "service ~/check says whether the last shape holds --require-payload."))
    p.add_argument("file", help="problem file")
    p.add_argument("--name", default="harp_payload", help="the node's name (harp_payload)")
    p.add_argument("--frame-id", default="harp_base", help="the markers' frame (harp_base)")
    p.add_argument("--require-payload", type=nonnegative, default=0.0, metavar="F",
                   help="N, the load ~/check asks for (0)")
    p.add_argument("--method", choices=list(METHODS), default="closed-form",
                   help="the solver (closed-form: the C library)")
    add_locked(p)
    p.add_argument("--ros-args", dest="ros_args", nargs=argparse.REMAINDER, default=None,
                   help="the rest of the line goes to rclpy (remappings, -p name:=value)")
    p.set_defaults(run=_ros2)


def _ros2(args: argparse.Namespace) -> int:
    problem = with_locked(load_problem(args.file), args, args.file)
    check_sweep_joints(args.method, problem.robot.links, f"{args.file} (per joint state)", "--method")
    from .. import ros

    why = ros.why_unavailable()
    if why is not None:
        print(f"harp-nlp: error: {why}", file=sys.stderr)
        return EXIT_INPUT
    import signal

    import rclpy
    from rclpy.executors import ExternalShutdownException
    from rclpy.parameter import Parameter

    rclpy.init(args=["harp-nlp", *(["--ros-args", *args.ros_args] if args.ros_args is not None else [])])
    try:
        overrides = [Parameter("frame_id", value=args.frame_id),
                     Parameter("require_payload", value=float(args.require_payload)),
                     Parameter("method", value=args.method)]
        try:
            node = ros.create_node(problem, args.name, parameter_overrides=overrides)
        except MissingDependencyError as e:
            print(f"harp-nlp: error: {e}", file=sys.stderr)
            return EXIT_INPUT
        except (ProblemError, ValueError) as e:  # a bad name, or a -p value the node refuses
            raise ProblemError(str(e), key="--ros-args" if args.ros_args else "--name", file=args.file) from None

        def _terminate(signum, frame):          # SIGTERM (kill, a service manager) stops it like Ctrl-C
            raise KeyboardInterrupt
        signal.signal(signal.SIGTERM, _terminate)
        print(f"harp-nlp ros2: {args.file}: node {node.get_fully_qualified_name()}, "
              f"{problem.robot.links} links, listening on {node.get_fully_qualified_name()}/joint_state "
              "(Ctrl-C to stop)", flush=True)
        try:
            rclpy.spin(node)
        except (KeyboardInterrupt, ExternalShutdownException):
            print("harp-nlp ros2: stopped", file=sys.stderr)
        node.destroy_node()
    finally:
        if rclpy.ok():
            rclpy.shutdown()
    return EXIT_OK
