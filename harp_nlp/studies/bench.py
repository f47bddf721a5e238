"""``harp-nlp bench``: time every method on problems, against the paper's sweep in the same run.

For each problem and method: *cold* is the first call in a fresh solver (for the NLP, building
the CasADi/IPOPT program included); *warm* is the median, min and max of repeated calls of the
whole ``solve`` (wrenches included). ``nlp+warm`` re-solves a sequence of nearby problems
(tensions stepped by 0.01 N) with ``warm_start=True``. The ratio is the sweep's warm median over
the method's, both measured here; ``max_dpayload`` is the largest per-link |payload - closed form|.
The batch rows time :func:`payload_batch` on random 20-link snakes, against this core's scalar
bound (:func:`scalar_bound`), and one snake per call (a planner's validity check); they say
whether the compiled kernel or the numpy closed form ran.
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

from ..solvers import kernel
from ..solvers.closed_form import ClosedForm, payload_batch
from ..solvers.nlp import PayloadNLP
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
            warm = method == "nlp+warm"
            calls = [lambda k=k: _result(problem.with_tensions([t + 0.01 * k for t in problem.tensions]),
                                         solver, warm_start=True) for k in range(n)] if warm else None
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
                row["ipopt_iterations"] = solver.last_stats.get("iter_count")
        if method == "sweep":
            row["lm_solves"] = sum(l.extra.get("lm_solves", 0) for l in res.links)
            row["restarts"] = sum(l.extra.get("restarts", 0) for l in res.links)
        rows[method] = row
    if "sweep" in rows:
        for row in rows.values():
            row["speedup_vs_sweep"] = rows["sweep"]["warm_median_ms"] / row["warm_median_ms"]
    return {"problem": problem.name, "methods": rows}


#: Work per joint of the closed form (a count of its operations, README "Performance"):
#: flops, square roots, divisions, sin/cos pairs.
JOINT_WORK = {"flops": 1100, "sqrt": 17, "div": 28, "sincos": 2}


def _random_snakes(snakes: int, seed: int, robot: Robot) -> tuple[np.ndarray, ...]:
    """phi, theta, tensions, directions of random snakes: bends up to 8 deg, any load direction."""
    rng = np.random.default_rng(seed)
    n = robot.links
    phi, theta = np.deg2rad(rng.uniform(-8, 8, (snakes, n))), rng.uniform(-np.pi, np.pi, (snakes, n))
    T = rng.uniform(5, 35, (snakes, 1)) + rng.uniform(-2, 2, (snakes, robot.tendons))
    return phi, theta, T, rng.normal(size=(snakes, 3))


def scalar_bound() -> dict[str, Any] | None:
    """This core's scalar bound on closed-form joints per second, from :data:`JOINT_WORK` and
    the scalar rates measured here by the compiled kernel (best of 3): the arithmetic and the
    divider (square roots, divisions) overlap at best, the sin/cos calls add. None without
    the kernel."""
    if not kernel.available():
        return None
    runs = [kernel._lib.rates(20_000_000) for _ in range(3)]
    flops, sqrts, divs, sincos = (max(r[k] for r in runs) for k in range(4))
    w = JOINT_WORK
    seconds = max(w["flops"] / flops, w["sqrt"] / sqrts + w["div"] / divs) + w["sincos"] / sincos
    return {"flops_per_s": flops, "sqrt_per_s": sqrts, "div_per_s": divs, "sincos_per_s": sincos,
            "joints_per_s": 1.0 / seconds}


def bench_single(calls: int = 1000, seed: int = 1, robot: Robot = Robot()) -> dict[str, Any]:
    """One snake per :func:`payload_batch` call (a planner's validity check), ``calls`` random
    snakes in turn: median and min time per call."""
    phi, theta, T, u = _random_snakes(calls, seed, robot)
    payload_batch(robot, phi[:1], theta[:1], T[0], u[0])
    times = [_timed(lambda: payload_batch(robot, phi[k:k + 1], theta[k:k + 1], T[k], u[k]))[0]
             for k in range(calls)]
    return {"calls": calls, "links": robot.links, "median_s": statistics.median(times), "min_s": min(times)}


def bench_batch(snakes: int = 1000, seed: int = 0, robot: Robot = Robot(), repeat: int = 20) -> dict[str, Any]:
    """Closed-form throughput over random 20-link snakes (best of ``repeat`` runs), as a fraction
    of :func:`scalar_bound`, and :func:`bench_single`; ``path`` says which closed form ran."""
    phi, theta, T, u = _random_snakes(snakes, seed, robot)
    payload_batch(robot, phi[:10], theta[:10], T[:10], u[:10])          # warm the code paths
    times = [_timed(lambda: payload_batch(robot, phi, theta, T, u))[0] for _ in range(repeat)]
    best = min(times)
    rate = snakes * robot.links / best
    bound = scalar_bound()
    return {"snakes": snakes, "links": robot.links, "path": kernel.PATH, "repeat": repeat, "best_s": best,
            "median_s": statistics.median(times), "joint_payloads_per_s": rate, "scalar_bound": bound,
            "fraction_of_bound": None if bound is None else rate / bound["joints_per_s"],
            "single_snake": bench_single(robot=robot)}


def bench_memory(snakes: int, seed: int = 0, robot: Robot = Robot()) -> dict[str, Any]:
    """Peak memory traced while :func:`payload_batch` solves ``snakes`` random snakes."""
    args = _random_snakes(snakes, seed, robot)
    tracemalloc.start()
    base = tracemalloc.get_traced_memory()[0]
    dt, _ = _timed(lambda: payload_batch(robot, *args))
    peak = tracemalloc.get_traced_memory()[1] - base
    tracemalloc.stop()
    inputs = sum(a.nbytes for a in args)
    return {"snakes": snakes, "peak_bytes": peak, "input_bytes": inputs, "time_s": dt, "path": kernel.PATH}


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
        lines += ["", f"closed-form batch ({b['path']} closed form): {b['snakes']} random {b['links']}-link snakes"
                  f" in {b['best_s'] * 1e3:.1f} ms (best of {b['repeat']}; median {b['median_s'] * 1e3:.1f} ms)"
                  f" = {b['joint_payloads_per_s']:,.0f} joint payloads/s"]
        bound = b.get("scalar_bound")
        if bound:
            w = JOINT_WORK
            lines.append(f"  = {b['fraction_of_bound']:.0%} of this core's scalar bound, {bound['joints_per_s']:,.0f}"
                         f" joints/s ({w['flops']} flops at {bound['flops_per_s'] / 1e9:.1f} Gflop/s, {w['sqrt']} sqrt"
                         f" at {bound['sqrt_per_s'] / 1e6:.0f} M/s and {w['div']} div at {bound['div_per_s'] / 1e6:.0f} M/s"
                         f" overlapped, + {w['sincos']} sin/cos pairs at {bound['sincos_per_s'] / 1e6:.0f} M/s)")
        one = b["single_snake"]
        lines.append(f"one {one['links']}-link snake through payload_batch: median {one['median_s'] * 1e6:.0f} us,"
                     f" min {one['min_s'] * 1e6:.0f} us over {one['calls']} calls")
    if report.get("memory"):
        mem = report["memory"]
        lines.append(f"closed-form memory: {mem['snakes']:,} snakes, peak {mem['peak_bytes'] / 2**20:.0f} MiB"
                     f" traced (inputs {mem['input_bytes'] / 2**20:.0f} MiB), {mem['time_s']:.1f} s")
    return "\n".join(lines)
