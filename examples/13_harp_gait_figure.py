"""docs/figures/harp_gait.png: the payload of the six steps of the follow-the-leader gait against
depth on problems/harp_gait.yaml (docs/model.md §9.4), and the table of docs/guide/harp.md: how
much the inner snake adds once both snakes are locked, on the shipped shapes.

    python examples/13_harp_gait_figure.py [FIG.png]     (from the repository root; needs matplotlib)

Every number comes from harp_nlp: the gait by walk_gait (the closed form; in both locked, the
closed-form search over the share), the table by solve (the NLP; both locked by the program with
the share as a variable), each shipped outer-only file with the assumed inner snake of
docs/model.md §9.1 (robot.inner: {}) and its central cable at 30 N.
"""
import dataclasses
import sys
from pathlib import Path

import harp_nlp
from harp_nlp.planning import plots

ROOT = Path(__file__).resolve().parents[1]
OUT = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "docs" / "figures" / "harp_gait.png"


def table() -> list[str]:
    rows = ["| shipped problem | outer alone [N] | outer locked [N] | inner locked [N] | both: one snake [N] |"
            " both locked [N] | both / outer locked |", "|---|---|---|---|---|---|---|"]
    for f in sorted((ROOT / "problems").glob("*.yaml")):
        p = harp_nlp.load_problem(f)
        if p.robot.inner is not None or p.contacts:     # the outer snake alone, no support
            continue
        alone = harp_nlp.solve(p).payload
        q = dataclasses.replace(p, robot=dataclasses.replace(p.robot, inner={}), inner_tension=30.0)
        outer, inner, both = (harp_nlp.solve(q.with_locked(s)) for s in ("outer", "inner", "both"))
        rows.append(f"| {f.name} | {alone:.4f} | {outer.payload:.4f} | {inner.payload:.4f} |"
                    f" {both.payload_single:.4f} | {both.payload:.4f} | {both.payload / outer.payload:.3f} |")
    return rows


def main() -> None:
    gait = harp_nlp.walk_gait(harp_nlp.load_problem(ROOT / "problems" / "harp_gait.yaml"))
    print(plots.gait_payloads(gait, OUT))
    w = gait.steps[gait.weakest]
    print(f"weakest: step {w.step} ({w.action}) at {w.outer_links}/{w.inner_links} links, {w.payload:.4f} N")
    print("\n".join(table()))


if __name__ == "__main__":
    main()
