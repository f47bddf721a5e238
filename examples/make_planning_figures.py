"""The README's planning figures, in docs/figures/.

    python examples/make_planning_figures.py        # needs the planning extra for the OMPL figure
"""
from __future__ import annotations

import importlib.util
from pathlib import Path

import harp_nlp
from harp_nlp.planning import plots

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "docs" / "figures"
TARGET = (0.15, 0.0, -0.05)
OBSTACLES = [(0.0925, 0.0256, -0.032, 0.006), (0.0925, -0.0256, -0.032, 0.006)]


def main() -> None:
    straight = harp_nlp.load_problem(ROOT / "problems" / "straight.yaml")
    plan = harp_nlp.plan_shape(straight, TARGET, obstacles=OBSTACLES)
    print(plots.planned_snake(plan, OUT / "plan_obstacles.png", OBSTACLES, reference=straight))
    vs = harp_nlp.load_problem(ROOT / "problems" / "vertical_s.yaml")
    dep = harp_nlp.plan_deployment(vs, require_payload=1.5)
    print(plots.payload_by_depth(dep, OUT / "deploy_vertical_s.png"))
    spec = importlib.util.spec_from_file_location("ompl_planner", ROOT / "examples" / "ompl_planner.py")
    ex = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(ex)
    problem, goal, obstacles = ex.scenario()
    out = ex.plan_path(problem, goal.problem, obstacles, time_budget=20.0)
    if out["exact"]:
        ex.plot(problem, goal, out["path"], obstacles, OUT / "ompl_path.png")
        print(OUT / "ompl_path.png")


if __name__ == "__main__":
    main()
