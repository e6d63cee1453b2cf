"""The paper reproduction's figures (Figs. 3-16) and the online-estimation study's, as deterministic PNGs.

Each function draws from simulation results it is given (nothing is simulated here) and writes
through `save_png`: 80 dpi, no software tag, written atomically, so a re-run gives the same bytes.
"""

import numpy as np

from common.files import save_png
from verify.sim.metrics import heading_error, position_error


def _pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt




def paper_figures(outdir, batch, names, veh_batch, veh_names):
    """Figs. 3-15 of the paper from the 1 kHz runs, and Fig. 16 from the vehicle runs; returns the file names."""
    plt = _pyplot()

    figdir = outdir / "figures"
    figdir.mkdir(parents=True, exist_ok=True)
    ix = {n: j for j, n in enumerate(names)}
    t = batch.t
    style = {"paper": ("C0", "-", "paper law"), "exact": ("C2", "--", "exact law"),
             "kanayama": ("C3", ":", "Kanayama 1990"), "uncompensated": ("C0", "-", "no compensation (Eq. 18)"),
             "compensated": ("C1", "-", "compensated (Eq. 25/26)"), "paper_fixed": ("C4", "-.", "paper_fixed"),
             }
    written = []

    def save(fig, name):
        save_png(fig, figdir / name)
        written.append(name)

    def series(case, runs, signal, title, ylabel, fname, transform=None, ref=None, log=False, zoom=3.0):
        # Left: the first `zoom` seconds (the transient the paper's numbers are about); right: the run.
        fig, axes = plt.subplots(1, 2, figsize=(10, 3.6), gridspec_kw={"width_ratios": [1, 1.6]})
        for ax, window in zip(axes, (t <= zoom, slice(None))):
            if ref is not None:
                j = ix[f"{case}/{runs[0]}"]
                ax.plot(t[window], ref(j)[window], color="k", lw=1.0, label="reference")
            for r in runs:
                j = ix[f"{case}/{r}"]
                c, ls, lab = style[r]
                y = signal(j)
                y = y if transform is None else transform(y)
                ax.plot(t[window], y[window], color=c, ls=ls, lw=1.2, label=lab)
            if log:
                ax.set_yscale("log")
            ax.set_xlabel("t (s)")
            ax.grid(True, alpha=0.3)
        axes[0].set_ylabel(ylabel)
        axes[0].set_title(f"first {zoom:g} s", fontsize=9)
        axes[1].set_title(title)
        axes[1].legend(loc="best", fontsize=8)
        fig.tight_layout()
        save(fig, fname)

    def trajectory(case, runs, title, fname):
        fig, ax = plt.subplots(figsize=(5, 5))
        j0 = ix[f"{case}/{runs[0]}"]
        ax.plot(batch.xd[j0], batch.yd[j0], color="k", lw=1.0, label="reference")
        for r in runs:
            j = ix[f"{case}/{r}"]
            c, ls, lab = style[r]
            ax.plot(batch.x[j], batch.y[j], color=c, ls=ls, lw=1.2, label=lab)
        ax.set_aspect("equal")
        ax.set_xlabel("X (m)")
        ax.set_ylabel("Y (m)")
        ax.set_title(title)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=8)
        fig.tight_layout()
        save(fig, fname)

    def near_reference(j):
        # Heading shown as theta_d + wrap(theta - theta_d): a full extra turn is no tracking error.
        return np.degrees(batch.thetad[j] + np.arctan2(np.sin(batch.theta[j] - batch.thetad[j]),
                                                       np.cos(batch.theta[j] - batch.thetad[j])))
    pos = position_error(batch)
    head = np.degrees(heading_error(batch))
    ns = ("paper", "exact", "kanayama")
    series("noslip", ns, lambda j: batch.x[j], "Fig. 3: X tracking, no slip", "X (m)", "fig03_x_noslip.png",
           ref=lambda j: batch.xd[j])
    series("noslip", ns, lambda j: batch.y[j], "Fig. 4: Y tracking, no slip", "Y (m)", "fig04_y_noslip.png",
           ref=lambda j: batch.yd[j])
    series("noslip", ns, near_reference, "Fig. 5: heading tracking, no slip (modulo 360 deg about theta_d)",
           "theta (deg)", "fig05_theta_noslip.png", ref=lambda j: np.degrees(batch.thetad[j]))
    trajectory("noslip", ns, "Fig. 6: circle, no slip", "fig06_trajectory_noslip.png")
    series("noslip", ns, lambda j: pos[j], "Fig. 7: position error, no slip (log scale, floor 1e-9 m)", "|p_d - p| (m)",
           "fig07_error_noslip.png", transform=lambda y: np.maximum(y, 1e-9), log=True)
    plt.close("all")
    un = ("uncompensated",)
    series("slip", un, lambda j: batch.x[j], "Fig. 8: X tracking, slip, no compensation", "X (m)",
           "fig08_x_slip.png", ref=lambda j: batch.xd[j])
    series("slip", un, lambda j: batch.y[j], "Fig. 9: Y tracking, slip, no compensation", "Y (m)",
           "fig09_y_slip.png", ref=lambda j: batch.yd[j])
    series("slip", un, near_reference, "Fig. 10: heading tracking, slip, no compensation (modulo 360 deg)",
           "theta (deg)", "fig10_theta_slip.png", ref=lambda j: np.degrees(batch.thetad[j]))
    trajectory("slip", un, "Fig. 11: circle, slip, no compensation", "fig11_trajectory_slip.png")
    fig, ax = plt.subplots(figsize=(7, 3.6))
    j = ix["slip/uncompensated"]
    ax.plot(t, batch.xd[j] - batch.x[j], color="C0", lw=1.2, label="X_d - X")
    ax.plot(t, batch.yd[j] - batch.y[j], color="C1", lw=1.2, ls="--", label="Y_d - Y")
    ax.set_ylim(-0.2, 0.2)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("error (m)")
    ax.set_title("Fig. 12: position errors, slip, no compensation (y clipped to +-0.2 m)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    save(fig, "fig12_error_slip.png")
    series("slip", un, lambda j: head[j], "Fig. 13: heading error, slip, no compensation", "theta_d - theta (deg)",
           "fig13_heading_error_slip.png")
    cmp_ = ("uncompensated", "compensated", "exact", "kanayama")
    trajectory("slip", cmp_, "Fig. 14: with vs without compensation", "fig14_trajectory_compare.png")
    series("slip", cmp_ + ("paper_fixed",), lambda j: pos[j], "Fig. 15: position error with vs without compensation",
           "|p_d - p| (m, log, floor 1e-9)", "fig15_error_compare.png", transform=lambda y: np.maximum(y, 1e-9),
           log=True)
    # Beyond the paper: the same no-slip and slip runs on the default vehicle (2.5 m/s, 100 Hz).
    vix = {n: j for j, n in enumerate(veh_names)}
    vpos = position_error(veh_batch)
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6))
    for ax, case, runs in ((axes[0], "noslip", ns), (axes[1], "slip", cmp_)):
        for r in runs:
            c, ls, lab = style[r]
            ax.semilogy(veh_batch.t, np.maximum(vpos[vix[f"{case}/{r}"]], 1e-9), color=c, ls=ls, lw=1.2, label=lab)
        ax.set_xlabel("t (s)")
        ax.set_ylabel("|p_d - p| (m)")
        ax.set_title(f"vehicle defaults, {case.replace('noslip', 'no slip')}")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    save(fig, "fig16_vehicle_defaults.png")
    return written


