"""``harp-nlp bench``: time every method on problems, against the paper's sweep in the same run.

For each problem and method: *cold* is the first call in a fresh solver (for the NLP, building
the CasADi/IPOPT program included); *warm* is the median, min and max of repeated calls of the
whole ``solve`` (wrenches included). ``nlp+warm`` re-solves a sequence of nearby problems
(tensions stepped by 0.01 N) with one :class:`WarmStart` handle. The ratio is the sweep's warm median over
the method's, both measured here; ``max_dpayload`` is the largest per-link |payload - closed form|.
The batch row times :func:`payload_batch` on random 20-link snakes.
"""
from __future__ import annotations

import datetime
import os
import platform
import statistics
import time
import tracemalloc
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from ..solvers.closed_form import ClosedForm, payload_batch
from ..solvers.nlp import PayloadNLP, WarmStart
from ..options import Options
from ..model.problem import Problem
from ..solvers.result import Result
from ..model.robot import Robot
from ..solvers.sweep import Sweep

METHODS = ("nlp", "nlp+warm", "closed-form", "sweep")


def _timed(call: Callable[[], Any]) -> tuple[float, Any]:
    t = time.perf_counter()
    out = call()
    return time.perf_counter() - t, out


def _result(problem: Problem, solver: Any, **kw: Any) -> Result:
    return Result(links=solver.solve(problem.wrenches(), problem.robot, **kw), method=solver.method,
                  time_s=0.0, name=problem.name)


def bench_problem(problem: Problem, repeat: int = 20, sweep_repeat: int = 2,
                  methods: Sequence[str] = METHODS, progress: Callable[[str], None] = lambda s: None
                  ) -> dict[str, Any]:
    """Timings, agreement with the closed form and work counts of every method on one problem."""
    exact = np.array(_result(problem, ClosedForm()).per_link)
    rows: dict[str, dict[str, Any]] = {}
    for method in methods:
        progress(f"{problem.name}: {method}")
        n = sweep_repeat if method == "sweep" else repeat
        if method in ("nlp", "nlp+warm"):
            solver = PayloadNLP(Options())                         # fresh: the cold call builds
            warm = WarmStart() if method == "nlp+warm" else None
            calls = [lambda k=k: _result(problem.with_tensions([t + 0.01 * k for t in problem.tensions]),
                                         solver, warm_start=warm) for k in range(n)] if warm else None
        else:
            solver = Sweep() if method == "sweep" else ClosedForm()
            calls = None
        cold, res = _timed(lambda: _result(problem, solver))
        times = []
        for k in range(n):
            dt, r = _timed(calls[k] if calls else (lambda: _result(problem, solver)))
            times.append(dt)
            res = r if not calls else res
        per = np.array(res.per_link)
        finite = np.isfinite(per) & np.isfinite(exact)
        same = bool(np.all(np.isinf(per) == np.isinf(exact)))
        row = {"cold_ms": cold * 1e3, "warm_median_ms": statistics.median(times) * 1e3,
               "warm_min_ms": min(times) * 1e3, "warm_max_ms": max(times) * 1e3, "repeat": n,
               "payload": res.payload, "status": res.status,
               "max_dpayload": float(np.abs(per[finite] - exact[finite]).max()) if same else None}
        if method.startswith("nlp"):
            row["ipopt_iterations"] = res.links[0].iterations
            if warm:
                row["ipopt_iterations"] = warm.iterations
        if method == "sweep":
            row["lm_solves"] = sum(l.extra.get("lm_solves", 0) for l in res.links)
            row["restarts"] = sum(l.extra.get("restarts", 0) for l in res.links)
        rows[method] = row
    if "sweep" in rows:
        for row in rows.values():
            row["speedup_vs_sweep"] = rows["sweep"]["warm_median_ms"] / row["warm_median_ms"]
    return {"problem": problem.name, "methods": rows}


