"""``harp-nlp bench``: time every method on problems, against the paper's sweep in the same run.

For each problem and method: *cold* is the first call in a fresh solver (for the NLP, building
the CasADi/IPOPT program included); *warm* is the median, min and max of repeated calls of the
whole ``solve`` (wrenches included). ``nlp+warm`` re-solves a sequence of nearby problems
(tensions stepped by 0.01 N) with one :class:`WarmStart` handle. The ratio is the sweep's warm median over
the method's, both measured here; ``max_dpayload`` is the largest per-link |payload - closed form|.
The batch rows time :func:`payload_batch` on random 20-link snakes, against this core's scalar
bound (:func:`scalar_bound`), and one snake per call (a planner's validity check); they say
whether the compiled kernel or the numpy closed form ran.

:func:`bench_many` times the batched NLP (:func:`solve_many`) per snake at several numbers of
snakes per IPOPT call, against separate solves, with IPOPT's own per-iteration floor (its time
with the function evaluations excluded, from its timing statistics); :func:`bench_startup`
times ``import harp_nlp`` and the closed-form command end to end, in fresh processes.
:func:`bench_contacts` times the whole-snake program with contacts along the body against the
outer-only NLP of the same snake (:func:`alternate`: calls alternating in one run).
"""
from __future__ import annotations

import datetime
import os
import platform
import statistics
import sys
import time
import tracemalloc
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from ..solvers import kernel
from ..solvers.closed_form import ClosedForm, payload_batch
from ..solvers.nlp import STACK, PayloadNLP, WarmStart
from ..options import Options
from ..model.problem import Problem
from ..solvers.result import Result
from ..model.robot import Robot
from ..model.shapes import Shape
from ..model.tendons import header
from ..solvers.solve import solve, solve_many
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
    return {"problem": problem.name, "tendon_state": problem.tendon_state,
            "tendon_friction": float(problem.robot.tendon_friction), "methods": rows}


#: Work per joint of the closed form (a count of its operations, docs/performance.md):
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


def _has_avx2() -> bool:
    try:
        with open("/proc/cpuinfo") as f:
            return any(l.startswith("flags") and " avx2" in l for l in f)
    except OSError:
        return False


