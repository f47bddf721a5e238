"""The README's C compile line against the package's own build of the C library, in one run.

    python .ci/bench_readme_c_line.py [--snakes 1000] [--rounds 7] [--repeat 20] [--also "cc -std=c99 -O2"]

The README's "From C and C++" section shows one ``cc ... harp_payload.c ...`` line. This script
takes that line as it stands, builds with it a small timing program (harp_payload, its checks
included, on each of ``snakes`` random 20-link snakes in turn: the benchmark's, bends up to
8 deg, any load direction; best of ``repeat`` rounds) and times it against the compiled
kernel's ``time_payload`` (the same loop in the package's build, setup.py's flags), alternating
``rounds`` times, both on one core (this process and the program pinned to CPU 0). Prints the
time per snake of each side (min and median over the rounds) and the ratios; the two sides'
payload sums must agree. ``--also`` adds another compiler command for comparison (the line the
README showed before issue 22). Run it where this checkout is installed (``pip install -e .``).
"""
from __future__ import annotations

import argparse
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parents[1]

PROGRAM = r"""
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "harp_payload.h"
static double now(void) { struct timespec t; clock_gettime(CLOCK_MONOTONIC, &t); return t.tv_sec + 1e-9 * t.tv_nsec; }
int main(int argc, char **argv)
{
    FILE *f = fopen(argv[1], "rb");
    int repeat = atoi(argv[2]), B, n, K;
    double v[12], ang[HARP_MAX_TENDONS];
    if (!f || fread(&B, sizeof B, 1, f) != 1 || fread(&n, sizeof n, 1, f) != 1 || fread(&K, sizeof K, 1, f) != 1
        || fread(v, sizeof v, 1, f) != 1 || fread(ang, sizeof(double), (size_t)K, f) != (size_t)K) return 3;
    size_t sz[4] = {(size_t)B * n, (size_t)B * n, (size_t)B * K, (size_t)B * 3};
    double *a[4];
    for (int k = 0; k < 4; k++) {
        a[k] = malloc(sizeof(double) * sz[k]);
        if (!a[k] || fread(a[k], sizeof(double), sz[k], f) != sz[k]) return 4;
    }
    harp_robot r; harp_load l;
    harp_robot_default(&r, n, K);
    r.link_length = v[1]; r.tendon_radius = v[2]; r.channel_length = v[3]; r.contact_radius = v[4];
    r.ring_radius = v[5]; r.friction = v[6]; r.link_mass = v[7]; r.tendon_friction = v[8];
    r.com[0] = v[9]; r.com[1] = v[10]; r.com[2] = v[11];
    for (int k = 0; k < K; k++) r.tendon_angles[k] = ang[k];
    harp_load_default(&l);
    double *per = malloc(sizeof(double) * (size_t)n), best = 1e300, sum = 0;
    for (int it = 0; it < repeat; it++) {
        double t0 = now();
        sum = 0;
        for (int s = 0; s < B; s++) {
            harp_result out;
            out.per_link = per;
            out.tendon_tensions = NULL;
            for (int c = 0; c < 3; c++) l.direction[c] = a[3][3 * s + c];
            if (harp_payload(&r, &l, a[0] + (size_t)s * n, a[1] + (size_t)s * n, a[2] + (size_t)s * K, &out)) return 5;
            sum += out.payload;
        }
        double dt = now() - t0;
        if (dt < best) best = dt;
    }
    printf("%.9g %.17g\n", best, sum);
    return 0;
}
"""


def readme_line() -> str:
    """The one ``cc ... harp_payload.c ...`` command of the README's "From C and C++" section."""
    text = (HERE / "README.md").read_text()
    section = text[text.index("## From C and C++"):text.index("## The manual")]
    block = re.search(r"```sh\n(.*?)```", section, re.S).group(1)
    lines = [line for line in block.splitlines() if "harp_payload.c" in line]
    assert len(lines) == 1, lines
    return lines[0].split(" && ")[0]


def build(command: str, source: Path, exe: Path, inc: str) -> None:
    """``command`` with the README's example replaced by ``source`` and its output by ``exe``."""
    line = command.replace("examples/c/payload.c", str(source)).replace("-o payload", f"-o {exe}")
    if "harp_payload.c" not in line:                  # --also "cc -std=c99 -O2": the rest as the README's
        line = f'{command} -I"$INC" {source} "$INC/harp_payload.c" -lm -o {exe}'
    out = subprocess.run(["bash", "-ec", line], env=dict(os.environ, INC=inc), capture_output=True, text=True)
    if out.returncode:
        sys.exit(f"{line}\n{out.stderr}")
    print("built:", line.replace(str(source), "bench.c").replace(str(exe), "bench"))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--snakes", type=int, default=1000)
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--repeat", type=int, default=20)
    ap.add_argument("--also", action="append", default=[], help="another compiler command to time")
    args = ap.parse_args()
    import harp_nlp
    from harp_nlp import Robot
    from harp_nlp.solvers import kernel
    from harp_nlp.studies.bench import _random_snakes

    assert kernel.PATH == "compiled", kernel.WHY_NOT
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {0})
    pin = ["taskset", "-c", "0"] if shutil.which("taskset") else []
    robot = Robot()
    phi, theta, T, u = (np.ascontiguousarray(a, dtype=float) for a in _random_snakes(args.snakes, 0, robot))
    u = np.ascontiguousarray(u / np.linalg.norm(u, axis=1, keepdims=True))
    fields = (robot.links, robot.link_length, robot.tendon_radius, robot.channel_length, robot.contact_radius,
              robot.ring_radius, robot.friction, robot.link_mass, robot.tendon_friction,
              *map(float, robot.center_of_mass))
    angles = [float(a) for a in robot.tendon_angles]
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        (d / "bench.c").write_text(PROGRAM)
        data = d / "snakes.bin"
        with open(data, "wb") as f:
            f.write(np.array([args.snakes, robot.links, robot.tendons], dtype=np.int32).tobytes())
            f.write(np.array(fields + tuple(angles), dtype=float).tobytes())
            for a in (phi, theta, T, u):
                f.write(a.tobytes())
        sides = {"README line": readme_line(), **{c: c for c in args.also}}
        exes = {}
        for k, (name, command) in enumerate(sides.items()):
            exes[name] = d / f"bench{k}"
            build(command, d / "bench.c", exes[name], harp_nlp.c_include())
        times: dict[str, list[float]] = {name: [] for name in ["package build", *sides]}
        sums = set()
        for _ in range(args.rounds):
            best, total = kernel._lib.time_payload(fields, angles, args.snakes, phi, theta, T, u, args.repeat)
            times["package build"].append(best / args.snakes)
            sums.add(round(total, 9))
            for name, exe in exes.items():
                out = subprocess.run([*pin, str(exe), str(data), str(args.repeat)], capture_output=True, text=True,
                                     check=True).stdout.split()
                times[name].append(float(out[0]) / args.snakes)
                sums.add(round(float(out[1]), 9))
    assert len(sums) == 1, f"the builds disagree: payload sums {sums}"
    ref = times["package build"]
    print(f"{args.snakes} random {robot.links}-link snakes, best of {args.repeat} per round, {args.rounds} rounds,"
          " one core, alternating")
    for name, t in times.items():
        ratio = "" if t is ref else (f"  ratio to the package build: min {min(t) / min(ref):.3f},"
                                      f" median {statistics.median(t) / statistics.median(ref):.3f}")
        print(f"  {name:16s} min {min(t) * 1e6:6.2f} us  median {statistics.median(t) * 1e6:6.2f} us per snake{ratio}")


if __name__ == "__main__":
    main()
