"""OMPL plans a HARP's change of shape while it holds a load; harp_nlp is its validity checker.

    pip install '.[planning]'                # OMPL's Python bindings (the `ompl` package)
    python examples/04_ompl_planner.py [--time 5] [--plot path.png]

The path it finds is docs/figures/ompl_path.png (drawn by examples/08_make_planning_figures.py).

The problem. The snake has been deployed straight (through a straight port, say) and carries
a 1.6 N tool at its tip. It must reshape to reach a target below and ahead of it, around a
spherical obstacle, and never drop the tool on the way: every intermediate shape must hold the
load (no joint slips at any load up to 1.6 N, at the tendon tensions it keeps) and keep every
link off the obstacle. Shapes that curl up, or bend more than the joints hold, fail on the way.

The choices, and why:

- **State space**: R^(2n), the joints' rotation vectors (a_i, b_i) = phi_i (cos theta_i,
  sin theta_i) (harp_nlp's "vector" chart), bounded by the joint limit. The paper's (phi,
  theta) would be a poor space for a sampling planner: theta is undefined at the straight
  joint (the start), and (phi, theta) and (-phi, theta + pi) are one shape. In (a, b) every
  shape is one point, the straight snake is the origin, and OMPL's straight-line interpolation
  bends each joint smoothly through it. Samples outside the round joint limit are invalid.
- **Start**: the straight snake, the shape the HARP is in after a straight deployment.
- **Goal**: the shape `harp_nlp.plan_shape` returns for the target with the obstacle: the
  payload-maximising shape that reaches it. So the planner answers a real question: can the
  snake get from where it is to the best shape for the task, carrying the tool all the way?
- **Validity**: `harp_nlp.ValidityChecker`: the closed-form payload (through `solve_batch`,
  one snake) is at least 1.1 x the load and every link clears the obstacle by 1 mm. OMPL
  checks motions at a finite resolution; the 10 % and 1 mm margins are what keep the shapes
  between two checked states valid too (the test checks the returned path densely with
  `harp_nlp.solve`, against the load itself).
- **RRT-Connect's range** is 0.2 rad (OMPL's default would be 0.66 here). Most random states
  of this 40-dimensional box are shapes that no snake holds (random bends make joints slip
  unloaded), so long steps toward them fail; short steps grow both trees through the thin
  set of shapes that hold.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

import harp_nlp
from harp_nlp.planning import blocks

ROOT = Path(__file__).resolve().parents[1]
TARGET = (0.15, 0.0, -0.05)              # m: ahead and below
OBSTACLE = (0.11, 0.0, -0.025, 0.008)    # m: a sphere between the straight snake and the target
LOAD = 1.6                               # N: the tool the snake carries
MARGIN, CLEARANCE = 0.10, 1e-3           # validity margins (see the docstring)
RANGE = 0.2                              # rad: RRT-Connect's longest step (see the docstring)
RESOLUTION = 0.002                       # OMPL's motion-check resolution, fraction of the extent


def ompl():
    """OMPL's base and geometric modules, or a one-line message naming the extra."""
    try:
        from ompl import base as ob, geometric as og, util as ou
    except ImportError:
        raise harp_nlp.errors.MissingDependencyError(
            "the OMPL planner needs OMPL's Python bindings: pip install '.[planning]' in the clone") from None
    return ob, og, ou


def scenario():
    """The problem (straight snake, file tensions), the goal shape from plan_shape, obstacles."""
    problem = harp_nlp.load_problem(ROOT / "problems" / "straight.yaml")
    plan = harp_nlp.plan_shape(problem, TARGET, obstacles=[OBSTACLE])
    return problem, plan, [OBSTACLE]