def bench_c(snakes: int = 1000, seed: int = 0, robot: Robot = Robot(), repeat: int = 10) -> dict[str, Any] | None:
    """The C library's own time per snake, one one-snake :func:`payload_batch` call and their
    ratio, on the same ``snakes`` random snakes (:func:`random_snakes`) in one run (best of
    ``repeat`` rounds each, every round all the snakes in turn): ``harp_payload`` from C (its
    checks included, no Python). The planner's :class:`ValidityChecker` is timed against it by
    :func:`harp_nlp.planning.bench.time_checker` (the planning layer, above this one). None
    without the compiled kernel (the C library's Python wrapper)."""
    if not kernel.available():
        return None
    phi, theta, T, u = random_snakes(snakes, seed, robot)
    fields = (robot.links, robot.link_length, robot.tendon_radius, robot.channel_length, robot.contact_radius,
              robot.ring_radius, robot.friction, robot.link_mass, getattr(robot, "tendon_friction", 0.0),
              *map(float, robot.center_of_mass))
    c_s = kernel._lib.time_payload(fields, [float(a) for a in robot.tendon_angles], snakes, phi, theta, T, u,
                                   repeat)[0] / snakes
    one_s = best_round(lambda k: payload_batch(robot, phi[k], theta[k], T[k], u[k]), snakes, max(1, repeat // 2))
    return {"snakes": snakes, "links": robot.links, "repeat": repeat, "c_per_snake_s": c_s,
            "payload_batch_one_s": one_s, "payload_batch_vs_c": one_s / c_s}


def random_snakes(snakes: int, seed: int = 0, robot: Robot = Robot()) -> tuple[np.ndarray, ...]:
    """:func:`_random_snakes` as C-contiguous arrays, the load directions of unit length (the
    snakes :func:`bench_c` times)."""
    phi, theta, T, u = (np.ascontiguousarray(a) for a in _random_snakes(snakes, seed, robot))
    return phi, theta, T, np.ascontiguousarray(u / np.linalg.norm(u, axis=1, keepdims=True))


def best_round(call: Callable[[int], Any], snakes: int, rounds: int) -> float:
    """Seconds per call of ``call(k)`` for k = 0 .. snakes-1 in turn, the best of ``rounds``."""
    times = []
    for _ in range(rounds):
        t = time.perf_counter()
        for k in range(snakes):
            call(k)
        times.append((time.perf_counter() - t) / snakes)
    return min(times)


def bench_batch(snakes: int = 1000, seed: int = 0, robot: Robot = Robot(), repeat: int = 20) -> dict[str, Any]:
    """Closed-form throughput over random 20-link snakes (best of ``repeat`` runs), as a fraction
    of :func:`scalar_bound` and of the AVX2 bound (4 doubles per instruction: 4 x the scalar
    bound, where the CPU has AVX2), :func:`bench_single`, and :func:`bench_c` with the C per-snake
    time against the snake's share of the batch (n joints at the batch's rate); ``path`` says
    which closed form ran."""
    phi, theta, T, u = _random_snakes(snakes, seed, robot)
    payload_batch(robot, phi[:10], theta[:10], T[:10], u[:10])          # warm the code paths
    times = [_timed(lambda: payload_batch(robot, phi, theta, T, u))[0] for _ in range(repeat)]
    best = min(times)
    rate = snakes * robot.links / best
    bound = scalar_bound()
    avx2 = None if bound is None or not _has_avx2() else 4.0 * bound["joints_per_s"]
    c = bench_c(snakes, seed, robot)
    if c is not None:
        c["batch_share_s"] = robot.links / rate
        c["c_vs_batch_share"] = c["c_per_snake_s"] / c["batch_share_s"]
    return {"snakes": snakes, "links": robot.links, "path": kernel.PATH, "repeat": repeat, "best_s": best,
            "median_s": statistics.median(times), "joint_payloads_per_s": rate, "scalar_bound": bound,
            "fraction_of_bound": None if bound is None else rate / bound["joints_per_s"],
            "avx2_bound_joints_per_s": avx2, "fraction_of_avx2_bound": None if avx2 is None else rate / avx2,
            "single_snake": bench_single(robot=robot), "c_library": c, "blocks": bench_blocks(snakes, seed, robot)}


def bench_blocks(snakes: int = 1000, seed: int = 0, robot: Robot = Robot(), repeat: int = 20) -> dict[str, Any] | None:
    """The compiled kernel with the C library's structure-of-arrays block loops (vectorised, an
    AVX2 clone where the CPU has it) against the same kernel doing every joint by itself
    (``one_by_one``), on the same random snakes in one run: ``repeat`` alternating calls each,
    best and median, their ratios, and whether the payloads agree bit for bit. None without the
    kernel. (The ratio against an earlier commit's kernel: ``.ci/bench_previous_kernel.py``.)"""
    if not kernel.available():
        return None
    from ..solvers.closed_form import batch_inputs

    arrays = batch_inputs(robot, *_random_snakes(snakes, seed, robot), (0.0, 0.0, -9.81), (0.0, 0.0, 0.0))
    rows, cap = kernel.robot_rows(robot), Options().load_cap
    run = lambda one: kernel.snakes(rows, *arrays, cap, one_by_one=one)  # noqa: E731
    same = np.array_equal(run(False)[0], run(True)[0], equal_nan=True)      # also warms both paths
    times: dict[bool, list[float]] = {False: [], True: []}
    for _ in range(repeat):
        for one in (False, True):
            times[one].append(_timed(lambda o=one: run(o))[0])
    joints = snakes * robot.links
    return {"snakes": snakes, "links": robot.links, "repeat": repeat, "identical": bool(same),
            "blocks_joints_per_s": joints / min(times[False]), "one_by_one_joints_per_s": joints / min(times[True]),
            "ratio_min": min(times[True]) / min(times[False]),
            "ratio_median": statistics.median(times[True]) / statistics.median(times[False])}


def bench_tendon_friction(problems: Sequence[Problem], mu: float = 0.1, snakes: int = 200, seed: int = 0,
                          repeat: int = 5, robot: Robot = Robot()) -> dict[str, Any]:
    """The cost of tendon friction (docs/model.md §8) on the closed form, as ratios measured in
    this run (best of ``repeat``): the batch of ``snakes`` random snakes of ``robot`` with its
    mu_t = ``mu`` against mu_t = 0 (pulled) and worst against pulled; per shipped problem, the
    closed-form solve likewise, and the worst search's closed-form evaluations per joint."""
    from dataclasses import replace

    from ..model.tendons import search_evaluations

    phi, theta, T, u = _random_snakes(snakes, seed, robot)
    rubbing = replace(robot, tendon_friction=mu)    # one robot, as a user has: only the physics differs
    best = lambda f: min(_timed(f)[0] for _ in range(repeat))  # noqa: E731
    run = lambda r=robot, **kw: payload_batch(r, phi, theta, T, u, **kw)  # noqa: E731
    run(), run(rubbing), run(rubbing, tendon_state="worst")                 # warm the code paths
    t0, t1 = best(run), best(lambda: run(rubbing))
    tw = best(lambda: run(rubbing, tendon_state="worst"))
    rows = []
    for p in problems:
        q = replace(p, robot=replace(p.robot, tendon_friction=mu))
        solver = ClosedForm()
        times = {state: best(lambda s=state: _result(replace(q, tendon_state=s) if s else p, solver))
                 for state in ("", "pulled", "worst")}
        rows.append({"problem": p.name, "frictionless_ms": times[""] * 1e3,
                     "friction_vs_frictionless": times["pulled"] / times[""],
                     "worst_vs_pulled": times["worst"] / times["pulled"]})
    return {"tendon_friction": mu, "snakes": snakes, "links": robot.links, "path": kernel.PATH,
            "batch_frictionless_s": t0, "batch_friction_vs_frictionless": t1 / t0,
            "batch_worst_vs_pulled": tw / t1, "evaluations_per_joint": search_evaluations(robot.tendons),
            "problems": rows}


def bench_loads(snakes: int = 1000, loads: int = 3, seed: int = 0, repeat: int = 20,
                robot: Robot = Robot()) -> dict[str, Any]:
    """The closed-form batch with ``loads`` known point loads per snake (docs/model.md §3.1;
    random links, points, forces and moments, one set per snake, as a study's or an uncertainty
    run's rows) against the same batch without, on the same random snakes, ``repeat``
    alternating calls each in this run: best and median, and their ratios."""
    from ..model.loads import BodyLoads

    phi, theta, T, u = _random_snakes(snakes, seed, robot)
    rng = np.random.default_rng(seed + 1)
    body = BodyLoads(rng.integers(1, robot.links + 1, loads), rng.normal(0, 3e-3, (snakes, loads, 3)),
                     rng.normal(0, 0.1, (snakes, loads, 3)), rng.normal(0, 1e-4, (snakes, loads, 3)))
    runs = {False: lambda: payload_batch(robot, phi, theta, T, u),
            True: lambda: payload_batch(robot, phi, theta, T, u, loads=body)}
    runs[False](), runs[True]()                                       # warm both paths
    times: dict[bool, list[float]] = {False: [], True: []}
    for _ in range(repeat):
        for k in (False, True):
            times[k].append(_timed(runs[k])[0])
    return {"snakes": snakes, "links": robot.links, "loads": loads, "path": kernel.PATH, "repeat": repeat,
            "without_min_s": min(times[False]), "without_median_s": statistics.median(times[False]),
            "with_min_s": min(times[True]), "with_median_s": statistics.median(times[True]),
            "ratio_min": min(times[True]) / min(times[False]),
            "ratio_median": statistics.median(times[True]) / statistics.median(times[False])}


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


def _floor(log: list[dict[str, Any]]) -> tuple[float, int]:
    """IPOPT's own time over the calls in ``log``, function evaluations excluded (its
    ``t_wall_total`` less the ``t_wall_nlp_*`` of the evaluations), s, and their iterations."""
    own = sum(st["t_wall_total"] - sum(v for k, v in st.items() if k.startswith("t_wall_nlp_"))
              for st in log)
    return own, sum(int(st["iter_count"]) for st in log)


def bench_many(problems: Sequence[Problem], snakes: int = 60, stacks: Sequence[int] = (1, 2, 5, 10, 20),
               repeat: int = 5, progress: Callable[[str], None] = lambda s: None) -> dict[str, Any]:
    """The batched NLP per snake, ``k`` snakes per IPOPT call for each k in ``stacks``, and
    separate solves of the same snakes, all in the same rounds (min and median over ``repeat``).

    The snakes are ``problems`` at tensions from 0.8 to 1.2 times their own, ``snakes`` in all.
    ``k`` snakes per call means ``stack = k n`` joints, n the mean number of links; the k of
    :func:`solve_many`'s default (:data:`STACK` joints) is always measured (``chosen``). Per row:
    IPOPT's own time with the evaluations excluded (the *floor*), per iteration and per snake,
    and the whole time as a multiple of it; ``max_dpayload`` is the largest per-link
    |payload - separate solve|.
    """
    levels = np.linspace(0.8, 1.2, max(1, -(-snakes // len(problems))))
    batch = [p.with_tensions([t * f for t in p.tensions]) for f in levels for p in problems][:snakes]
    n = round(statistics.mean(p.robot.links for p in batch))
    chosen = max(1, STACK // n)                       # what solve_many's default stack holds
    stacks = sorted(set(stacks) | {chosen})
    nlp = PayloadNLP.shared()
    separate = [solve(p) for p in batch]                         # builds the programs
    for k in stacks:
        solve_many(batch, stack=k * n)
    rows: dict[str, dict[str, list]] = {"separate": {"t": [], "own": [], "iters": [], "calls": []},
                                        **{str(k): {"t": [], "own": [], "iters": [], "calls": []} for k in stacks}}
    worst = {str(k): 0.0 for k in stacks}
    for r in range(repeat):
        for name in rows:
            progress(f"batched NLP, round {r + 1}/{repeat}: {name} snakes per call")
            nlp.stats_log = []
            try:
                if name == "separate":
                    dt, _ = _timed(lambda: [solve(p) for p in batch])
                else:
                    dt, out = _timed(lambda: solve_many(batch, stack=int(name) * n))
                    per = np.array([l.limit for res in out for l in res.links])
                    ref = np.array([l.limit for res in separate for l in res.links])
                    ok = np.isfinite(ref)
                    worst[name] = max(worst[name], float(np.abs(per[ok] - ref[ok]).max(initial=0.0)))
                own, iters = _floor(nlp.stats_log)
                for key, v in (("t", dt), ("own", own), ("iters", iters), ("calls", len(nlp.stats_log))):
                    rows[name][key].append(v)
            finally:
                nlp.stats_log = None
    out: dict[str, Any] = {"snakes": len(batch), "links": n, "repeat": repeat, "chosen": chosen,
                           "stack": STACK, "rows": {}}
    for name, m in rows.items():
        best = int(np.argmin(m["t"]))
        out["rows"][name] = {
            "per_snake_min_ms": min(m["t"]) / len(batch) * 1e3,
            "per_snake_median_ms": statistics.median(m["t"]) / len(batch) * 1e3,
            "calls": m["calls"][best], "iterations_per_call": m["iters"][best] / m["calls"][best],
            "floor_per_iteration_ms": m["own"][best] / m["iters"][best] * 1e3,
            "floor_per_snake_ms": m["own"][best] / len(batch) * 1e3,
            "multiple_of_floor": m["t"][best] / m["own"][best],
            "max_dpayload": worst.get(name, 0.0)}
    return out


_INSTALL = """
import json, pathlib, harp_nlp
from importlib import metadata
where = str(pathlib.Path(harp_nlp.__file__).parent)
try:
    dist = metadata.distribution("harp-nlp")
    url = json.loads(dist.read_text("direct_url.json") or "{}")
    kind = "editable" if url.get("dir_info", {}).get("editable") else "non-editable"
except metadata.PackageNotFoundError:
    kind = "not installed"
print(json.dumps({"kind": kind, "location": where}))
"""


def bench_startup(problem_file: str, runs: int = 10) -> dict[str, Any]:
    """``python -c "import harp_nlp"`` and ``harp-nlp solve FILE --method closed-form``, each
    run ``runs`` times (after one unmeasured run) in fresh processes, from an empty directory
    so that the installed package is what runs: min and median wall time, s. Also which install
    that was, and whether the command imported casadi (from a run with Python's import log)."""
    import json                   # here, not at the top: `harp-nlp solve` imports this module
    import re
    import shlex
    import shutil
    import subprocess
    import tempfile

    py = sys.executable
    script = shutil.which("harp-nlp", path=os.path.dirname(py))
    cli = [script] if script else [py, "-m", "harp_nlp"]
    commands = {"import": [py, "-c", "import harp_nlp"],
                "closed_form_cli": cli + ["solve", os.path.abspath(problem_file), "--method", "closed-form"]}
    times: dict[str, list[float]] = {k: [] for k in commands}
    with tempfile.TemporaryDirectory() as empty:
        def run(cmd: list[str], **kw: Any) -> subprocess.CompletedProcess:
            out = subprocess.run(cmd, cwd=empty, capture_output=True, text=True, timeout=60, **kw)
            if out.returncode != 0:
                raise RuntimeError(f"{' '.join(cmd)} exited {out.returncode}: {out.stderr.strip()[-300:]}")
            return out
        install = json.loads(run([py, "-c", _INSTALL]).stdout)
        logged = run(commands["closed_form_cli"], env={**os.environ, "PYTHONPROFILEIMPORTTIME": "1"})
        imported = sorted({m for m in ("casadi", "scipy", "matplotlib")
                           if re.search(rf"\|\s*{m}$", logged.stderr, re.M)})
        for cmd in commands.values():
            run(cmd)                                                        # unmeasured
        for _ in range(runs):
            for name, cmd in commands.items():
                times[name].append(_timed(lambda: run(cmd))[0])
    return {"runs": runs, "install": install, "heavy_imports": imported,
            "commands": {k: shlex.join(["python" if c == py else c for c in v]) for k, v in commands.items()},
            **{f"{k}_min_s": min(v) for k, v in times.items()},
            **{f"{k}_median_s": statistics.median(v) for k, v in times.items()}}


#: The targets of issue 11 that this benchmark checks: name -> (what, unit, bound, higher is better)
TARGETS = {"nlp_batched_ms": ("NLP per snake, batched", "ms", 4.0, False),
           "nlp_vs_sweep": ("NLP vs the paper's sweep, batched NLP", "x", 500.0, True),
           "closed_form_cli_s": ("harp-nlp solve straight.yaml --method closed-form, end to end", "s", 0.25, False),
           "known_loads_vs_none": ("closed-form batch, 3 point loads per snake vs none", "x", 1.3, False)}


def targets(report: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """The measured value of each target in ``report`` (medians), and whether it is met."""
    values: dict[str, Any] = {}
    many = report.get("many")
    if many:
        chosen = str(many["chosen"])
        values["nlp_batched_ms"] = many["rows"][chosen]["per_snake_median_ms"]
        sweeps = [r["methods"]["sweep"]["warm_median_ms"] for r in report["problems"] if "sweep" in r["methods"]]
        if sweeps:
            values["nlp_vs_sweep"] = statistics.mean(sweeps) / values["nlp_batched_ms"]
    if report.get("startup"):
        values["closed_form_cli_s"] = report["startup"]["closed_form_cli_median_s"]
    if report.get("loads"):
        values["known_loads_vs_none"] = report["loads"]["ratio_median"]
    out = {}
    for key, value in values.items():
        what, unit, bound, higher = TARGETS[key]
        met = value >= bound if higher else value <= bound
        if key == "closed_form_cli_s":
            met = met and "casadi" not in report["startup"]["heavy_imports"]
        out[key] = {"what": what, "unit": unit, "target": bound, "higher_is_better": higher,
                    "value": value, "met": bool(met)}
    return out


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
        if header(r["tendon_state"], r["tendon_friction"]):         # the problem's tendons, as every report's
            lines.append(f"{'':<34} {header(r['tendon_state'], r['tendon_friction'])[2:]}")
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
            if b.get("avx2_bound_joints_per_s"):
                lines.append(f"  = {b['fraction_of_avx2_bound']:.0%} of the AVX2 bound (4 doubles per instruction),"
                             f" {b['avx2_bound_joints_per_s']:,.0f} joints/s")
        k = b.get("blocks")
        if k:
            lines.append(f"  the C library's block loops (structure of arrays) against the same kernel joint by joint,"
                         f" alternating, best of {k['repeat']}: {k['blocks_joints_per_s']:,.0f} against"
                         f" {k['one_by_one_joints_per_s']:,.0f} joints/s = {k['ratio_min']:.2f} x (median"
                         f" {k['ratio_median']:.2f} x); payloads {'identical' if k['identical'] else 'DIFFERENT'}")
        one = b["single_snake"]
        lines.append(f"one {one['links']}-link snake through payload_batch: median {one['median_s'] * 1e6:.0f} us,"
                     f" min {one['min_s'] * 1e6:.0f} us over {one['calls']} calls")
        c = b.get("c_library")
        if c:
            lines += [f"the C library (harp_payload, from C), {c['snakes']} snakes in turn, best of {c['repeat']}:"
                      f" {c['c_per_snake_s'] * 1e6:.2f} us per snake = {c['c_vs_batch_share']:.2f} x its share of"
                      f" the batch ({c['batch_share_s'] * 1e6:.2f} us for {c['links']} joints; target <= 1.5)",
                      "  " + (f"ValidityChecker call {c['checker_per_call_s'] * 1e6:.2f} us = {c['checker_vs_c']:.2f}"
                              " x C; " if "checker_vs_c" in c else "") +
                      f"one-snake payload_batch {c['payload_batch_one_s'] * 1e6:.2f} us ="
                      f" {c['payload_batch_vs_c']:.2f} x C (targets <= 3)"]
    if report.get("tendon_friction"):
        tf = report["tendon_friction"]
        lines += ["", f"tendon friction mu_t = {tf['tendon_friction']:g} (closed form, ratios in this run;"
                  f" the worst search: {tf['evaluations_per_joint']} closed-form evaluations per joint):",
                  f"  batch of {tf['snakes']} random {tf['links']}-link snakes: mu_t > 0 / mu_t = 0"
                  f" {tf['batch_friction_vs_frictionless']:.2f}x, worst / pulled {tf['batch_worst_vs_pulled']:.1f}x"
                  f" (mu_t = 0: {tf['batch_frictionless_s'] * 1e3:.1f} ms, {tf['path']})"]
        for r in tf["problems"]:
            lines.append(f"  {r['problem']:<34.34} mu_t > 0 / mu_t = 0 {r['friction_vs_frictionless']:.2f}x,"
                         f" worst / pulled {r['worst_vs_pulled']:.1f}x (mu_t = 0: {r['frictionless_ms']:.2f} ms)")
    if report.get("loads"):
        ld = report["loads"]
        lines.append(f"known point loads (docs/model.md §3.1): {ld['snakes']} random {ld['links']}-link snakes with"
                     f" {ld['loads']} loads each against none ({ld['path']}), alternating, {ld['repeat']} calls each:"
                     f" {ld['ratio_min']:.2f} x best, {ld['ratio_median']:.2f} x median"
                     f" ({ld['without_min_s'] * 1e3:.1f} ms without)")
    if report.get("memory"):
        mem = report["memory"]
        lines.append(f"closed-form memory: {mem['snakes']:,} snakes, peak {mem['peak_bytes'] / 2**20:.0f} MiB"
                     f" traced (inputs {mem['input_bytes'] / 2**20:.0f} MiB), {mem['time_s']:.1f} s")
    if report.get("many"):
        b = report["many"]
        lines += ["", f"batched NLP (solve_many): {b['snakes']} snakes of {b['links']} links (the problems at"
                  f" 0.8-1.2 x their tensions), {b['repeat']} rounds; floor = IPOPT's own time, evaluations excluded",
                  f"{'snakes per IPOPT call':<28} {'median ms':>10} {'min ms':>8} {'iter/call':>9}"
                  f" {'floor ms/iter/snake':>19} {'x floor':>8} {'max|dP| N':>10}"]
        for name, row in b["rows"].items():
            label = ("separate solves" if name == "separate" else
                     f"{name}" + (f" (default, {b['stack']} joints)" if int(name) == b["chosen"] else ""))
            lines.append(f"{label:<28} {row['per_snake_median_ms']:>10.3f} {row['per_snake_min_ms']:>8.3f}"
                         f" {row['iterations_per_call']:>9.1f}"
                         f" {row['floor_per_snake_ms'] / row['iterations_per_call']:>19.4f}"
                         f" {row['multiple_of_floor']:>8.2f} {row['max_dpayload']:>10.1e}")
    if report.get("startup"):
        st = report["startup"]
        inst = st["install"]
        lines += ["", f"start-up, fresh processes, {st['runs']} runs, {inst['kind']} install ({inst['location']}):",
                  f"  import:     median {st['import_median_s']:.3f} s (min {st['import_min_s']:.3f})"
                  f"  {st['commands']['import']}",
                  f"  closed form: median {st['closed_form_cli_median_s']:.3f} s (min {st['closed_form_cli_min_s']:.3f})"
                  f"  {st['commands']['closed_form_cli']}",
                  f"  casadi, scipy, matplotlib imported by the closed-form command:"
                  f" {', '.join(st['heavy_imports']) or 'none'}"]
    if report.get("targets"):
        lines += ["", "targets (medians):"]
        for t in report["targets"].values():
            sign = ">=" if t["higher_is_better"] else "<="
            lines.append(f"  {t['what']:<62} {t['value']:>9.3f} {t['unit']:<2} target {sign} {t['target']:g}"
                         f" {t['unit']:<2} {'met' if t['met'] else 'NOT MET'}")
    return "\n".join(lines)


def alternate(problems, repeat: int = 20) -> list[list[float]]:
    """Seconds of each problem's NLP solve, max(repeat // 4, 3) calls each, alternating (in this
    run), after one unmeasured call each that builds the programs."""
    from ..solvers.solve import solve

    for p in problems:
        solve(p)
    times: list[list[float]] = [[] for _ in problems]
    for _ in range(max(repeat // 4, 3)):
        for p, out in zip(problems, times):
            start = time.perf_counter()
            solve(p)
            out.append(time.perf_counter() - start)
    return times


#: Contacts along the body (issue 25): the whole-snake program at most 20 x the outer-only NLP
CONTACTS_TARGET = 20.0


def bench_contacts(problem, repeat: int = 20) -> dict:
    """The whole-snake program with contacts (its unsupported companion included) against the
    outer-only NLP of the same snake without them, per snake: min and median of alternating calls."""
    t_outer, t_with = alternate((problem.without_contacts(), problem), repeat)
    ratio = min(t_with) / min(t_outer)
    return {"problem": problem.name, "links": problem.robot.links, "contacts": len(problem.contacts),
            "outer_nlp_ms": min(t_outer) * 1e3, "outer_nlp_median_ms": float(np.median(t_outer)) * 1e3,
            "contacts_nlp_ms": min(t_with) * 1e3, "contacts_nlp_median_ms": float(np.median(t_with)) * 1e3,
            "contacts_vs_outer": ratio, "target": CONTACTS_TARGET, "target_met": ratio <= CONTACTS_TARGET}


def contacts_table(r: dict) -> str:
    """The contacts' row of the bench's text table."""
    return (f"\n\ncontacts along the body, {r['problem']} ({r['links']} links, {r['contacts']} contacts), per snake"
            f" (min / median of alternating calls):\n  whole-snake program {r['contacts_nlp_ms']:.1f} /"
            f" {r['contacts_nlp_median_ms']:.1f} ms against the outer-only NLP {r['outer_nlp_ms']:.1f} /"
            f" {r['outer_nlp_median_ms']:.1f} ms = {r['contacts_vs_outer']:.2f} x (target <= {CONTACTS_TARGET:g}:"
            f" {'met' if r['target_met'] else 'NOT met'})")
