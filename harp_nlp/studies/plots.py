"""Figures (matplotlib, headless): the snake in 3D coloured by friction utilisation, per-link
payload bars, payload against tension, and the polar force envelope. Each function writes one
PNG and returns its path."""
from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..model.contact import contact_state, utilisation as contact_utilisation
from ..errors import MissingDependencyError
from ..model.kinematics import link_frames, tendon_points, to_world
from ..model.problem import Problem
from ..solvers.result import Result


def _pyplot():
    try:
        import matplotlib
    except ImportError:
        raise MissingDependencyError("plots need matplotlib: pip install matplotlib") from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _finish(fig, ax, path: str | os.PathLike, legend: bool = True) -> str:
    """Grid, legend, layout; write the PNG and close the figure."""
    if ax is not None:
        ax.grid(alpha=0.3)
        if legend:
            ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    _pyplot().close(fig)
    return str(path)


def utilisation(problem: Problem, load: float, forces: Any = None) -> np.ndarray:
    """max(F_f / (mu_f F_N), |M_t| / (mu_m F_N)) of every joint at ``load`` (1 = slipping); with
    contacts along the body, with their ``forces`` (C, 3; world, N) held fixed (docs/model.md §3.2);
    of a whole HARP in a single-snake state, at the locked snake's contact (§9.2)."""
    from ..solvers.solve import problem_wrenches
    w, r = problem_wrenches(problem), problem.carrier        # the tendon state's wrenches (§8)
    if forces is not None and problem.contacts:
        from ..solvers.supported import supported_wrench
        w = supported_wrench(w, problem.contact_maps(), np.asarray(forces, dtype=float))
    F, M = w.at(load)
    s = contact_state(F, M, r.contact_radius, w.axis)
    return np.where(s.normal_force > 0, contact_utilisation(s, r), np.inf)


