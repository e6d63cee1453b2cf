"""Online slip estimation on the default vehicle: what it buys, measured against the known-slip cases.

``python -m verify.paper.online_estimation [--outdir DIR]`` (also run by ``python -m verify.paper``)
simulates, on the default vehicle (100 Hz, 2.5 m/s wheels; the shipped gains and, for the online
runs, the shipped estimator settings of tuning/gains.json, i.e. ASMC_TUNED_GAINS and
ASMC_TUNED_ESTIMATOR_PARAMS of the generated C), the paper's circle with a constant 5 deg slip and the figure-eight
with sigma = 0.1 sin(0.3 t), each with five controllers: no compensation (Eq. 18 law), the
printed compensation (Eq. 25/26) told the true sigma, `exact` told the true sigma, `exact` told
a sigma 30 % low, and `exact` fed by the online estimator (`derivations.slip_estimator`, starting
from sigma = 0). Then every shipped ``online_*`` scenario beside its target. Writes
``online_estimation.md`` and ``figures/online_*.png``. Steady state = the last two thirds.
"""
import argparse
import io
import sys
from pathlib import Path

import numpy as np

from codegen.gains_header import load_gains_file
from common.cli import run
from common.errors import UserError
from common.files import write_atomic
from verify.sim.metrics import batch_metrics
from verify.sim.scenario import SCENARIO_DIR, load_scenario
from verify.sim.simulate import simulate

OUTDIR = Path(__file__).resolve().parent / "generated"

CASES = {
    "uncompensated": ("no compensation (Eq. 18 law)", {"controller": {"variant": "paper_noslip"},
                                                        "estimate": {"mode": "none"}}),
    "printed": ("printed compensation (Eq. 25/26), true σ", {"controller": {"variant": "paper"},
                                                             "estimate": {"mode": "exact"}}),
    "exact_true": ("`exact`, true σ", {"estimate": {"mode": "exact"}}),
    "exact_low": ("`exact`, σ̂ 30 % low", {"estimate": {"mode": "scaled", "scale": 0.7}}),
    "exact_online": ("`exact`, online estimate", {}),
}
PATHS = {"circle": "online_circle_sigma5deg", "figure_eight": "online_figure_eight_sinusoid"}

TARGETS = [
    # (scenario, what, limit text, how measured, limit)
    ("online_circle_sigma5deg", "constant unknown 5° slip, circle", "≤ 2 mm (stretch 1 mm)", "ss_peak", 0.002),
    ("online_figure_eight_sinusoid", "figure-eight, σ = 0.1 sin 0.3t", "≤ 5 mm", "ss_peak", 0.005),
    ("online_circle_sigma5deg_noisy", "circle 5°, 2 mm / 0.2° pose noise", "≤ 4 mm", "ss_peak", 0.004),
    ("online_circle_sigma_step", "σ step 0 → 0.14 at 5 s", "under 5 mm within 5 s", "recover", 5.0),
    ("online_circle_longitudinal", "i_L = 0.1, i_R = 0.05, σ = 0.05", "≤ 3 mm", "ss_peak", 0.003),
    ("online_slope_circle_skid", "slope-like σ(heading), 5 m circle, track 2 m vs 1 m", "≤ 5 mm", "ss_peak", 0.005),
    ("online_circle_noslip", "no slip: what the estimator adds", "≤ 1 mm", "added", 0.001),
    ("online_circle_outlier", "one 0.5 m pose outlier at 15 s", "no divergence; under 5 mm within 2 s",
     "recover", 2.0),
]


def _log(msg):
    print(msg, file=sys.stderr, flush=True)


def _error(batch, j):
    return np.hypot(batch.x[j] - batch.xd[j], batch.y[j] - batch.yd[j])


