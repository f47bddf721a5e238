"""Speed of the planning layer, on the 20-link prototype (run it pinned to one core).

    taskset -c 0 python examples/09_bench_planning.py [--repeat 5] [--checks 2000] [--targets 5] [--json]

- plan: plan_shape per target, the first call (building the programs) and warm calls;
- deploy: the payload at 20 depths; and with a required payload (least tensions per depth);
- validity: one ValidityChecker call (the closed-form payload of one snake through
  payload_batch, and the obstacle test), and payload_batch on one snake alone.

Targets (issue 8): plan <= 2 s per target, deploy <= 0.5 s, validity <= 0.2 ms per call.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

import harp_nlp

ROOT = Path(__file__).resolve().parents[1]
TARGETS = [(0.15, 0.0, -0.05), (0.16, 0.0, 0.0), (0.14, 0.05, 0.0), (0.10, 0.05, -0.08), (0.13, -0.06, -0.02)]


def timed(f, repeat):
    out = []
    for _ in range(repeat):
        t = time.perf_counter()
        f()
        out.append(time.perf_counter() - t)
    return out


def stats(ts):
    return {"min": float(np.min(ts)), "median": float(np.median(ts)), "max": float(np.max(ts)), "n": len(ts)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--checks", type=int, default=2000)
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--targets", type=int, default=len(TARGETS), help="how many of the targets")
    args = ap.parse_args(argv)
    problem = harp_nlp.load_problem(ROOT / "problems" / "straight.yaml")
    cold, plan = float("nan"), [float("nan")]
    if args.targets:                                          # --targets 0: no plan timings
        t = time.perf_counter()
        harp_nlp.plan_shape(problem, TARGETS[0])
        cold = time.perf_counter() - t
        plan = [timed(lambda: harp_nlp.plan_shape(problem, x), 1)[0] for x in TARGETS[:args.targets]]
    vs = harp_nlp.load_problem(ROOT / "problems" / "vertical_s.yaml")
    harp_nlp.plan_deployment(vs)
    dep = timed(lambda: harp_nlp.plan_deployment(vs), args.repeat)
    dep_req = timed(lambda: harp_nlp.plan_deployment(vs, require_payload=1.5), max(1, args.repeat // 2))
    rng = np.random.default_rng(0)
    shapes = [(np.deg2rad(rng.uniform(0, 5, 20)), rng.uniform(-np.pi, np.pi, 20)) for _ in range(args.checks)]
    checker = harp_nlp.ValidityChecker(problem, require_payload=1.0, obstacles=[(0.11, 0.0, -0.025, 0.008)])
    checker(*shapes[0])
    per_call = []
    for k in range(0, args.checks, 100):                      # batches of 100 calls, time per call
        t = time.perf_counter()
        for s in shapes[k:k + 100]:
            checker(*s)
        per_call.append((time.perf_counter() - t) / len(shapes[k:k + 100]))
    r = problem.robot
    one = []
    for k in range(0, args.checks, 100):
        t = time.perf_counter()
        for phi, theta in shapes[k:k + 100]:
            harp_nlp.solve_batch(r, phi[None], theta[None], np.array([problem.tensions]),
                                   np.array([problem.load_direction]))
        one.append((time.perf_counter() - t) / len(shapes[k:k + 100]))
    report = {"plan_cold_s": cold, "plan_warm_s": stats(plan), "deploy_20_depths_s": stats(dep),
              "deploy_require_20_depths_s": stats(dep_req), "validity_call_ms": stats(np.array(per_call) * 1e3),
              "payload_batch_one_snake_ms": stats(np.array(one) * 1e3)}
    if args.json:
        print(json.dumps(report))
        return 0
    row = lambda name, s, unit, target: print(f"{name:<44} {s['median']:9.4g} {unit:<3} (min {s['min']:.4g}, "   # noqa: E731
                                              f"max {s['max']:.4g}, n = {s['n']})  target {target}")
    print(f"{'plan, first call (builds the programs)':<44} {cold:9.4g} s")
    row(f"plan, per target (warm, {args.targets} targets)", report["plan_warm_s"], "s", "<= 2 s")
    row("deploy, 20 depths", report["deploy_20_depths_s"], "s", "<= 0.5 s")
    row("deploy --require-payload 1.5, 20 depths", report["deploy_require_20_depths_s"], "s", "(none)")
    row("validity check, per call", report["validity_call_ms"], "ms", "<= 0.2 ms")
    row("payload_batch, one snake", report["payload_batch_one_snake_ms"], "ms", "(the check's core)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
