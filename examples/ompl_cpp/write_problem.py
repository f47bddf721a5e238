"""Write the problem of examples/04_ompl_planner.py for the C++ planner (harp_ompl PROBLEM.txt):
the straight snake of problems/straight.yaml, the tool it carries, the obstacle, the margins and
the goal shape that ``harp_nlp.plan_shape`` plans for the target.

    python examples/ompl_cpp/write_problem.py > problem.txt
"""
from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def python_example():
    """examples/04_ompl_planner.py as a module (its scenario and constants)."""
    spec = importlib.util.spec_from_file_location("ompl_planner", HERE.parent / "04_ompl_planner.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def problem_text(problem, goal_phi, goal_theta, obstacles, load: float, margin: float, clearance: float,
                 max_bend_deg: float, time: float = 5.0, seed: int = 1, range_: float = 0.2,
                 resolution: float = 0.002) -> str:
    """The PROBLEM.txt of harp_ompl for a :class:`harp_nlp.Problem` and a goal shape (rad)."""
    r = problem.robot
    num = lambda xs: " ".join(repr(float(x)) for x in np.atleast_1d(xs))  # noqa: E731
    lines = [f"# {problem.name}: RRT-Connect from straight to the planned shape, holding {load} N",
             f"links {r.links}", f"tendon_angles_deg {num(r.tendon_angles_deg)}"]
    lines += [f"{k} {num(getattr(r, k))}" for k in ("link_length", "tendon_radius", "channel_length",
                                                    "contact_radius", "ring_radius", "friction", "link_mass")]
    lines += [f"tendon_friction {num(getattr(r, 'tendon_friction', 0.0))}", f"com {num(r.center_of_mass)}",
              f"tensions {num(problem.tensions)}", f"direction {num(problem.load_direction)}",
              f"point {num(problem.load_point)}", f"gravity {num(problem.gravity)}",
              f"require_payload {num(load)}", f"margin {num(margin)}", f"clearance {num(clearance)}",
              f"max_bend_deg {num(max_bend_deg)}", *(f"obstacle {num(o)}" for o in obstacles),
              f"goal_phi {num(goal_phi)}", f"goal_theta {num(goal_theta)}", f"time {num(time)}",
              f"seed {seed}", f"range {num(range_)}", f"resolution {num(resolution)}"]
    return "\n".join(lines) + "\n"


def main() -> int:
    ex = python_example()
    import harp_nlp
    problem, plan, obstacles = ex.scenario()
    limit = problem.robot.max_bend_deg or harp_nlp.planning.plan.DEFAULT_MAX_BEND_DEG
    sys.stdout.write(problem_text(problem, plan.problem.shape.phi, plan.problem.shape.theta, obstacles, ex.LOAD,
                                  ex.MARGIN, ex.CLEARANCE, limit, range_=ex.RANGE, resolution=ex.RESOLUTION))
    return 0


if __name__ == "__main__":
    sys.exit(main())
