"""Write examples/measurements.csv (and measurements_tendon_friction.csv): SYNTHETIC experiments, not measurements.

The paper publishes only its error statistics (Table I), not the hung weights, so the example
data are made by the model itself: the four validation shapes and the two Table II cases at
5..35 N, three repeats each, with mu_f = 0.55 and Gaussian noise of 0.05 N (seed 1). They exist
to exercise `harp-nlp validate` and `harp-nlp calibrate`; replace them with your own. It also
writes examples/measurements_tendon_friction.csv, the same with a tendon friction (below).

    python examples/06_make_measurements.py [--out DIR]

The tests run it and check that it writes exactly the shipped CSVs.
"""
import argparse
import dataclasses
from pathlib import Path

import numpy as np

import harp_nlp

HERE = Path(__file__).resolve().parent
ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("--out", type=Path, default=HERE, help="the directory to write the CSVs in (default examples/)")
OUT = ap.parse_args().out
TRUE_FRICTION, NOISE, SEED = 0.55, 0.05, 1
CASES = [("straight.yaml", (0, 0, 0)), ("horizontal_s.yaml", (0, 0, 0)), ("vertical_s.yaml", (0, 0, 0)),
         ("nonplanar.yaml", (0, 0, 0)), ("straight_table2.yaml", (0, 5, 5)), ("vertical_s_table2.yaml", (0, 5, 5))]


def write(name: str, seed: int, **robot: float) -> None:
    """The experiments of every case, made by the closed form with ``robot`` fields set."""
    rng = np.random.default_rng(seed)
    lines = ["problem,T1,T2,T3,measured_payload"]
    for file, offsets in CASES:
        p = harp_nlp.load_problem(HERE.parent / "problems" / file)
        p = dataclasses.replace(p, robot=dataclasses.replace(p.robot, **robot))
        for level in (5, 10, 15, 20, 25, 30, 35) if offsets == (0, 0, 0) else (5, 10, 15, 20, 25, 30):
            T = [level + o for o in offsets]
            exact = harp_nlp.solve(p.with_tensions(T), "closed-form").payload
            for _ in range(3):
                lines.append(f"../problems/{file},{T[0]:g},{T[1]:g},{T[2]:g},"
                             f"{max(exact + rng.normal(0, NOISE), 0):.3f}")
    (OUT / name).write_text("\n".join(lines) + "\n")
    print(f"wrote {len(lines) - 1} synthetic experiments to {OUT / name}")


write("measurements.csv", SEED, friction=TRUE_FRICTION)
# examples/measurements_tendon_friction.csv: the same procedure with tendon friction. SYNTHETIC
# too: every shipped shape (straight and bent) at 5..35 N, three repeats, made by the closed form
# with mu_f = 0.55 AND a tendon friction mu_t = 0.08 in the pulled state (the weights hung after
# the tendons were tightened), Gaussian noise of 0.05 N (seed 2). The straight rows fix mu_f alone
# (their tendons do not wrap); the bent rows separate mu_t from it:
#     harp-nlp calibrate examples/measurements_tendon_friction.csv --fit-tendon-friction
TRUE_TENDON_FRICTION, SEED_TENDON = 0.08, 2
write("measurements_tendon_friction.csv", SEED_TENDON, friction=TRUE_FRICTION, tendon_friction=TRUE_TENDON_FRICTION)
