"""Figures of a tuning run: cost convergence per start, and tuned vs untuned tracking."""
import io

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from derivations.atomic_write import write_atomic  # noqa: E402
from derivations.cli import UserError  # noqa: E402
from verify.sim.metrics import position_error


def _save(fig, path):
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, metadata={"Software": None})
    plt.close(fig)
    try:
        write_atomic(path, buf.getvalue())
    except OSError as err:
        raise UserError(f"{path}: cannot write: {err.strerror or err}") from None


def plot_convergence(results, path):
    """Model cost per IPOPT iteration for every start (log scale)."""
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    for n, r in enumerate(results):
        h = np.array([(it, f) for it, f, _, _ in r["history"]]) if r["history"] else np.zeros((0, 2))
        if len(h):
            ax.semilogy(h[:, 0], h[:, 1], marker=".", label=f"start {n + 1}: {r['status']}")
    ax.set_xlabel("IPOPT iteration")
    ax.set_ylabel("objective (smoothed tuning model)")
    ax.set_title("Cost convergence")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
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
