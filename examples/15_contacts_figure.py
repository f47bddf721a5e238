"""docs/figures/resting_on_tissue.png: the payload of a horizontal snake resting on tissue under its
middle links (problems/resting_on_tissue.yaml) against the supports' friction mu_e, for two caps,
beside the unsupported payload, and the table of docs/guide/loads-and-contacts.md.

    python examples/15_contacts_figure.py [FIG.png]     (from the repository root; needs matplotlib)

Every number comes from harp_nlp.solve: the whole-snake CasADi/IPOPT program with the contacts,
certified by each joint's closed-form test (docs/model.md §3.2), and payload_unsupported, the
same snake without them.
"""
import dataclasses
import sys
from pathlib import Path

import harp_nlp

ROOT = Path(__file__).resolve().parents[1]
OUT = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "docs" / "figures" / "resting_on_tissue.png"
FRICTIONS = (0.0, 0.1, 0.2, 0.3, 0.45, 0.6)
CAPS = (0.25, 0.5)


def with_supports(p: harp_nlp.Problem, friction: float, cap: float) -> harp_nlp.Problem:
    return dataclasses.replace(p, contacts=tuple(dataclasses.replace(c, friction=friction, max_force=cap)
                                                 for c in p.contacts))


def main() -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    p = harp_nlp.load_problem(ROOT / "problems" / "resting_on_tissue.yaml")
    payload = {cap: [harp_nlp.solve(with_supports(p, mu, cap)) for mu in FRICTIONS] for cap in CAPS}
    unsupported = payload[CAPS[0]][0].payload_unsupported
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    for cap, rs in payload.items():
        ax.plot(FRICTIONS, [r.payload for r in rs], "o-", label=f"supported, max_force {cap:g} N per contact")
    ax.axhline(unsupported, color="k", ls="--", label="payload_unsupported (no contacts)")
    ax.set_xlabel("support friction mu_e")
    ax.set_ylabel("payload [N]")
    ax.set_title("resting on tissue under links 8, 10, 12")
    ax.legend(loc="center right", fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    OUT.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(OUT, dpi=120)
    print(OUT)
    print("| mu_e | " + " | ".join(f"payload, max_force {c:g} N [N]" for c in CAPS) + " | payload_unsupported [N] |")
    print("|---|" + "---|" * len(CAPS) + "---|")
    for k, mu in enumerate(FRICTIONS):
        print(f"| {mu:g} | " + " | ".join(f"{payload[c][k].payload:.4f}" for c in CAPS) + f" | {unsupported:.4f} |")


if __name__ == "__main__":
    main()
