"""Speed of the uncertainty and study tools: Monte Carlo on one core, and a study on 1 vs 2 Dask workers.

The figures of docs/guide/uncertainty.md and docs/guide/studies-dask.md come from it.

    taskset -c 0 python examples/10_bench_uncertainty.py --monte-carlo     # one core
    python examples/10_bench_uncertainty.py --study                        # 1 vs 2 local Dask workers

Monte Carlo: 10,000 samples of the straight 20-link snake (friction 0.58 +- 0.03, every tension
+- 1 N), payload_distribution end to end (draws, batch closed form, statistics); min and median of
--repeat runs. Study: 50,000 scenarios of 20 links (10^6 joint payloads; --joints 1e6 1e7 for
more) on a LocalCluster of 1
and of 2 single-threaded workers, the same chunks, the cluster started and warmed before timing,
Parquet written; min and median of --repeat runs each, and the speed-up of the medians.
"""
import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import harp_nlp  # noqa: E402
from harp_nlp.model.uncertainty import Spec, Uncertainty  # noqa: E402


def monte_carlo(repeat: int) -> None:
    p = harp_nlp.load_problem(ROOT / "problems" / "straight.yaml")
    unc = Uncertainty((("friction", Spec("normal", 0.58, 0.03)), ("tensions", Spec("normal", 0.0, 1.0))))
    harp_nlp.sample_payload(p, samples=500, uncertainty=unc)                  # imports, caches
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        harp_nlp.sample_payload(p, samples=10_000, seed=1, uncertainty=unc)
        times.append(time.perf_counter() - t)
    print(f"Monte Carlo, 10,000 samples of a 20-link snake: min {min(times):.3f} s, median "
          f"{statistics.median(times):.3f} s over {repeat} runs (target <= 1 s on one core)")


def _cpu(client) -> float:
    """CPU seconds (user + system) used so far by all the workers' processes."""
    import resource

    def used() -> float:
        r = resource.getrusage(resource.RUSAGE_SELF)
        return r.ru_utime + r.ru_stime

    return sum(client.run(used).values())


def study(repeat: int, chunk: int | None, joints: int = 10**6) -> None:
    from distributed import Client, LocalCluster

    from harp_nlp.studies.design import study_from_dict
    from harp_nlp.studies.study import auto_chunk, run_study

    s = study_from_dict({"problem": "straight.yaml", "vary": {
        "robot.contact_radius": {"range": [5e-3, 8e-3], "steps": 25},
        "robot.friction": {"range": [0.3, 0.8], "steps": 20},
        "tensions": {"range": [5, 40], "steps": max(1, joints // (20 * 500))}}}, ROOT / "problems")
    joints = s.scenarios * s.problem.robot.links
    size = chunk or auto_chunk(s, workers=2)
    print(f"study: {s.scenarios} scenarios x {s.problem.robot.links} links = {joints} joints, "
          f"chunks of {size} ({-(-s.scenarios // size)} tasks)")
    medians = {}
    with tempfile.TemporaryDirectory() as tmp:
        for n in (1, 2):
            with LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None) as cl, \
                    Client(cl) as client:
                run_study(s, Path(tmp) / "warm.parquet", chunk=size, client=client)   # workers import
                times = []
                cpu0 = _cpu(client)
                for _ in range(repeat):
                    t = time.perf_counter()
                    run_study(s, Path(tmp) / f"w{n}.parquet", chunk=size, client=client, fresh=True)
                    times.append(time.perf_counter() - t)
                cores = (_cpu(client) - cpu0) / sum(times)
            medians[n] = statistics.median(times)
            print(f"  {n} worker{'s' if n > 1 else ' '}: min {min(times):.2f} s, median {medians[n]:.2f} s "
                  f"({joints / medians[n]:,.0f} joints/s); the workers got {cores:.2f} cores on average")
    print(f"  speed-up of 2 workers over 1: {medians[1] / medians[2]:.2f}x (target >= 1.6x)")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--monte-carlo", action="store_true")
    ap.add_argument("--study", action="store_true")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--chunk", type=int, help="scenarios per task (default: timed)")
    ap.add_argument("--joints", type=float, nargs="+", default=[1e6], help="study sizes (default 1e6)")
    a = ap.parse_args()
    if a.monte_carlo or not a.study:
        monte_carlo(a.repeat)
    if a.study or not a.monte_carlo:
        for j in a.joints:
            study(max(1, a.repeat // 2), a.chunk, int(j))