def _recovery(t, e, t0, tol=0.005):
    """Seconds after t0 until the error stays below tol (inf if it ends above)."""
    after = t >= t0
    bad = np.flatnonzero(after & ~(e < tol))
    if bad.size == 0:
        return 0.0
    if bad[-1] == len(t) - 1:
        return float("inf")
    return float(t[bad[-1] + 1] - t0)


def shipped(scenario):
    """``scenario`` with the shipped gains and (online runs) the shipped estimator settings."""
    gains_file, _ = load_gains_file()
    change = {"controller": {"gains": gains_file.gains}}
    if scenario.estimate.mode == "online":
        change["estimate"] = {"online": gains_file.estimator_params()}
    return scenario.with_(**change)


def comparison_runs():
    """{(path, case): Scenario} of the five controllers on both paths."""
    out = {}
    for path, name in PATHS.items():
        base = load_scenario(SCENARIO_DIR / f"{name}.toml")
        for case, (_, change) in CASES.items():
            out[(path, case)] = shipped(base.with_(name=f"{path}/{case}", **change))
    return out


def target_runs():
    """{scenario name: Scenario} of every target, plus the known-slip baselines the table quotes."""
    out = {}
    for name, *_ in TARGETS:
        s = shipped(load_scenario(SCENARIO_DIR / f"{name}.toml"))
        out[name] = s
        out[name + "/exact"] = s.with_(name=name + "/exact", estimate={"mode": "exact"})
    return out


def _fmt_mm(x):
    return "∞" if not np.isfinite(x) else f"{1000 * x:.2f} mm"


def generate(outdir=OUTDIR):
    """Simulate everything and write ``online_estimation.md`` and the figures; returns the table rows."""
    outdir = Path(outdir)
    comp = comparison_runs()
    targets = target_runs()
    scenarios = list(comp.values()) + list(targets.values())
    _log(f"[online] simulating {len(scenarios)} runs ...")
    results = simulate(scenarios, progress=lambda f: _log(f"[online] {100 * f:3.0f} %"))
    res = {}
    for key, (batch, j) in zip(list(comp) + list(targets), results):
        res[key] = (batch, j, batch_metrics(batch))

    lines = ["# Online slip estimation on the default vehicle\n",
             "Generated by `python -m verify.paper.online_estimation` (also `python -m verify.paper`); do not "
             "edit. Default vehicle (0.3 m wheels, 1 m track, 2.5 m/s wheel surface-speed limit), 100 Hz, the "
             "gains of `tuning/gains.json`, RK4 with 10 substeps; the online estimator "
             "(`derivations/slip_estimator.py`, parameters `DEFAULT_ESTIMATOR`) starts from σ̂ = 0, î = 0. "
             "Steady state = the last two thirds of the run; errors are position errors |p_d − p|.\n",
             "## Five controllers on the paper's circle (5° slip) and the figure-eight (σ = 0.1 sin 0.3t)\n",
             "| controller | circle: steady peak | circle: steady RMS | figure-eight: steady peak | "
             "figure-eight: steady RMS |", "|---|---|---|---|---|"]
    for case, (label, _) in CASES.items():
        mc = res[("circle", case)][2]
        mf = res[("figure_eight", case)][2]
        bc, jc = res[("circle", case)][:2]
        bf, jf = res[("figure_eight", case)][:2]
        lines.append(f"| {label} | {_fmt_mm(mc['ss_peak'][jc])} | {_fmt_mm(mc['ss_rms'][jc])} | "
                     f"{_fmt_mm(mf['ss_peak'][jf])} | {_fmt_mm(mf['ss_rms'][jf])} |")
    lines += ["", "## Targets\n", "| run (scenario file) | target | measured | with the true slip known |",
              "|---|---|---|---|"]
    rows = []
    for name, what, limit_text, how, limit in TARGETS:
        b, j, m = res[name]
        bx, jx, mx = res[name + "/exact"]
        s = targets[name]
        if how == "ss_peak":
            value, known = m["ss_peak"][j], mx["ss_peak"][jx]
            shown, shown_known, met = _fmt_mm(value), _fmt_mm(known), value <= limit
        elif how == "added":
            value, known = m["ss_peak"][j], mx["ss_peak"][jx]
            shown = f"{_fmt_mm(value - known)} added ({_fmt_mm(value)} peak)"
            shown_known, met = _fmt_mm(known), value - known <= limit
        else:
            t0 = s.simulation.outlier.time if np.isfinite(s.simulation.outlier.time) else \
                s.slip["sigma"].params["time"]
            value = _recovery(b.t, _error(b, j), t0)
            known = _recovery(bx.t, _error(bx, jx), t0)
            peak = float(np.max(_error(b, j)[b.t >= t0]))
            shown = f"{value:.2f} s (peak after {_fmt_mm(peak)}; σ̂ at end {b.sigma_est[j][-1]:.4f})"
            shown_known, met = f"{known:.2f} s", value <= limit
        rows.append({"scenario": name, "measured": float(value), "met": bool(met)})
        lines.append(f"| {what} (`{name}`) | {limit_text} | {shown} {'(met)' if met else '(**missed**)'} | "
                     f"{shown_known} |")
    lines += ["", "Estimates at the end of each run (truth in brackets):\n",
              "| run | σ̂ | î_L | î_R |", "|---|---|---|---|"]
    for name, *_ in TARGETS:
        b, j, _ = res[name]
        lines.append(f"| `{name}` | {b.sigma_est[j][-1]:.5f} ({b.sigma[j][-1]:.5f}) | "
                     f"{b.i_L_est[j][-1]:.4f} ({b.i_L[j][-1]:.4f}) | {b.i_R_est[j][-1]:.4f} ({b.i_R[j][-1]:.4f}) |")
    lines += ["", "On the slope run the true σ and i are those of the plant's slip model; with the effective track "
              "2 m while the estimator assumes 1 m, î_L and î_R absorb the track mismatch on this constant-curvature "
              "path (they are not the plant's i), which is why the online run beats `exact` told the true σ with "
              "the geometric track.\n",
              "![estimate against truth](figures/online_estimate.png)\n",
              "![tracking error of the five controllers](figures/online_error.png)\n"]
    write_atomic(outdir / "online_estimation.md", "\n".join(lines) + "\n")
    _figures(outdir, res)
    _log(f"[online] wrote {outdir / 'online_estimation.md'}")
    return rows


