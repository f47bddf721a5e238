"""Solve many random feasible 20-link scenarios with the NLP and count the successes.

    python examples/03_random_scenarios.py [COUNT] [SEED]     (default 1000 scenarios, seed 0)

Every joint must come back from IPOPT with Solve_Succeeded (no restarts exist to hide a
failure) and agree with the independent bisection on the closed-form margins to
max(1e-6 N, 1e-8 * payload). The relative part matters only for the rare joint that holds
tens of kN (a load nearly along the axis): there the slip margin crosses zero so flatly
(2.5e-7 N of margin per N of load, seen) that rounding alone moves the root by ~1e-4 N.
"""
import sys

import numpy as np

import harp_nlp
from harp_nlp.model.scenarios import random_feasible_problem

count = int(sys.argv[1]) if len(sys.argv) > 1 else 1000
rng = np.random.default_rng(int(sys.argv[2]) if len(sys.argv) > 2 else 0)
ok = worst = joints = 0
t_nlp = 0.0
for k in range(count):
    p = random_feasible_problem(rng)
    a = harp_nlp.solve(p, "nlp")
    b = harp_nlp.solve(p, "bisection")
    t_nlp += a.time_s
    diff = np.abs(np.subtract(a.per_link, b.per_link, where=np.isfinite(a.per_link),
                              out=np.zeros(len(a.links))))
    same_status = [l.status for l in a.links] == [l.status for l in b.links]
    tol = np.maximum(1e-6, 1e-8 * np.nan_to_num(np.abs(b.per_link), posinf=0.0))
    good = (a.status == harp_nlp.SOLVED and same_status and np.all(diff <= tol)
            and all(l.solver_status == "Solve_Succeeded" for l in a.links if l.status == "solved"))
    ok += good
    joints += sum(l.status == "solved" for l in a.links)
    worst = max(worst, diff.max())
    if not good:
        print(f"scenario {k}: FAILED", [l.solver_status for l in a.links], diff.max())
print(f"{ok} of {count} random feasible scenarios solved by the NLP without restarts "
      f"({joints} joint payloads, one IPOPT call per snake); max |NLP - bisection| = {worst:.2e} N; "
      f"mean NLP time {t_nlp / count * 1e3:.1f} ms per snake")
sys.exit(0 if ok == count else 1)
