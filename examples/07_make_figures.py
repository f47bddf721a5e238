"""Regenerate the manual's figures of the solver and the studies with the harp-nlp commands.

    python examples/07_make_figures.py [--out docs/figures] [--only NAME ...]

Each figure is one command line, printed as it runs; the figures are docs/figures/snake_straight.png,
docs/figures/snake_nonplanar.png, docs/figures/fig6_tension.png, docs/figures/fig7_unequal.png,
docs/figures/envelope_straight.png, docs/figures/optimal_straight.png,
docs/figures/distribution_straight.png, docs/figures/distribution_vertical_s.png and
docs/figures/payload_map.png. ``--only snake_straight`` makes one of them (the tests do that).
"""
import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("--out", type=Path, default=ROOT / "docs" / "figures", help="directory of the figures")
ap.add_argument("--only", nargs="+", metavar="NAME", help="only these figures (file stems)")
args = ap.parse_args()
OUT = args.out
P = ROOT / "problems"
CLI = [sys.executable, "-m", "harp_nlp"]
COMMANDS = [
    ["plot", P / "straight.yaml", "--plot", OUT / "snake_straight.png"],
    ["plot", P / "nonplanar.yaml", "--plot", OUT / "snake_nonplanar.png"],
    ["tension-sweep", P / "straight.yaml", P / "horizontal_s.yaml", P / "vertical_s.yaml",
     P / "nonplanar.yaml", "--plot", OUT / "fig6_tension.png"],
    ["tension-sweep", P / "straight.yaml", P / "vertical_s.yaml", "--offsets", "0", "5", "5",
     "--levels", "5", "10", "15", "20", "25", "30", "--plot", OUT / "fig7_unequal.png"],
    ["envelope", P / "straight.yaml", "--plane", "y-z", "--compare-tensions", "30", "35", "35",
     "--plot", OUT / "envelope_straight.png"],
    ["optimize", P / "straight.yaml", "--tension-min", "2", "--tension-max", "35",
     "--plot", OUT / "optimal_straight.png"],
    ["uncertainty", P / "straight.yaml", "--friction-normal", "0.58,0.03", "--tension-std", "1",
     "--require-payload", "1.8", "--plot", OUT / "distribution_straight.png"],
    ["uncertainty", P / "vertical_s.yaml", "--friction-normal", "0.58,0.03", "--tension-std", "1",
     "--param", "joint_angles_deg=normal:0,0.3", "--require-payload", "2.2", "--plot", OUT / "distribution_vertical_s.png"],
    ["study", ROOT / "examples" / "study_straight.yaml", "--out", Path(tempfile.mkdtemp()) / "straight.parquet",
     "--plot", OUT / "payload_map.png"],
]

chosen = [c for c in COMMANDS if not args.only or Path(c[-1]).stem in args.only]
if args.only and len(chosen) != len(args.only):
    sys.exit(f"unknown figure in {args.only}; the figures: {', '.join(Path(c[-1]).stem for c in COMMANDS)}")
OUT.mkdir(parents=True, exist_ok=True)
for cmd in chosen:
    words = [str(a) for a in cmd]
    print("harp-nlp", " ".join(Path(a).name if "/" in a else a for a in words), flush=True)
    subprocess.run(CLI + words, check=True, stdout=subprocess.DEVNULL)
print(f"wrote {len(chosen)} figures to {OUT}/")