def bench_batch(snakes: int = 1000, seed: int = 0, robot: Robot = Robot()) -> dict[str, Any]:
    """Closed-form throughput over random 20-link snakes (bends up to 8 deg, any load direction)."""
    rng = np.random.default_rng(seed)
    n = robot.links
    phi, theta = np.deg2rad(rng.uniform(-8, 8, (snakes, n))), rng.uniform(-np.pi, np.pi, (snakes, n))
    T = rng.uniform(5, 35, (snakes, 1)) + rng.uniform(-2, 2, (snakes, robot.tendons))
    u = rng.normal(size=(snakes, 3))
    payload_batch(robot, phi[:10], theta[:10], T[:10], u[:10])          # warm the code paths
    times = [_timed(lambda: payload_batch(robot, phi, theta, T, u))[0] for _ in range(5)]
    best = min(times)
    return {"snakes": snakes, "links": n, "best_s": best,
            "joint_payloads_per_s": snakes * n / best}


def bench_memory(snakes: int, seed: int = 0, robot: Robot = Robot()) -> dict[str, Any]:
    """Peak memory traced while :func:`payload_batch` solves ``snakes`` random snakes."""
    rng = np.random.default_rng(seed)
    n = robot.links
    args = (np.deg2rad(rng.uniform(-8, 8, (snakes, n))), rng.uniform(-np.pi, np.pi, (snakes, n)),
            rng.uniform(5, 35, (snakes, robot.tendons)), rng.normal(size=(snakes, 3)))
    tracemalloc.start()
    base = tracemalloc.get_traced_memory()[0]
    dt, _ = _timed(lambda: payload_batch(robot, *args))
    peak = tracemalloc.get_traced_memory()[1] - base
    tracemalloc.stop()
    inputs = sum(a.nbytes for a in args)
    return {"snakes": snakes, "peak_bytes": peak, "input_bytes": inputs, "time_s": dt}


def machine() -> dict[str, Any]:
    import casadi

    model = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            model = next(l.split(":", 1)[1].strip() for l in f if l.startswith("model name"))
    except (OSError, StopIteration):
        pass
    return {"cpu": model, "cores": os.cpu_count(), "affinity": len(os.sched_getaffinity(0))
            if hasattr(os, "sched_getaffinity") else None, "python": platform.python_version(),
            "numpy": np.__version__, "casadi": casadi.__version__,
            "date": datetime.date.today().isoformat()}


def table(report: dict[str, Any]) -> str:
    """The report as a text table."""
    m = report["machine"]
    lines = [f"machine: {m['cpu']}, {m['cores']} cores ({m['affinity']} usable), Python {m['python']},"
             f" CasADi {m['casadi']}, NumPy {m['numpy']}, {m['date']}",
             "paper: MATLAB fsolve sweep, i7-11700: 2-3 s per link, 45-55 s per 20-link snake", "",
             f"{'problem':<34} {'method':<12} {'cold ms':>9} {'median ms':>10} {'min':>9} {'max':>9}"
             f" {'x sweep':>8} {'max|dP| N':>10}  counts"]
    for r in report["problems"]:
        for i, (method, row) in enumerate(r["methods"].items()):
            counts = ", ".join(f"{k.replace('_', ' ')} {row[k]}" for k in
                               ("ipopt_iterations", "lm_solves", "restarts") if k in row)
            dp = "-" if row["max_dpayload"] is None else f"{row['max_dpayload']:.1e}"
            ratio = f"{row['speedup_vs_sweep']:.0f}" if "speedup_vs_sweep" in row else "-"
            lines.append(f"{(r['problem'] if i == 0 else ''):<34.34} {method:<12} {row['cold_ms']:>9.2f}"
                         f" {row['warm_median_ms']:>10.3f} {row['warm_min_ms']:>9.3f}"
                         f" {row['warm_max_ms']:>9.3f} {ratio:>8} {dp:>10}  {counts}")
    if report.get("batch"):
        b = report["batch"]
        lines += ["", f"closed-form batch: {b['snakes']} random {b['links']}-link snakes in"
                  f" {b['best_s'] * 1e3:.0f} ms = {b['joint_payloads_per_s']:,.0f} joint payloads/s"]
    if report.get("memory"):
        mem = report["memory"]
        lines.append(f"closed-form memory: {mem['snakes']:,} snakes, peak {mem['peak_bytes'] / 2**20:.0f} MiB"
                     f" traced (inputs {mem['input_bytes'] / 2**20:.0f} MiB), {mem['time_s']:.1f} s")
    return "\n".join(lines)