def snake(problem: Problem, result: Result, path: str | os.PathLike, title: str | None = None) -> str:
    """3D snake with its tendons, links coloured by utilisation at the snake's payload, the
    weakest link marked, and the per-link payloads as bars."""
    plt = _pyplot()
    from matplotlib import cm, colors

    r = problem.robot
    R, O = link_frames(problem.shape.phi, problem.shape.theta, r.link_length)
    load = result.payload if result.bounded else 0.0
    forces = getattr(result, "contact_forces", None)          # with contacts: the certified forces
    util = utilisation(problem, load, None if forces is None else [f.force for f in forces])
    norm = colors.Normalize(0, 1)
    cmap = cm.viridis
    fig = plt.figure(figsize=(12, 5.2))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    mm = 1e3
    for i in range(r.links):                                  # link i spans O_{i-1} .. O_i
        seg = O[i:i + 2] * mm
        ax.plot(*seg.T, lw=7, color=cmap(norm(min(util[i], 1.0))), solid_capstyle="round")
    ax.scatter(*(O * mm).T, s=8, color="k", depthshade=False)
    entry, exit_ = tendon_points(r)
    a, b = to_world(R, O, entry), to_world(R, O, exit_)       # (n+1, K, 3)
    for k in range(r.tendons):
        path_k = np.stack([b[:-1, k], a[1:, k]], axis=1).reshape(-1, 3) * mm
        ax.plot(*path_k.T, lw=0.8, color="0.35", label="tendons" if k == 0 else None)
    if result.bounded:
        j = result.weakest_link
        ax.scatter(*(O[j - 1] * mm), s=160, facecolors="none", edgecolors="red", linewidths=2,
                   depthshade=False, label=f"weakest: joint {j} ({result.binding})")
    tip = (O[-1] + R[-1] @ np.asarray(problem.load_point)) * mm
    u = np.asarray(problem.load_direction) * 0.15 * r.length * mm
    ax.quiver(*tip, *u, color="crimson", lw=2, label="load direction")
    lo, hi = (O * mm).min(axis=0), (O * mm).max(axis=0)
    mid, half = (lo + hi) / 2, max((hi - lo).max() / 2, 10.0)
    ax.set(xlim=(mid[0] - half, mid[0] + half), ylim=(mid[1] - half, mid[1] + half),
           zlim=(mid[2] - half, mid[2] + half), xlabel="x [mm]", ylabel="y [mm]", zlabel="z [mm]")
    ax.set_box_aspect((1, 1, 1))
    ax.legend(loc="upper left", fontsize=8)
    sm = cm.ScalarMappable(norm=norm, cmap=cmap)
    fig.colorbar(sm, ax=ax, shrink=0.6, pad=0.1,
                 label="friction utilisation at the payload\nmax(F_f / μ_f F_N, |M_t| / μ_m F_N)")
    ax.set_title("shape and utilisation" + (f" at {load:.3f} N" if result.bounded else " (unloaded)"))

    bx = fig.add_subplot(1, 2, 2)
    per = np.array(result.per_link, dtype=float)
    links = np.arange(1, r.links + 1)
    finite = np.isfinite(per)
    bx.bar(links[finite], per[finite], color=["red" if l == result.weakest_link else "tab:blue"
                                              for l in links[finite]])
    if (~finite).any():
        bx.bar(links[~finite], np.full((~finite).sum(), per[finite].max() if finite.any() else 1),
               color="0.85", hatch="//", label="unbounded")
        bx.legend()
    bx.set(xlabel="joint (link i-1 to link i)", ylabel="joint payload [N]", xticks=links[::max(1, r.links // 10)])
    bx.set_yscale("log" if finite.any() and per[finite].max() > 20 * max(per[finite].min(), 1e-9) else "linear")
    bx.set_title("per-link payload (red: weakest)")
    fig.suptitle(title or problem.name)
    return _finish(fig, None, path)


def tension_curves(curves: Sequence[tuple[str, Sequence[dict[str, Any]]]], path: str | os.PathLike,
                   title: str = "payload against tendon tension",
                   measured: dict[str, Sequence[tuple[float, float]]] | None = None) -> str:
    """Payload against tension level, one curve per (label, tension_sweep rows)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for label, rows in curves:
        x = [r["level"] for r in rows]
        y = [np.nan if r["payload"] is None else r["payload"] for r in rows]
        ax.plot(x, y, "o-", label=label)
    for label, pts in (measured or {}).items():
        ax.plot(*zip(*pts), "kx", ms=8, label=label)
    ax.set(xlabel="tension T1 [N] (others as labelled)", ylabel="payload [N]", title=title)
    ax.set_ylim(bottom=0)
    return _finish(fig, ax, path)


def polar_envelope(envelopes: Sequence[tuple[str, Any]], plane: str, path: str | os.PathLike,
                   title: str | None = None) -> str:
    """Payload against load direction in a world plane, one curve per (label, Envelope)."""
    plt = _pyplot()
    fig = plt.figure(figsize=(5.6, 5.6))
    ax = fig.add_subplot(projection="polar")
    top = 0.0
    for label, env in envelopes:
        p = np.where(np.isfinite(env.payload), env.payload, np.nan)
        ang = np.r_[env.angles, env.angles[:1]]
        ax.plot(ang, np.r_[p, p[:1]], label=f"{label}: min {env.weakest_payload:.2f} N")
        top = max(top, np.nanmax(p) if np.isfinite(p).any() else 0)
    a, b = plane.split("-")
    ax.set_title(title or f"payload [N] against load direction in the {plane} plane\n"
                 f"(angle from +{a} toward +{b}; gaps: unbounded)", fontsize=10)
    ax.set_rlim(0, top * 1.05 if top > 0 else 1)
    from matplotlib.ticker import MaxNLocator
    ax.yaxis.set_major_locator(MaxNLocator(4))
    ax.set_rlabel_position(202.5)                      # radial labels clear of the curves' labels
    ax.legend(loc="lower left", bbox_to_anchor=(0.0, -0.18), fontsize=8)
    return _finish(fig, None, path)


def predicted_measured(table: dict[str, Any], path: str | os.PathLike) -> str:
    """Predicted against measured payload, one colour per configuration, with y = x."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(5.6, 5.2))
    top = 0.0
    for name in table["configurations"]:
        rows = [r for r in table["rows"] if r["configuration"] == name]
        m, p = [r["measured"] for r in rows], [r["predicted"] for r in rows]
        ax.plot(m, p, "o", ms=4, label=os.path.splitext(os.path.basename(name))[0])
        top = max(top, max(m), max(p))
    ax.plot([0, top * 1.05], [0, top * 1.05], "k--", lw=1, label="predicted = measured")
    o = table["overall"]
    ax.set(xlabel="measured payload [N]", ylabel="predicted payload [N]", xlim=(0, top * 1.05),
           ylim=(0, top * 1.05), title=f"model against measurement\nmean abs error {o['mean_abs_error']:.3f} N,"
           f" max {o['max_error']:.3f} N")
    ax.set_aspect("equal")
    return _finish(fig, ax, path)


def distribution(dist: Any, path: str | os.PathLike, title: str = "payload under uncertainty") -> str:
    """A :class:`~harp_nlp.studies.uncertainty.PayloadDistribution`: histogram of the sampled
    payloads with the 5/50/95 % quantiles (and the load held, if given), and how often each
    link is the weakest, by binding constraint."""
    plt = _pyplot()
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.2), gridspec_kw={"width_ratios": [3, 2]})
    p = dist.payloads[np.isfinite(dist.payloads)]
    ax.hist(p, bins=min(80, max(10, int(np.sqrt(p.size)))), color="tab:blue", alpha=0.75)
    for k, style in zip(("5", "50", "95"), (":", "-", ":")):
        q = dist.quantiles[k]
        if q is not None:
            ax.axvline(q, color="k", ls=style, lw=1.3, label=f"{k} %: {q:.3f} N")
    if dist.require_payload is not None:
        ax.axvline(dist.require_payload, color="crimson", lw=1.5,
                   label=f"load {dist.require_payload:g} N: holds {100 * dist.probability_holds:.1f} %")
    ax.set(xlabel="payload [N]", ylabel="samples",
           title=f"{dist.samples} samples: mean {dist.mean:.3f} N, std {dist.std:.3f} N"
           if dist.mean is not None else f"{dist.samples} samples")
    links = sorted({w["link"] for w in dist.weakest_link_fractions if w["link"] is not None})
    bindings = sorted({w["binding"] for w in dist.weakest_link_fractions if w["link"] is not None})
    bottom = np.zeros(len(links))
    for b in bindings:
        h = np.array([sum(w["fraction"] for w in dist.weakest_link_fractions if w["link"] == l and w["binding"] == b)
                      for l in links])
        bx.bar([str(l) for l in links], 100 * h, bottom=bottom, label=b)
        bottom += 100 * h
    bx.set(xlabel="weakest link", ylabel="% of samples", title="weakest link and binding constraint")
    bx.legend(fontsize=8)
    bx.grid(alpha=0.3)
    import textwrap
    fig.suptitle(textwrap.fill(title, 120), fontsize=10)
    return _finish(fig, ax, path)


def payload_map(columns: dict[str, Any], x: str, y: str, facet: str | None, path: str | os.PathLike,
                title: str = "payload map", others: Sequence[str] = ()) -> str:
    """Payload over two varied keys of a study (a colour map per value of ``facet``, at most 12
    panels); where ``others`` keys vary too, each cell shows their least payload (the worst case)."""
    plt = _pyplot()
    from matplotlib import colors

    pay = np.asarray(columns["payload"], dtype=float)
    xs, ys = np.asarray(columns[x], dtype=float), np.asarray(columns[y], dtype=float)
    fv = np.asarray(columns[facet], dtype=float) if facet else np.zeros(pay.size)
    ux, uy, uf = np.unique(xs), np.unique(ys), np.unique(fv)
    if uf.size > 12:
        uf = uf[np.linspace(0, uf.size - 1, 12).round().astype(int)]
    cols = min(4, uf.size)
    rows = -(-uf.size // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.4 * cols + 1.2, 3.0 * rows + 0.8), squeeze=False,
                             sharex=True, sharey=True)
    ix, iy = np.searchsorted(ux, xs), np.searchsorted(uy, ys)
    grids = []
    for f in uf:                                   # least payload per cell (inf: unbounded or none)
        grid = np.full((uy.size, ux.size), np.inf)
        m = fv == f
        np.minimum.at(grid, (iy[m], ix[m]), pay[m])
        grids.append(np.where(np.isfinite(grid), grid, np.nan))
    top = max((np.nanmax(g) for g in grids if np.isfinite(g).any()), default=1.0)
    norm = colors.Normalize(0, top)
    for k, (ax, f, shown) in enumerate(zip(axes.flat, uf, grids)):
        mesh = ax.pcolormesh(ux, uy, shown, norm=norm, cmap="viridis", shading="nearest")
        if ux.size > 1 and uy.size > 1 and np.isfinite(shown).sum() > 3 and np.nanmax(shown) > np.nanmin(shown):
            cs = ax.contour(ux, uy, shown, levels=4, colors="w", linewidths=0.6)
            ax.clabel(cs, fontsize=7, fmt="%.2f")
        ax.set_title(f"{facet} = {f:g}" if facet else "", fontsize=9)
        if k % cols == 0:
            ax.set_ylabel(y)
        if k >= (rows - 1) * cols:
            ax.set_xlabel(x)
    for ax in list(axes.flat)[uf.size:]:
        ax.set_visible(False)
    import textwrap
    label = "payload [N]" + (" (least over " + ", ".join(others) + ")" if others else "")
    fig.colorbar(mesh, ax=axes, label=textwrap.fill(label, 45), shrink=0.9)
    fig.suptitle(title)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return str(path)
