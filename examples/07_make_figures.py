"""Regenerate every figure of the README with the harp-nlp commands.

    python examples/07_make_figures.py        (from the repository root; writes docs/figures/*.png)
"""
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "docs" / "figures"
P = ROOT / "problems"
CLI = [sys.executable, "-m", "harp_nlp"]
COMMANDS = [
    ["plot", P / "straight.yaml", "--out", OUT / "snake_straight.png"],
    ["plot", P / "nonplanar.yaml", "--out", OUT / "snake_nonplanar.png"],
    ["tension-sweep", P / "straight.yaml", P / "horizontal_s.yaml", P / "vertical_s.yaml",
     P / "nonplanar.yaml", "--plot", OUT / "fig6_tension.png"],
    ["tension-sweep", P / "straight.yaml", P / "vertical_s.yaml", "--offsets", "0", "5", "5",
     "--levels", "5", "10", "15", "20", "25", "30", "--plot", OUT / "fig7_unequal.png"],
    ["envelope", P / "straight.yaml", "--plane", "y-z", "--compare-tensions", "30", "35", "35",
     "--plot", OUT / "envelope_straight.png"],
    ["optimize", P / "straight.yaml", "--tension-min", "2", "--tension-max", "35",
     "--plot", OUT / "optimal_straight.png"],
    ["uncertainty", P / "straight.yaml", "--friction-normal", "0.58,0.03", "--tension-std", "1",
     "--load", "1.8", "--plot", OUT / "distribution_straight.png"],
    ["uncertainty", P / "vertical_s.yaml", "--friction-normal", "0.58,0.03", "--tension-std", "1",
     "--param", "joint_angles_deg=normal:0,0.3", "--load", "2.2", "--plot", OUT / "distribution_vertical_s.png"],
    ["study", ROOT / "examples" / "study_straight.yaml", "--out", Path(tempfile.mkdtemp()) / "straight.parquet",
     "--plot", OUT / "payload_map.png"],
]

OUT.mkdir(parents=True, exist_ok=True)
for cmd in COMMANDS:
    args = [str(a) for a in cmd]
    print("harp-nlp", " ".join(Path(a).name if "/" in a else a for a in args), flush=True)
    subprocess.run(CLI + args, check=True, stdout=subprocess.DEVNULL)
print(f"wrote {len(COMMANDS)} figures to {OUT.relative_to(ROOT)}/")
