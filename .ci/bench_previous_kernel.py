"""The batch closed form of this checkout against the kernel of an earlier commit, in one run.

    python .ci/bench_previous_kernel.py [--commit 2e73923] [--snakes 1000] [--rounds 7] [--repeat 20]

The earlier commit's tree is exported with ``git archive`` into a temporary directory and its
compiled kernel built there (``setup.py build_ext --inplace``, the same compiler flags as its own
install); then the two packages time :func:`payload_batch` on the same random 20-link snakes (the
benchmark's: bends up to 8 deg, any load direction), in alternating subprocesses pinned to one core
(``taskset -c 0`` where it exists), ``repeat`` calls per subprocess, ``rounds`` subprocesses each.
Prints the rates (min and median over all calls) and their ratios. Each side's answer is its
whole ``payload_batch``: an earlier kernel's joints handed to numpy count in its time.
Run it from an environment where this checkout is installed (``pip install -e .``).
"""
from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parents[1]

ONE = r'''
import os, sys, time
root, snakes, repeat = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
sys.path.insert(0, root)
os.chdir(root)
import numpy as np
from harp_nlp import Robot
from harp_nlp.solvers import kernel
from harp_nlp.solvers.closed_form import payload_batch
assert kernel.PATH == "compiled", kernel.WHY_NOT
robot = Robot()
rng = np.random.default_rng(0)
n = robot.links
phi, theta = np.deg2rad(rng.uniform(-8, 8, (snakes, n))), rng.uniform(-np.pi, np.pi, (snakes, n))
T = rng.uniform(5, 35, (snakes, 1)) + rng.uniform(-2, 2, (snakes, robot.tendons))
u = rng.normal(size=(snakes, 3))
payload_batch(robot, phi[:10], theta[:10], T[:10], u[:10])
times = []
for _ in range(repeat):
    t0 = time.perf_counter()
    payload_batch(robot, phi, theta, T, u)
    times.append(time.perf_counter() - t0)
print(n * snakes, *times)
'''


def _build(commit: str, where: Path) -> Path:
    """The tree of ``commit`` in ``where``, its kernel built in place."""
    archive = subprocess.run(["git", "-C", str(HERE), "archive", commit], check=True, capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", str(where)], input=archive, check=True)
    subprocess.run([sys.executable, "setup.py", "-q", "build_ext", "--inplace"], cwd=where, check=True,
                   capture_output=True)
    return where


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--commit", default="2e73923")
    ap.add_argument("--snakes", type=int, default=1000)
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--repeat", type=int, default=20)
    a = ap.parse_args()
    pin = ["taskset", "-c", "0"] if shutil.which("taskset") else []
    with tempfile.TemporaryDirectory() as tmp:
        old = _build(a.commit, Path(tmp))
        script = Path(tmp) / "one_batch.py"
        script.write_text(ONE)
        times: dict[str, list[float]] = {"previous": [], "this": []}
        joints = 0
        for _ in range(a.rounds):
            for name, root in (("previous", old), ("this", HERE)):
                out = subprocess.run([*pin, sys.executable, str(script), str(root), str(a.snakes), str(a.repeat)],
                                     check=True, capture_output=True, text=True, env=dict(os.environ)).stdout.split()
                joints = int(out[0])
                times[name] += [float(x) for x in out[1:]]
    for name, ts in times.items():
        print(f"{name:>8} ({a.commit if name == 'previous' else 'checkout'}): min {joints / min(ts) / 1e6:.2f}"
              f" median {joints / statistics.median(ts) / 1e6:.2f} M joint payloads/s")
    best = min(times["previous"]) / min(times["this"])
    typical = statistics.median(times["previous"]) / statistics.median(times["this"])
    print(f"ratio this / previous: {best:.2f} (min), {typical:.2f} (median); {a.snakes} snakes,"
          f" {a.rounds} x {a.repeat} calls each")
    return 0


if __name__ == "__main__":
    sys.exit(main())