def _figures(outdir, res):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figdir = outdir / "figures"
    figdir.mkdir(parents=True, exist_ok=True)

    def save(fig, name):
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=80, metadata={"Software": None})
        plt.close(fig)
        write_atomic(figdir / name, buf.getvalue())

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
    save(fig, "online_estimate.png")

    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    for ax, path, title in zip(axes, PATHS, ("paper's circle, 5° slip", "figure-eight, σ = 0.1 sin 0.3t")):
        for k, (case, (label, _)) in enumerate(CASES.items()):
            b, j, _ = res[(path, case)]
            ax.semilogy(b.t, np.maximum(_error(b, j), 1e-7), color=f"C{k}", lw=1.0, label=label.replace("`", ""))
        ax.set_title(title)
        ax.set_xlabel("t (s)")
        ax.set_ylabel("position error (m)")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)
    fig.tight_layout()
    save(fig, "online_error.png")


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m verify.paper.online_estimation",
                                     description=__doc__.splitlines()[0])
    parser.add_argument("--outdir", default=str(OUTDIR), help="where to write (default verify/paper/generated)")
    args = parser.parse_args(argv)
    try:
        rows = generate(Path(args.outdir))
    except OSError as err:
        raise UserError(f"{args.outdir}: cannot write: {err.strerror or err}") from None
    met = sum(r["met"] for r in rows)
    print(f"online estimation: {met}/{len(rows)} targets met; see {Path(args.outdir) / 'online_estimation.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(run(main))