def online_figures(outdir, res, paths, cases):
    """The online estimate against the truth, and the tracking error of the five controllers on both paths.

    ``res`` maps a target scenario name or ``(path, case)`` to ``(batch, index, metrics)``; ``paths``
    and ``cases`` are `verify.paper.online_estimation`'s ``PATHS`` and ``CASES``.
    """
    plt = _pyplot()
    figdir = outdir / "figures"
    figdir.mkdir(parents=True, exist_ok=True)
    fig, axes = plt.subplots(2, 2, figsize=(11, 6.5))
    panels = [("online_circle_sigma5deg", "sigma", "circle, 5° slip"),
              ("online_figure_eight_sinusoid", "sigma", "figure-eight, σ = 0.1 sin 0.3t"),
              ("online_circle_sigma_step", "sigma", "σ step 0 → 0.14 at 5 s"),
              ("online_circle_longitudinal", "i", "i_L = 0.1, i_R = 0.05, σ = 0.05")]
    for ax, (name, what, title) in zip(axes.flat, panels):
        b, j, _ = res[name]
        if what == "sigma":
            ax.plot(b.t, b.sigma[j], "k-", lw=1.2, label="true σ")
            ax.plot(b.t, b.sigma_est[j], "C1--", lw=1.2, label="online σ̂")
            ax.set_ylabel("σ (tan of the slip angle)")
        else:
            for sig, est, c, lab in (("i_L", "i_L_est", "C0", "L"), ("i_R", "i_R_est", "C3", "R")):
                ax.plot(b.t, getattr(b, sig)[j], c + "-", lw=1.2, label=f"true i_{lab}")
                ax.plot(b.t, getattr(b, est)[j], c + "--", lw=1.2, label=f"online î_{lab}")
            ax.plot(b.t, b.sigma_est[j], "C1:", lw=1.2, label="online σ̂")
            ax.set_ylabel("slip ratio")
        ax.set_title(title)
        ax.set_xlabel("t (s)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    save_png(fig, figdir / "online_estimate.png")

    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    for ax, path, title in zip(axes, paths, ("paper's circle, 5° slip", "figure-eight, σ = 0.1 sin 0.3t")):
        for k, (case, (label, _)) in enumerate(cases.items()):
            b, j, _ = res[(path, case)]
            ax.semilogy(b.t, np.maximum(position_error(b)[j], 1e-7), color=f"C{k}", lw=1.0,
                        label=label.replace("`", ""))
        ax.set_title(title)
        ax.set_xlabel("t (s)")
        ax.set_ylabel("position error (m)")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)
    fig.tight_layout()
    save_png(fig, figdir / "online_error.png")
