"""plan_shape against the best of many random shapes pulled onto the same target.

    python examples/05_plan_vs_random.py [--shapes 2000] [--seed 0] [--targets 5]

The baseline (the same as tests/test_planning_plan.py's, with 2,000 shapes instead of 200):
random shapes within the joint limit (per shape a bend scale, per joint a bend up to it,
bending directions a random walk), each pulled onto the target by damped least squares on the
tip position, scored by the closed-form payload. Prints both payloads for several targets: the
table of the manual's planning guide (docs/guide/planning.md).
"""
from __future__ import annotations

import argparse
import importlib.util
import sys
import time
from pathlib import Path

import numpy as np

import harp_nlp

ROOT = Path(__file__).resolve().parents[1]
TARGETS = [(0.15, 0.0, -0.05), (0.16, 0.0, 0.0), (0.14, 0.05, 0.0), (0.10, 0.05, -0.08), (0.13, -0.06, -0.02)]


def baseline():
    """The test's baseline function (one statement of it)."""
    spec = importlib.util.spec_from_file_location("tpp", ROOT / "tests" / "test_planning_plan.py")
    sys.path.insert(0, str(ROOT / "tests"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.random_pulled_shapes


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--shapes", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--targets", type=int, default=len(TARGETS), help="how many of the targets")
    args = ap.parse_args(argv)
    pull = baseline()
    problem = harp_nlp.load_problem(ROOT / "problems" / "straight.yaml")
    robot = problem.robot
    rng = np.random.default_rng(args.seed)
    print(f"{'target [m]':<24} {'reached':>8} {'best random [N]':>16} {'plan [N]':>9} {'ratio':>6}"
          f" {'plan time [s]':>14}")
    for target in TARGETS[:args.targets]:
        phi, theta = pull(robot, np.array(target), args.shapes, rng)
        best = 0.0
        if len(phi):
            best = harp_nlp.solve_batch(robot, phi, theta, np.tile(problem.tensions, (len(phi), 1)),
                                          np.tile(problem.load_direction, (len(phi), 1)))["payload"].max()
        t0 = time.perf_counter()
        plan = harp_nlp.plan_shape(problem, target)
        dt = time.perf_counter() - t0
        ratio = plan.payload / best if best > 0 else float("inf")
        print(f"{str(list(target)):<24} {len(phi):>8} {best:>16.4f} {plan.payload:>9.4f} {ratio:>6.2f}"
              f" {dt:>14.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
