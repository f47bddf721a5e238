"""Regenerate the manual's planning figures: a plan between two obstacles, a deployment, an OMPL path.

    python examples/08_make_planning_figures.py [--out docs/figures] [--only NAME ...] [--no-ompl]

It writes docs/figures/plan_obstacles.png (plan_shape between two obstacles, beside the straight
snake), docs/figures/deploy_vertical_s.png (payload and least total tension by insertion depth)
and, with the planning extra (OMPL), docs/figures/ompl_path.png (RRT-Connect's path from
examples/04_ompl_planner.py). ``--only deploy_vertical_s`` makes one of them (the tests do that).
"""
from __future__ import annotations

import argparse
import importlib.util
from pathlib import Path

import harp_nlp
from harp_nlp.planning import plots

ROOT = Path(__file__).resolve().parents[1]
TARGET = (0.15, 0.0, -0.05)
OBSTACLES = [(0.0925, 0.0256, -0.032, 0.006), (0.0925, -0.0256, -0.032, 0.006)]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "figures", help="directory of the figures")
    ap.add_argument("--no-ompl", action="store_true", help="skip the OMPL figure")
    ap.add_argument("--only", nargs="+", metavar="NAME", help="only these figures (file stems)")
    args = ap.parse_args()
    OUT = args.out
    wanted = lambda name: not args.only or name in args.only        # noqa: E731
    if wanted("plan_obstacles"):
        straight = harp_nlp.load_problem(ROOT / "problems" / "straight.yaml")
        plan = harp_nlp.plan_shape(straight, TARGET, obstacles=OBSTACLES)
        print(plots.planned_snake(plan, OUT / "plan_obstacles.png", OBSTACLES, reference=straight))
    if wanted("deploy_vertical_s"):
        vs = harp_nlp.load_problem(ROOT / "problems" / "vertical_s.yaml")
        dep = harp_nlp.plan_deployment(vs, require_payload=1.5)
        print(plots.payload_by_depth(dep, OUT / "deploy_vertical_s.png"))
    if args.no_ompl or not wanted("ompl_path"):
        return
    spec = importlib.util.spec_from_file_location("ompl_planner", ROOT / "examples" / "04_ompl_planner.py")
    ex = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(ex)
    problem, goal, obstacles = ex.scenario()
    out = ex.plan_path(problem, goal.problem, obstacles, time_budget=20.0)
    if out["exact"]:
        ex.plot(problem, goal, out["path"], obstacles, OUT / "ompl_path.png")
        print(OUT / "ompl_path.png")


if __name__ == "__main__":
    main()
