"""Planning figures (matplotlib, headless): the planned snake with its target and obstacles,
and the payload against insertion depth. Each function writes one PNG and returns its path."""
from __future__ import annotations

import os
from collections.abc import Sequence

import numpy as np

from ..model.kinematics import link_frames
from ..studies.plots import _finish, _pyplot, utilisation


def planned_snake(plan, path: str | os.PathLike, obstacles: Sequence[Sequence[float]] = (),
                  title: str | None = None, reference=None) -> str:
    """The planned snake in 3D (links coloured by friction utilisation at its payload), the
    target, the requested tip axis and the obstacles; ``reference`` (a Problem, e.g. the
    straight snake) is drawn grey for comparison."""
    plt = _pyplot()
    from matplotlib import cm, colors

    p = plan.problem
    r = p.robot
    mm = 1e3
    R, O = link_frames(p.shape.phi, p.shape.theta, r.link_length)
    util = utilisation(p, plan.payload if plan.payload is not None else 0.0)
    norm, cmap = colors.Normalize(0, 1), cm.viridis
    fig = plt.figure(figsize=(12, 5.4))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    if reference is not None:
        _, O_ref = link_frames(reference.shape.phi, reference.shape.theta, r.link_length)
        ax.plot(*(O_ref * mm).T, color="0.6", lw=3, alpha=0.6, label="straight snake")
    for i in range(r.links):
        ax.plot(*(O[i:i + 2] * mm).T, lw=7, color=cmap(norm(min(util[i], 1.0))), solid_capstyle="round")
    ax.scatter(*(O * mm).T, s=8, color="k", depthshade=False)
    t = np.asarray(plan.target) * mm
    ax.scatter(*t, s=120, marker="*", color="crimson", depthshade=False,
               label=f"target (reached to {plan.tip_error:.1e} m)")
    if plan.tip_axis is not None:
        ax.quiver(*t, *(np.asarray(plan.tip_axis) * 0.12 * r.length * mm), color="crimson", lw=1.5)
    if plan.weakest_link is not None:
        ax.scatter(*(O[plan.weakest_link - 1] * mm), s=160, facecolors="none", edgecolors="red",
                   linewidths=2, depthshade=False, label=f"weakest: joint {plan.weakest_link}")
    u, v = np.mgrid[0:2 * np.pi:24j, 0:np.pi:12j]
    pts = [O * mm, t[None]]
    for k, ob in enumerate(obstacles):
        c, rad = np.asarray(ob[:3]) * mm, ob[3] * mm
        ax.plot_surface(c[0] + rad * np.cos(u) * np.sin(v), c[1] + rad * np.sin(u) * np.sin(v),
                        c[2] + rad * np.cos(v), color="tab:orange", alpha=0.35, linewidth=0)
        pts.append(np.array([c - rad, c + rad]))
    allp = np.concatenate(pts)
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    mid, half = (lo + hi) / 2, max((hi - lo).max() / 2, 10.0)
    ax.set(xlim=(mid[0] - half, mid[0] + half), ylim=(mid[1] - half, mid[1] + half),
           zlim=(mid[2] - half, mid[2] + half), xlabel="x [mm]", ylabel="y [mm]", zlabel="z [mm]")
    ax.set_box_aspect((1, 1, 1))
    ax.legend(loc="upper left", fontsize=8)
    fig.colorbar(cm.ScalarMappable(norm=norm, cmap=cmap), ax=ax, shrink=0.55, pad=0.1,
                 label="friction utilisation at the payload")
    pay = "unbounded" if plan.payload is None else f"{plan.payload:.3f} N"
    ax.set_title("3D", fontsize=9)
    bx = fig.add_subplot(1, 2, 2)                   # the view from above: obstacles as circles
    if reference is not None:
        bx.plot(O_ref[:, 0] * mm, O_ref[:, 1] * mm, color="0.6", lw=3, alpha=0.6)
    bx.plot(O[:, 0] * mm, O[:, 1] * mm, "o-", color="tab:blue", ms=3, lw=2, label="planned snake")
    bx.plot(*t[:2], "*", ms=14, color="crimson")
    for ob in obstacles:
        bx.add_patch(plt.Circle((ob[0] * mm, ob[1] * mm), ob[3] * mm, color="tab:orange", alpha=0.4))
        bx.add_patch(plt.Circle((ob[0] * mm, ob[1] * mm), (ob[3] + r.contact_radius) * mm, fill=False,
                                ls="--", color="tab:orange"))
    bx.set(xlabel="x [mm]", ylabel="y [mm]", aspect="equal",
           title="from above (dashed: obstacle grown by the link radius r_o)")
    fig.suptitle(title or f"planned shape: payload {pay} (closed form), "
                 f"T = [{', '.join(f'{x:.3g}' for x in plan.tensions)}] N", fontsize=10)
    return _finish(fig, bx, path)


