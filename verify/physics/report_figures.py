"""The physics report's figures (PNG, written without a timestamp so they regenerate byte-identically).

``runs`` is the plan's {(case, gains, variant): `verify.campaign.plan.Recorded`} (``verify/physics/report.toml``)."""

import numpy as np

from common.files import save_png

from . import checks
from .report_runs import off_path, steady


def figures(outdir, plan, runs, creep):
    """Write offpath.png, standing_start.png, online_sigma.png and creep.png into ``outdir``; their names."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = []
    start = plan.group("start-up aids").cases[0]
    shipped = {}
    for (case, gains, variant), rec in runs.items():
        if gains == "shipped":
            shipped.setdefault(case, {})[variant] = rec
    tabled = (*plan.group("closed loop").variants, *plan.group("online estimate").variants)
    panels = [c for c in plan.group("closed loop").cases if c != start]
    fig, axes = plt.subplots(len(panels), 1, figsize=(8, 2.2 * len(panels)), sharex=True)
    for ax, case in zip(axes, panels):
        case_runs = {k: shipped[case][k].result for k in tabled if k in shipped[case]}
        for label, style in (("uncompensated", "C0-"), ("identified", "C1--"), ("known", "C2-"),
                             ("online", "C3-"), ("kinematic prediction", "k:")):
            if label not in case_runs:
                continue
            r = case_runs[label]
            ax.plot(r.t, 1e3 * off_path(r), style, lw=1, label=label)
        ax.set_ylabel("off-path (mm)")
        ax.set_title(case.replace("_", " "), fontsize=9)
        ax.axvspan(r.t[-1] * 2 / 3, r.t[-1], color="0.92")
        lim = max(5.0, 1.3e3 * max(np.max(np.abs(off_path(r)[steady(r)])) for r in case_runs.values()))
        ax.set_ylim(-lim, lim)
    axes[0].legend(fontsize=7, ncol=5, loc="upper right")
    axes[-1].set_xlabel("t (s)  (shaded: steady state, last third)")
    fig.tight_layout()
    save_png(fig, outdir / "offpath.png")
    names.append("offpath.png")

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.6))
    starts = [(label, style, runs[(start, "shipped", label)]) for label, style in
              (("uncompensated", "C0-"), ("identified", "C1--"), ("known", "C2-"))]
    starts += [(f"with aids ({which} gains)", style, runs[(start, which, "aids")])
               for which, style in (("shipped", "C3-"), ("previous", "C4--"))]
    starts.append(("with aids, no turn limit", "C5-.", runs[(start, "shipped", "no turn limit")]))
    for label, style, (r, log) in starts:
        a1.plot(r.t, off_path(r), style, lw=1, label=label)
        surface = r.wheel_radius[0] * np.abs(log["wheel_actual"]).max(axis=1)
        a2.plot(r.t, surface, style, lw=1, label=f"{label}: fastest wheel")
    a2.plot(r.t, np.abs(runs[(start, "shipped", "uncompensated")].log["body"][:, 0]), "k:", lw=1, label="uncompensated: body speed")
    a1.set(xlabel="t (s)", ylabel="off-path (m, linear within 0.05 m)", title="standing start, 15 deg, friction 0.4",
           xlim=(0, 10))
    a1.set_yscale("symlog", linthresh=0.05)  # metres of slide beside a 0.13 m start
    ticks = [-10, -1, -0.1, 0, 0.1, 1, 10]
    a1.set_yticks(ticks, [f"{t:g}" for t in ticks])
    a2.set(xlabel="t (s)", ylabel="speed (m/s)", title="wheel surface speed vs body speed", xlim=(0, 10))
    a1.legend(fontsize=7)
    a2.legend(fontsize=7)
    fig.tight_layout()
    save_png(fig, outdir / "standing_start.png")
    names.append("standing_start.png")

    fig, axes = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    for ax, case in zip(axes, ("contour_10deg", "circle5m_slope10deg")):
        r = runs[(case, "shipped", "online")].result
        ax.plot(r.t, r.sigma[0], "0.6", lw=0.6, label="measured over each period (plant)")
        ax.plot(r.t, r.sigma_est[0], "C3-", lw=1.2, label="online estimate (generated C)")
        ax.set(ylabel="sigma (-)", title=f"{case.replace('_', ' ')}, online estimate, shipped gains")
        ax.set_ylim(-0.6, 0.6)
    axes[0].legend(fontsize=7, loc="upper right")
    axes[-1].set_xlabel("t (s)")
    fig.tight_layout()
    save_png(fig, outdir / "online_sigma.png")
    names.append("online_sigma.png")

    fig, ax = plt.subplots(figsize=(5, 3.4))
    v = np.array(checks.CREEP_SPEEDS)
    ax.plot(v, creep, "o-", label="MuJoCo plant (1 ms)")
    ax.plot(v, creep[1] * 1.0 / v, "k:", label="creep speed constant (sigma ~ 1/v)")
    ax.set(xlabel="speed along the contour line (m/s)", ylabel="sigma (-)",
           title=f"lateral creep on {checks.CREEP_SLOPE:g} deg")
    ax.legend(fontsize=8)
    fig.tight_layout()
    save_png(fig, outdir / "creep.png")
    names.append("creep.png")
    return names
