"""The paper's Fig. 6 and Table II / Fig. 7, computed by the model with the default robot.

    python examples/02_reproduce_paper.py [--markdown]

With --markdown it prints the tables of docs/paper.md, exactly (the tests check every row).

Fig. 6: payload of the four validation shapes at equal tensions T = 5..35 N (the paper's
range). Table II / Fig. 7: T2 = T3 = T1 + 5 N on the straight and vertical-S snakes, for
T1 = 5..30 N. The paper's text does not give the tensions of Fig. 7; we stop at T1 = 30 N so
that no tendon exceeds Fig. 6's 35 N. The paper's figures are not in its text: the numbers
quoted beside ours are the ones the text gives (payload at 35 N read off Fig. 6; the largest
increase from non-equal tension, "up to 35.50 % and 24.51 %").

The text does not say what that increase is relative to, so both readings are printed, per
tension level: the gain over all three tendons at T1 + 5 (the same two tendons, the third
slackened by 5 N) and over all three at T1 (the same third tendon, the other two tightened
by 5 N). Model: docs/model.md; defaults docs/model.md §7; the curved shapes are assumed.
"""
import sys
from pathlib import Path

import harp_nlp
from harp_nlp.studies.tension_sweep import sweep_tensions

ROOT = Path(__file__).resolve().parents[1] / "problems"
SHAPES = [("straight", "straight.yaml", "≈ 1.9"), ("horizontal S", "horizontal_s.yaml", "≈ 2.0"),
          ("vertical S", "vertical_s.yaml", "≈ 2.0-2.1"), ("non-planar", "nonplanar.yaml", "≈ 3.1-3.2")]
UNEQUAL = [("straight", "35.50 %"), ("vertical S", "24.51 %")]      # Table II, "up to"
LEVELS = [5, 10, 15, 20, 25, 30, 35]
md = "--markdown" in sys.argv


def table(header, rows):
    if md:
        print("| " + " | ".join(header) + " |\n|" + "---|" * len(header))
        for r in rows:
            print("| " + " | ".join(r) + " |")
    else:
        widths = [max(len(str(x)) for x in col) for col in zip(header, *rows)]
        for r in [header] + rows:
            print("  ".join(str(x).rjust(w) for x, w in zip(r, widths)))
    print()


def gain(a: float, b: float) -> float:
    """Relative increase of a over b, in %."""
    return (a / b - 1.0) * 100.0


print("Fig. 6 - payload [N] at equal tensions (defaults of docs/model.md §7; curved shapes assumed)\n")
rows, fig6 = [], {}
for name, file, paper in SHAPES:
    sweep = sweep_tensions(harp_nlp.load_problem(ROOT / file), LEVELS)
    fig6[name] = [r["payload"] for r in sweep]
    # the headline first (the paper's numbers are at 35 N), then the lower tensions
    rows.append([name, f"{fig6[name][-1]:.3f}", paper, f"{sweep[-1]['weakest_link']}"]
                + [f"{P:.3f}" for P in fig6[name][:-1]])
table(["shape", f"T={LEVELS[-1]}", "paper at 35 N", "weakest link at 35 N"] + [f"T={t}" for t in LEVELS[:-1]], rows)

print("Table II / Fig. 7 - T2 = T3 = T1 + 5 N: payload [N], and its gain over equal tensions,"
      " all at T1 + 5 and all at T1\n")
levels = LEVELS[:-1]
columns, best = [], []
for name, _ in UNEQUAL:
    file = dict((n, f) for n, f, _ in SHAPES)[name]
    unequal = [r["payload"] for r in sweep_tensions(harp_nlp.load_problem(ROOT / file), levels, (0, 5, 5))]
    up = [gain(a, b) for a, b in zip(unequal, fig6[name][1:])]       # all three at T1 + 5
    same = [gain(a, b) for a, b in zip(unequal, fig6[name][:-1])]    # all three at T1
    columns.append((unequal, up, same))
    best.append((max(up), max(same)))
rows = [[f"{t}"] + [x for unequal, up, same in columns
                    for x in (f"{unequal[i]:.3f}", f"{up[i]:+.1f} %", f"{same[i]:+.1f} %")]
        for i, t in enumerate(levels)]
rows.append(["largest"] + [x for (u, s) in best for x in ("", f"{u:+.1f} %", f"{s:+.1f} %")])
table(["T1 [N]"] + [h for name, _ in UNEQUAL
                    for h in (f"{name} [N]", "vs all at T1+5", "vs all at T1")], rows)
print("The paper: up to " + " and ".join(f"+{paper} ({name})" for name, paper in UNEQUAL)
      + "; its text does not say against which equal tensions.")