def plan_path(problem, goal_problem, obstacles, load=LOAD, time_budget=5.0, seed=1,
              max_bend_deg=None, simplify=True) -> dict:
    """RRT-Connect from the straight snake to ``goal_problem``'s shape, with harp_nlp as the
    validity checker. Returns the path as an (m, 2n) array in the vector chart, and counts."""
    ob, og, ou = ompl()
    ou.setLogLevel(ou.LOG_WARN)
    ou.RNG.setSeed(seed)
    n = problem.robot.links
    limit = np.deg2rad(max_bend_deg or problem.robot.max_bend_deg or harp_nlp.planning.plan.DEFAULT_MAX_BEND_DEG)
    checker = harp_nlp.ValidityChecker(problem, require_payload=load, obstacles=obstacles, margin=MARGIN,
                                       clearance=CLEARANCE, max_bend_deg=np.degrees(limit))
    space = ob.RealVectorStateSpace(2 * n)
    bounds = ob.RealVectorBounds(2 * n)
    bounds.setLow(-limit)
    bounds.setHigh(limit)
    space.setBounds(bounds)
    ss = og.SimpleSetup(space)

    def valid(state) -> bool:
        q = np.fromiter((state[i] for i in range(2 * n)), float, 2 * n)
        return checker.vector(q[:n], q[n:])

    ss.setStateValidityChecker(valid)
    si = ss.getSpaceInformation()
    si.setStateValidityCheckingResolution(RESOLUTION)
    start, goal = space.allocState(), space.allocState()
    a, b = blocks.to_vector(goal_problem.shape.phi, goal_problem.shape.theta)
    for i, x in enumerate(np.r_[a, b]):
        start[i], goal[i] = 0.0, float(x)
    ss.setStartAndGoalStates(start, goal)
    planner = og.RRTConnect(si)
    planner.setRange(RANGE)
    ss.setPlanner(planner)
    t0 = time.perf_counter()
    status = ss.solve(time_budget)
    exact = bool(status) and ss.haveExactSolutionPath()
    path = None
    if exact:
        if simplify:
            ss.simplifySolution()
        p = ss.getSolutionPath()
        path = np.array([[p.getState(k)[i] for i in range(2 * n)] for k in range(p.getStateCount())])
    return {"path": path, "status": status.asString(), "exact": exact, "checks": checker.calls,
            "resolution": RESOLUTION * space.getMaximumExtent(),      # rad, between checked states
            "time_s": time.perf_counter() - t0, "start_valid": checker.vector(np.zeros(n), np.zeros(n)),
            "goal_valid": checker.vector(a, b)}


def densify(path: np.ndarray, step: float) -> np.ndarray:
    """The path's straight segments (OMPL's interpolation in R^(2n)) sampled at most ``step``
    apart (Euclidean, rad)."""
    out = [path[:1]]
    for p, q in zip(path[:-1], path[1:]):
        k = max(1, int(np.ceil(np.linalg.norm(q - p) / step)))
        out.append(p + (q - p) * (np.arange(1, k + 1)[:, None] / k))
    return np.concatenate(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--time", type=float, default=5.0, help="OMPL's time budget, s")
    ap.add_argument("--plot", help="PNG of the start, the goal and the path's shapes")
    args = ap.parse_args(argv)
    problem, plan, obstacles = scenario()
    print(f"goal: plan_shape to {list(TARGET)} m around the obstacle: payload {plan.payload:.3f} N")
    out = plan_path(problem, plan.problem, obstacles, time_budget=args.time)
    print(f"RRT-Connect: {out['status']} in {out['time_s']:.2f} s, {out['checks']} validity checks"
          f" ({1e3 * out['time_s'] / max(out['checks'], 1):.2f} ms each, OMPL included)")
    if not out["exact"]:
        return 1
    dense = densify(out["path"], out["resolution"] / 2)
    n = problem.robot.links
    worst = min(harp_nlp.solve(blocks.with_solution(problem, q[:n], q[n:], chart="vector")).payload
                for q in dense)
    print(f"path: {len(out['path'])} states; {len(dense)} interpolated states checked with solve: "
          f"least payload {worst:.3f} N (the load is {LOAD} N)")
    if args.plot:
        plot(problem, plan, out["path"], obstacles, args.plot)
    return 0


def plot(problem, plan, path, obstacles, file):
    """The shapes along the path (start dark, goal light), from the side and from above."""
    from harp_nlp.model.kinematics import link_frames
    from harp_nlp.studies.plots import _finish, _pyplot

    plt = _pyplot()
    n, L = problem.robot.links, problem.robot.link_length
    fig, axes = plt.subplots(2, 1, figsize=(7, 6.4), sharex=True)
    dense = densify(path, 0.05)
    for ax, (j, name) in zip(axes, ((2, "z"), (1, "y"))):
        for k, q in enumerate(dense):
            _, O = link_frames(np.hypot(q[:n], q[n:]), np.arctan2(q[n:], q[:n]), L)
            ax.plot(O[:, 0] * 1e3, O[:, j] * 1e3, color=plt.cm.viridis(k / max(len(dense) - 1, 1)), lw=1)
        for o in obstacles:
            ax.add_patch(plt.Circle((o[0] * 1e3, o[j] * 1e3), o[3] * 1e3, color="tab:orange", alpha=0.4))
        ax.plot(TARGET[0] * 1e3, TARGET[j] * 1e3, "r*", ms=12, label="target")
        ax.set(ylabel=f"{name} [mm]", aspect="equal")
        ax.grid(alpha=0.3)
    axes[0].set_title(f"RRT-Connect from straight to the planned shape, holding {LOAD} N\n"
                      "(side view, then from above; start dark, goal light)", fontsize=10)
    axes[1].set_xlabel("x [mm]")
    axes[0].legend(fontsize=8)
    _finish(fig, None, file)


if __name__ == "__main__":
    sys.exit(main())
