"""One 20-link harp.payload call from Octave against the same call of harp_payload from C
(docs/guide/matlab.md, "Speed"; the issue's target: within 3x).

Builds the MEX with the toolbox's build_harp into a temporary folder and a C program with the
same library sources and flags as build_harp's (the C library's own,
-O3 -fno-math-errno -fno-trapping-math), then alternates the two sides in one
Octave session (the C program run by system() between Octave's rounds, so both see the same
load of the machine), ROUNDS rounds of CALLS calls each, on one shape (a 20-link snake bent up to 8 deg, 3 tendons at 35 N,
default robot and load), and prints each side's best and median time per call and their
ratios; and, in the same rounds, a MEX that takes the same arguments and returns the same
struct without computing anything (Octave's own cost of such a call). Run it on a quiet core: `taskset -c 0 python .ci/bench_octave.py`.
"""
from __future__ import annotations

import os
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

import harp_nlp

CALLS, ROUNDS = 20000, 7
FLAGS = ("-O3", "-fno-math-errno", "-fno-trapping-math")   # the C library's own, as build_harp's
C_PROGRAM = r"""
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <time.h>
#include "harp_payload.h"
int main(void) {
    double phi[20] = {@PHI@}, theta[20] = {@THETA@}, tensions[3] = {35, 35, 35}, per_link[20], segments[60];
    harp_robot r; harp_robot_default(&r, 20, 3);
    harp_load l; harp_load_default(&l);
    double sum = 0;
    for (int round = 0; round < 1; round++) {
        struct timespec a, b;
        clock_gettime(CLOCK_MONOTONIC, &a);
        for (int i = 0; i < %d; i++) {
            harp_result out = {0}; out.per_link = per_link; out.tendon_tensions = segments;
            if (harp_payload(&r, &l, phi, theta, tensions, &out) < 0) return 1;
            sum += out.payload;
        }
        clock_gettime(CLOCK_MONOTONIC, &b);
        printf("%%.9g\n", ((b.tv_sec - a.tv_sec) + 1e-9 * (b.tv_nsec - a.tv_nsec)) / %d);
    }
    fprintf(stderr, "%%g\n", sum);
    return 0;
}
"""
#: Octave's own cost of such a call: a MEX in a package of its own that takes the same
#: arguments and returns the same struct (1x20 per_link, 20x3 tendon_tensions) without any
#: computation
NULL_MEX = r"""
#include "mex.h"
static const char *const FIELDS[] = {"payload", "weakest_link", "binding", "per_link", "tendon_tensions"};
void mexFunction(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
    mxArray *r = mxCreateStructMatrix(1, 1, 5, FIELDS);
    (void)nlhs; (void)prhs;
    if (nrhs != 3) mexErrMsgIdAndTxt("null:args", "three arguments");
    mxSetField(r, 0, "payload", mxCreateDoubleScalar(0.0));
    mxSetField(r, 0, "weakest_link", mxCreateDoubleScalar(1.0));
    mxSetField(r, 0, "binding", mxCreateString("force slip"));
    mxSetField(r, 0, "per_link", mxCreateDoubleMatrix(1, 20, mxREAL));
    mxSetField(r, 0, "tendon_tensions", mxCreateDoubleMatrix(20, 3, mxREAL));
    plhs[0] = r;
}
"""
OCTAVE = """
addpath('{toolbox}'); addpath('{out}');
phi = [{phi}]; theta = [{theta}]; T = [35 35 35];
r = harp.payload(phi, theta, T);
for k = 1:{rounds}
  t = tic; for i = 1:{calls}, r = harp.payload(phi, theta, T); end; o = toc(t) / {calls};
  t = tic; for i = 1:{calls}, z = harpnull.payload(phi, theta, T); end; z = toc(t) / {calls};
  [status, c] = system('{program}');
  printf('%.9g %.9g %s', o, z, c);
end
printf('payload %.17g\\n', r.payload);
"""


def main() -> None:
    rng = np.random.default_rng(0)
    phi, theta = np.deg2rad(rng.uniform(-8, 8, 20)), rng.uniform(-np.pi, np.pi, 20)
    nums = lambda a: ", ".join(repr(float(x)) for x in a)  # noqa: E731
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        inc = harp_nlp.c_include()
        (d / "bench.c").write_text(C_PROGRAM.replace("@PHI@", nums(phi)).replace("@THETA@", nums(theta))
                                   % (CALLS, CALLS))
        cc = os.environ.get("CC", "cc")
        subprocess.run([cc, "-std=c99", *FLAGS, f"-I{inc}", str(d / "bench.c"), os.path.join(inc, "harp_payload.c"),
                        "-lm", "-o", str(d / "bench")], check=True, timeout=300)
        octave = shutil.which("octave-cli")
        if octave is None:
            sys.exit("no octave-cli: apt-get install octave liboctave-dev")
        build = d / "build.m"
        (d / "null.c").write_text(NULL_MEX)
        (d / "+harpnull").mkdir()
        build.write_text(f"addpath('{harp_nlp.matlab_toolbox()}'); build_harp('{d}');\n"
                         f"mkoctfile('--mex', {', '.join(repr(f) for f in FLAGS)}, '-o', "
                         f"'{d / '+harpnull' / 'payload.mex'}', '{d / 'null.c'}');\n")
        subprocess.run([octave, "--no-gui", "--norc", str(build)], check=True, timeout=300, capture_output=True)
        script = d / "bench.m"
        script.write_text(OCTAVE.format(toolbox=harp_nlp.matlab_toolbox(), out=d, phi=nums(phi), theta=nums(theta),
                                        rounds=ROUNDS, calls=CALLS, program=d / "bench"))
        run = subprocess.run([octave, "--no-gui", "--norc", str(script)], capture_output=True, text=True,
                             timeout=1800, check=True)
    lines = run.stdout.strip().splitlines()
    payload = float(lines[-1].split()[1])
    octave_times, null_times, c_times = zip(*((float(a), float(z), float(b))
                                              for a, z, b in (line.split() for line in lines[:-1])))
    want = harp_nlp.solve_batch(harp_nlp.Robot(), phi[None], theta[None], [35.0] * 3, [0, 0, -1.0])["payload"][0]
    assert abs(payload - want) <= 1e-12 * want, (payload, want)
    o, c = min(octave_times), min(c_times)
    om, cm = statistics.median(octave_times), statistics.median(c_times)
    print(f"20 links, {CALLS} calls a round, {ROUNDS} rounds alternating; payload {payload:.4f} N (= solve_batch); "
          f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    print(f"  Octave harp.payload  {o * 1e6:.2f} us per call (median {om * 1e6:.2f})")
    print(f"  C harp_payload       {c * 1e6:.2f} us per call (median {cm * 1e6:.2f})")
    print(f"  Octave, a MEX that only returns the struct  {min(null_times) * 1e6:.2f} us per call "
          f"(median {statistics.median(null_times) * 1e6:.2f}): Octave's own cost of the call")
    paired = sorted(a / b for a, b in zip(octave_times, c_times))
    print(f"  ratio                {o / c:.2f} (min / min), {om / cm:.2f} (median / median), "
          f"{statistics.median(paired):.2f} (median of the {ROUNDS} rounds' ratios); target <= 3")


if __name__ == "__main__":
    main()
