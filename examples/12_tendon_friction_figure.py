"""docs/figures/tendon_friction.png: the payload of every shipped problem against the tendon
friction mu_t (docs/model.md §8), 0 to 0.3: the band between the pulled and the released state,
and the worst state (the smallest payload while the tendons stick). The straight snakes are flat:
their tendons do not wrap.

    python examples/12_tendon_friction_figure.py      (from the repository root; needs matplotlib)

Every number comes from harp_nlp.solve_batch (the closed form) with params={"tendon_friction": ...}.
"""
import sys
from pathlib import Path

import numpy as np

import harp_nlp

ROOT = Path(__file__).resolve().parents[1]
OUT = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "docs" / "figures" / "tendon_friction.png"
MU = np.linspace(0.0, 0.3, 31)


def curves(problem: harp_nlp.Problem) -> dict[str, np.ndarray]:
    """Payload (N) against MU in each tendon state."""
    B = len(MU)
    tile = lambda a: np.tile(a, (B, 1))  # noqa: E731
    return {state: harp_nlp.solve_batch(problem.robot, tile(problem.shape.phi), tile(problem.shape.theta),
                                          problem.tensions, problem.load_direction, problem.gravity,
                                          problem.load_point, params={"tendon_friction": MU},
                                          tendon_state=state)["payload"]
            for state in harp_nlp.TENDON_STATES}


def main() -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    files = [f for f in sorted((ROOT / "problems").glob("*.yaml"))      # the outer snake alone (§1-8)
             if harp_nlp.load_problem(f).robot.inner is None and not harp_nlp.load_problem(f).contacts]
    fig, axes = plt.subplots(2, 3, figsize=(12, 6.5), sharex=True)
    for ax, f in zip(axes.ravel(), files):
        p = harp_nlp.load_problem(f)
        c = curves(p)
        ax.fill_between(MU, c["pulled"], c["released"], color="tab:blue", alpha=0.25,
                        label="pulled – released")
        ax.plot(MU, c["pulled"], color="tab:blue", lw=1.2, label="pulled (default)")
        ax.plot(MU, c["released"], color="tab:blue", lw=0.8, ls="--", label="released")
        ax.plot(MU, c["worst"], color="tab:red", lw=1.5, label="worst")
        ax.set_title(f"{p.name}\n({f.name})", fontsize=9)
        ax.set_ylim(bottom=0)
        ax.grid(alpha=0.3)
        print(f"{f.name:24s} mu_t = 0: {c['pulled'][0]:.4f} N;  mu_t = 0.1: pulled {c['pulled'][10]:.4f}, "
              f"released {c['released'][10]:.4f}, worst {c['worst'][10]:.4f} N")
    for ax in axes[-1]:
        ax.set_xlabel("tendon friction mu_t")
    for ax in axes[:, 0]:
        ax.set_ylabel("payload [N]")
    axes[0, 0].legend(fontsize=8, loc="lower left")
    fig.suptitle("Payload against tendon friction (closed form; channel_length 6 mm, assumed)", fontsize=11)
    fig.tight_layout()
    OUT.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(OUT, dpi=110)
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
