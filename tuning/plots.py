"""Figures of a tuning run (cost convergence per start, tuned vs untuned tracking, Pareto and epsilon
fronts) and of a speed plan."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from common.files import save_png
from verify.sim.metrics import position_error


def _save(fig, path):
    save_png(fig, path, dpi=110)


def plot_convergence(results, path):
    """Model cost per IPOPT iteration for every start (log scale)."""
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    for n, r in enumerate(results):
        h = np.array([(it, f) for it, f, _, _ in r["history"]]) if r["history"] else np.zeros((0, 2))
        if len(h):
            ax.semilogy(h[:, 0], h[:, 1], marker=".", label=f"start {n + 1}: {r['status']}")
    ax.set_xlabel("IPOPT iteration")
    ax.set_ylabel("objective (surrogate model)")
    ax.set_title("IPOPT convergence of each polish")
    ax.grid(True, which="both", alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=8)
    else:
        ax.text(0.5, 0.5, "no IPOPT run (population only)", ha="center", va="center", transform=ax.transAxes)
    fig.tight_layout()
    _save(fig, path)


def plot_tracking(runs_before, runs_after, path):
    """Position error of each run (the target runs, or the tuning set), untuned vs tuned, and the first one's path."""

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.3))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for n, name in enumerate(runs_after):
        for runs, style, tag in ((runs_before, "--", "untuned"), (runs_after, "-", "tuned")):
            batch, j = runs[name]
            e = position_error(batch)[j]
            ax1.semilogy(batch.t, np.maximum(e, 1e-7), style, color=colors[n % len(colors)], lw=1.2,
                         label=f"{name} ({tag})")
    ax1.axhline(0.002, color="k", lw=0.8, ls=":")
    ax1.axvline(0.6, color="k", lw=0.8, ls=":")
    ax1.set_xlabel("t (s)")
    ax1.set_ylabel("position error |p_d - p| (m)")
    ax1.set_title("Exact law: untuned (dashed) vs tuned (solid)")
    ax1.grid(True, which="both", alpha=0.3)
    ax1.legend(fontsize=7)
    first = next(iter(runs_after))
    for runs, style, tag in ((runs_before, "--", "untuned"), (runs_after, "-", "tuned")):
        batch, j = runs[first]
        ax2.plot(batch.x[j], batch.y[j], style, lw=1.2, label=tag)
    batch, j = runs_after[first]
    ax2.plot(batch.xd[j], batch.yd[j], "k:", lw=1.0, label="reference")
    ax2.set_aspect("equal")
    ax2.set_xlabel("X (m)")
    ax2.set_ylabel("Y (m)")
    ax2.set_title(first)
    ax2.grid(True, alpha=0.3)
    ax2.legend(fontsize=8)
    fig.tight_layout()
    _save(fig, path)


def plot_pareto(values, labels, chosen, path):
    """Pareto front of three requirement values (columns of ``values``): settle time against
    chattering, coloured by the slip-estimate robustness metric; ``chosen`` row circled."""
    fig, ax = plt.subplots(figsize=(6.6, 4.6))
    sc = ax.scatter(values[:, 0], values[:, 1], c=values[:, 2] * 1000, cmap="viridis", s=28)
    if chosen is not None:
        ax.scatter(values[chosen, 0], values[chosen, 1], s=140, facecolors="none", edgecolors="red",
                   label="written gains")
        ax.legend(fontsize=8)
    for n, (x, y) in enumerate(values[:, :2]):
        ax.annotate(str(n), (x, y), fontsize=7, xytext=(3, 3), textcoords="offset points")
    ax.set_xlabel(labels[0])
    ax.set_ylabel(labels[1])
    fig.colorbar(sc, ax=ax, label=labels[2] + " [mm]")
    ax.set_title("Pareto front of the exactly evaluated gain sets (hard requirements met)")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    _save(fig, path)


def plot_epsilon_front(front, path):
    """The epsilon-constraint trade-off: best objective (settle time) against the bound on the
    constrained requirement; infeasible bounds marked with a cross."""
    rows = front["rows"]
    b = [q["bound"] for q in rows]
    y = [q["objective"] for q in rows]
    ok = [q["feasible"] for q in rows]
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    ax.plot(b, y, "-", color="0.6", lw=1)
    ax.plot([x for x, f in zip(b, ok) if f], [v for v, f in zip(y, ok) if f], "o", label="feasible")
    if not all(ok):
        ax.plot([x for x, f in zip(b, ok) if not f], [v for v, f in zip(y, ok) if not f], "x", color="red",
                label="a hard requirement missed")
    ax.set_xscale("log")
    ax.set_xlabel(f"bound on {front['constrained']} [{front['constrained_unit']}]")
    ax.set_ylabel(f"{front['objective']} [{front['objective_unit']}]")
    ax.set_title("What the bound costs: epsilon-constraint sweep on the exact law")
    ax.grid(True, alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.tight_layout()
    _save(fig, path)


def plot_speed_plan(plan, vehicle, ground, path):
    """A speed plan (`verify.sim.speed_plan`): v(s) under each limit's pointwise cap, and the path coloured by v."""
    from verify.sim.speed_plan import pointwise_caps

    p = plan.path
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.3))
    for name, cap in pointwise_caps(p, vehicle, ground, plan.settings).items():
        ax1.plot(p.s, np.minimum(cap, 2 * max(float(np.max(p.v_nom)), 1e-3)), ":", lw=1.0, label=f"{name} cap")
    ax1.plot(p.s, plan.v, "k-", lw=1.6, label=f"plan ({plan.time:.2f} s)")
    ax1.set_xlabel("s, arc length (m)")
    ax1.set_ylabel("v (m/s)")
    ax1.set_title("Minimum-time speed profile and the limits (zero acceleration)")
    ax1.grid(True, alpha=0.3)
    ax1.legend(fontsize=7)
    sc = ax2.scatter(p.x, p.y, c=plan.v, s=4, cmap="viridis")
    fig.colorbar(sc, ax=ax2, label="v (m/s)")
    ax2.set_aspect("equal")
    ax2.set_xlabel("X (m)")
    ax2.set_ylabel("Y (m)")
    ax2.set_title("Path, coloured by the planned speed")
    ax2.grid(True, alpha=0.3)
    fig.tight_layout()
    _save(fig, path)
