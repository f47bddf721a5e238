"""The paper's Fig. 6 and Table II, computed by the model with the assumed defaults.

    python examples/reproduce_paper.py [--markdown]

Fig. 6: payload of the four validation shapes for equal tensions T = 5..35 N. Table II / Fig. 7:
T2 = T3 = T1 + 5 N on the straight and vertical-S snakes. The paper's figures are not in its
text; the numbers quoted beside ours are the ones its text and the issue give (payload at
35 N; the largest increase from non-equal tension).
"""
import sys
from pathlib import Path

import harp_nlp
from harp_nlp.studies.tension_sweep import tension_sweep

ROOT = Path(__file__).resolve().parents[1] / "problems"
SHAPES = [("straight", "straight.yaml", "≈ 1.9"), ("horizontal S", "horizontal_s.yaml", "≈ 2.0"),
          ("vertical S", "vertical_s.yaml", "≈ 2.0-2.1"), ("non-planar", "nonplanar.yaml", "≈ 3.1-3.2")]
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


print("Fig. 6 - payload [N] at equal tensions (model: MODEL.md §7 defaults; curved shapes assumed)\n")
rows, fig6 = [], {}
for name, file, paper in SHAPES:
    p = harp_nlp.load_problem(ROOT / file)
    sweep = tension_sweep(p, LEVELS)
    fig6[name] = sweep
    rows.append([name] + [f"{r['payload']:.3f}" for r in sweep] + [paper, f"{sweep[-1]['weakest_link']}"])
table(["shape"] + [f"T={t}" for t in LEVELS] + ["paper at 35 N", "weakest link at 35 N"], rows)

print("Table II / Fig. 7 - T2 = T3 = T1 + 5 N\n")
rows = []
for name, file, paper in [("straight", "straight.yaml", "35.50 %"), ("vertical S", "vertical_s.yaml", "24.51 %")]:
    p = harp_nlp.load_problem(ROOT / file)
    unequal = tension_sweep(p, LEVELS[:-1], (0, 5, 5))
    up = tension_sweep(p, [t + 5 for t in LEVELS[:-1]])          # all three at T1 + 5
    same = fig6[name][:-1]                                       # all three at T1
    gain_up = max(a["payload"] / b["payload"] - 1 for a, b in zip(unequal, up)) * 100
    gain_same = max(a["payload"] / b["payload"] - 1 for a, b in zip(unequal, same)) * 100
    rows.append([name] + [f"{r['payload']:.3f}" for r in unequal] +
                [f"+{gain_up:.1f} %", f"+{gain_same:.0f} %", paper])
table(["shape"] + [f"T1={t}" for t in LEVELS[:-1]] +
      ["max gain vs all at T1+5", "max gain vs all at T1", "paper: up to"], rows)