def payload_by_depth(dep, path: str | os.PathLike, title: str | None = None) -> str:
    """Payload against insertion depth (the weakest depth marked); with a requirement, the
    least total tension per depth on a second axis."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.8, 4.4))
    k = np.array([d.depth for d in dep.depths])
    pay = np.array([np.nan if d.payload is None else d.payload for d in dep.depths])
    ax.plot(k, pay, "o-", color="tab:blue", label="payload at the file's tensions")
    if dep.weakest_depth is not None:
        w = dep.weakest_depth
        ax.plot([w], [pay[w - 1]], "o", ms=12, mfc="none", mec="red", mew=2,
                label=f"weakest depth {w}: {pay[w - 1]:.3f} N")
    ax.set(xlabel="insertion depth k (links deployed)", ylabel="payload [N]", xticks=k[::max(1, k.size // 10)])
    ax.set_yscale("log" if np.nanmax(pay) > 20 * max(np.nanmin(pay), 1e-9) else "linear")
    lines = ax.get_lines()
    if dep.require_payload is not None:
        bx = ax.twinx()
        tot = np.array([np.nan if d.total_tension is None else d.total_tension for d in dep.depths])
        lines += bx.plot(k, tot, "s--", color="tab:green",
                         label=f"least total tension for {dep.require_payload:g} N (right)")
        bx.set_ylabel("total tension [N]")
    ax.grid(alpha=0.3)
    ax.legend(lines, [x.get_label() for x in lines], loc="center right", fontsize=8)
    ax.set_title(title or f"{dep.name}: follow-the-leader deployment", fontsize=10)
    return _finish(fig, None, path)


def gait_payloads(gait, path: str | os.PathLike, title: str | None = None) -> str:
    """Payload against depth for the six steps of the gait (docs/model.md §9.4), one line per
    step, the weakest step circled; a requirement as a dashed line."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7.2, 4.6))
    styles = {"both": "-", "outer": "--", "inner": ":"}
    for number in range(1, 7):
        rows = [s for s in gait.steps if s.step == number]
        if not rows:
            continue
        k = np.array([s.inner_links for s in rows])
        pay = np.array([np.nan if s.payload is None else s.payload for s in rows])
        ax.plot(k, pay, styles[rows[0].locked], marker="o", ms=3,
                label=f"{number}. {rows[0].action} ({rows[0].locked} locked)")
    if gait.weakest is not None:
        w = gait.steps[gait.weakest]
        ax.plot([w.inner_links], [w.payload], "o", ms=12, mfc="none", mec="red", mew=2,
                label=f"weakest: step {w.step} at {w.outer_links}/{w.inner_links} links, {w.payload:.3f} N")
    if gait.require_payload:
        ax.axhline(gait.require_payload, color="k", lw=1, ls="-.", label=f"required {gait.require_payload:g} N")
    ax.set(xlabel="inner snake's links (depth)", ylabel="payload [N]")
    ax.set_yscale("log")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7, loc="upper right")
    ax.set_title(title or f"{gait.name}: the follow-the-leader gait", fontsize=10)
    return _finish(fig, None, path)
