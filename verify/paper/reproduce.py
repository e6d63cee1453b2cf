"""Reproduce the paper's circle results (Figs. 3-15): ``python -m verify.paper.reproduce``.

Writes ``verify/paper/generated/reproduction.md`` and ``verify/paper/generated/figures/*.png``. Every
number in the report comes from simulations in the same run; only the paper's own claims
(`PAPER_CLAIMS`) are typed in. The paper gives neither gains nor slip, so both are searched
here (`fit_gains`, `fit_kanayama`, `fit_slip`), on documented grids with a stated rule.
Progress goes to stderr.
"""
import argparse
import io
import itertools
import math
import sys
import time
from pathlib import Path

import numpy as np
import sympy as sp

from common.cli import run
from common.errors import UserError
from common.files import write_atomic
from derivations.error_dynamics import tracking_error
from derivations.gains import Gains, load_gains
from derivations.symbols import X_d, X_p, Y_d, Y_p, theta_d, theta_p
from derivations.symbols import sigma as s_sym
from tuning.gains_file import SHIPPED_GAINS
from tuning.physical_limit import scenario_minimum_time
from verify.paper import online_estimation
from verify.sim.kanayama import KanayamaGains
from verify.sim.metrics import METRICS, batch_metrics, heading_error, position_error
from verify.sim.scenario import SCENARIO_DIR, load_scenario
from verify.sim.simulate import simulate_batch
from verify.sim.slip_profiles import Profile

ROOT = Path(__file__).resolve().parents[2]
OUTDIR = ROOT / "verify" / "paper" / "generated"

PAPER_CLAIMS = {
    # metric: (paper value, where the paper says it)
    "pos_err_0.6": (0.002, "no slip: position error 0.002 m within 0.6 s (Sec. 4.1, Fig. 7)"),
    "head_err_0.6": (1.5, "no slip: heading error 1.5 deg within 0.6 s (Sec. 4.1, Fig. 5)"),
    "head_err_1.0": (0.05, "no slip: heading error 0.05 deg within 1 s (Sec. 4.1, Fig. 5)"),
    "settle_2mm": (0.6, "no slip: within 0.002 m from 0.6 s on (Sec. 4.1, Figs. 3, 4, 7)"),
    "uncompensated": (0.065, "slip, no compensation: periodic error amplitude 0.065 m (Fig. 12)"),
    "compensated": (0.03, "slip, with compensation (Eq. 26): error about 0.03 m (Fig. 15)"),
}
NOSLIP_CLAIMS = ("pos_err_0.6", "head_err_0.6", "head_err_1.0", "settle_2mm")

# The search grids (documented in the report). xi1 = xi2 and k1 = k2: the paper treats both
# surfaces alike and its claims cannot separate them.
GAIN_GRID = {"xi": (0.1, 0.3, 1.0, 3.0), "k": (1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0),
             "c": (2.0, 3.0, 4.0, 6.0, 8.0, 10.0),
             "alpha": (1.1, 2.0), "beta": (0.1, 0.5, 0.9)}
KANAYAMA_GRID = {"kx": (2.0, 5.0, 10.0, 20.0, 50.0), "ky": (10.0, 25.0, 64.0, 100.0, 400.0), "zeta": (0.5, 1.0, 2.0)}
SIGMA_GRID = tuple(round(0.01 * i, 2) for i in range(1, 61))
FIT_DURATION = 3.0      # s: the no-slip claims are at 0.6 s and 1 s; settling is capped at this
SLIP_FIT_DURATION = 10.0  # s: steady window = last two thirds
CHECK_RATE = 5000.0     # Hz: re-run of the best candidates, to reject rate-dependent (chaotic) fits
ADMISSIBLE_DEV = 0.1    # max |ln(metric at 1 kHz / metric at 5 kHz)| of an admissible candidate
N_CHECK = 20


def _log(msg):
    print(msg, file=sys.stderr, flush=True)


def base_scenarios():
    """The shipped paper scenarios (trajectory, start, rate, vehicle); gains and slip are set here."""
    names = ("paper_noslip_circle", "paper_slip_uncompensated", "paper_slip_compensated", "paper_slip_exact")
    return {n: load_scenario(SCENARIO_DIR / f"{n}.toml") for n in names}


def _capped(m, k):
    """A metric for scoring: a run not settled within the fit window counts as settling at its end."""
    return np.minimum(m[k], FIT_DURATION) if k == "settle_2mm" else m[k]


def claim_score(m, keys=NOSLIP_CLAIMS):
    """Sum of squared log ratios ours/paper over the no-slip claims (inf if not finite)."""
    s = sum(np.log(np.maximum(_capped(m, k), 1e-12) / PAPER_CLAIMS[k][0]) ** 2 for k in keys)
    return np.where(np.isfinite(s), s, np.inf)


def _grid_gains():
    rows = itertools.product(GAIN_GRID["xi"], GAIN_GRID["k"], GAIN_GRID["c"], GAIN_GRID["alpha"], GAIN_GRID["beta"])
    return np.array([[xi, xi, k, k, a, b, c] for xi, k, c, a, b in rows])


def _admissible(scenario, gains, m, order, keys=NOSLIP_CLAIMS):
    """Re-run the best candidates at `CHECK_RATE`; keep those whose claim metrics agree."""
    fine = scenario.with_(controller={"rate_hz": CHECK_RATE}, simulation={"substeps": 2})
    m5 = batch_metrics(simulate_batch([fine] * len(order), gains=gains[order]))
    dev = np.max([np.abs(np.log(np.maximum(_capped(m, k)[order], 1e-12) / np.maximum(_capped(m5, k), 1e-12)))
                  for k in keys], axis=0)
    return np.where(np.isfinite(dev), dev, np.inf)


def fit_gains(scenario, label):
    """Grid search of the SMC gains against the paper's no-slip claims.

    Returns
    -------
    dict
        ``gains`` (Gains), ``metrics`` of the chosen run, ``per_c`` best admissible per c,
        ``n`` grid size, ``checked``/``admissible`` counts.
    """
    gains = _grid_gains()
    short = scenario.with_(duration=FIT_DURATION)
    _log(f"[reproduce] {label}: {len(gains)} gain sets at {short.controller.rate_hz:g} Hz")
    m = batch_metrics(simulate_batch([short] * len(gains), gains=gains))
    score = claim_score(m)
    if math.isinf(short.vehicle.wheel_speed_limit):
        order = np.argsort(score, kind="stable")
        per_c_order = [np.argsort(np.where(gains[:, 6] == c, score, np.inf), kind="stable")[:3] for c in GAIN_GRID["c"]]
        fastest = np.argmin(np.where(np.isfinite(m["pos_err_0.6"]), m["pos_err_0.6"], np.inf))
        order = np.unique(np.concatenate([order[:N_CHECK], [fastest]] + per_c_order))
        dev = _admissible(short, gains, m, order)
        ok = np.full(len(gains), False)
        ok[order[dev <= ADMISSIBLE_DEV]] = True
        deviation = np.full(len(gains), np.nan)
        deviation[order] = dev
        checked = len(order)
    else:  # the 100 Hz vehicle case is the real controller, not a continuous-time proxy
        ok = (m["singular_steps"] == 0) & np.isfinite(score)
        deviation = np.full(len(gains), np.nan)
        checked = len(gains)
    masked = np.where(ok, score, np.inf)
    best = int(np.argmin(masked))
    per_c = []
    for c in GAIN_GRID["c"]:
        sel = np.where(gains[:, 6] == c, masked, np.inf)
        j = int(np.argmin(sel))
        per_c.append((c, j if np.isfinite(sel[j]) else None))
    return {"gains": Gains(*gains[best]), "metrics": {k: v[best] for k, v in m.items()}, "all": m,
            "score": score, "per_c": per_c, "grid": gains, "n": len(gains), "checked": checked,
            "admissible": int(ok.sum()), "best_score": float(masked[best]), "deviation": deviation, "ok": ok}


def fit_kanayama(scenario):
    """Grid search of Kanayama's gains (K_theta = 2 zeta sqrt(K_y)) against the same claims."""
    rows = list(itertools.product(*KANAYAMA_GRID.values()))
    short = scenario.with_(duration=FIT_DURATION, controller={"variant": "kanayama"})
    runs = [short.with_(controller={"kanayama": KanayamaGains(kx, ky, 2 * z * math.sqrt(ky))}) for kx, ky, z in rows]
    m = batch_metrics(simulate_batch(runs))
    score = np.where(m["singular_steps"] == 0, claim_score(m), np.inf)
    best = int(np.argmin(score))
    return runs[best].controller.kanayama, len(rows)


def amplitude(m):
    """The paper's "periodic error amplitude": steady-state peak of the X error (Fig. 12)."""
    return m["ss_peak_x"]


def fit_slip(scenario, gains):
    """The constant lateral slip sigma at which the uncompensated law shows the paper's 0.065 m."""
    short = scenario.with_(duration=SLIP_FIT_DURATION, controller={"gains": gains})
    runs = [short.with_(slip={"sigma": Profile("constant", {"value": s})}) for s in SIGMA_GRID]
    _log(f"[reproduce] slip: {len(runs)} sigma values, uncompensated law")
    amp = amplitude(batch_metrics(simulate_batch(runs)))
    target = PAPER_CLAIMS["uncompensated"][0]
    err = np.where(np.isfinite(amp), np.abs(np.log(np.maximum(amp, 1e-12) / target)), np.inf)
    best = int(np.argmin(err))
    return SIGMA_GRID[best], amp


def bases_start():
    """Start pose and reference at t = 0 of the paper's circle."""
    s = load_scenario(SCENARIO_DIR / "paper_slip_compensated.toml")
    return s.initial_pose, s.trajectory.reference(np.array(0.0))


def start_error(start, sigma):
    """X_e at t = 0 in the slip frame of Eq. 20 (from derivations.error_dynamics, not retyped)."""

    f = sp.lambdify((X_p, Y_p, theta_p, X_d, Y_d, theta_d, s_sym), tracking_error(s_sym)[0], "math")
    (x, y, th), ref = start
    return float(f(x, y, th, ref[0], ref[1], ref[2], sigma))


def paper_runs(bases, gains, kan, sigma, rate=None, limit=None):
    """The eight runs of the comparison: no slip (paper law, exact, Kanayama) and slip
    (uncompensated, compensated Eq. 26, paper_fixed, exact, Kanayama)."""
    slip = {"sigma": Profile("constant", {"value": sigma})}
    runs = {}
    ns = bases["paper_noslip_circle"]
    runs["noslip/paper"] = ns
    runs["noslip/exact"] = ns.with_(controller={"variant": "exact"})
    runs["noslip/kanayama"] = ns.with_(controller={"variant": "kanayama"})
    runs["slip/uncompensated"] = bases["paper_slip_uncompensated"]
    runs["slip/compensated"] = bases["paper_slip_compensated"]
    runs["slip/paper_fixed"] = bases["paper_slip_compensated"].with_(controller={"variant": "paper_fixed"})
    runs["slip/exact"] = bases["paper_slip_exact"]
    runs["slip/kanayama"] = bases["paper_slip_uncompensated"].with_(controller={"variant": "kanayama"})
    out = {}
    for name, s in runs.items():
        s = s.with_(controller={"gains": gains, "kanayama": kan})
        if name.startswith("slip/"):
            s = s.with_(slip=slip)
        if rate is not None:  # the vehicle cases: the contract's 10 RK4 substeps per period
            s = s.with_(controller={"rate_hz": rate}, simulation={"substeps": 10})
        if limit is not None:
            s = s.with_(vehicle={"wheel_speed_limit": limit})
        out[name] = s
    return out


def run_named(runs, label):
    t0 = time.perf_counter()
    names = list(runs)
    batch = simulate_batch([runs[n] for n in names],
                           progress=lambda f: _log(f"[reproduce] {label}: {100 * f:3.0f} %"))
    _log(f"[reproduce] {label}: {len(names)} runs in {time.perf_counter() - t0:.1f} s")
    m = batch_metrics(batch)
    return batch, {n: {k: float(v[j]) for k, v in m.items()} for j, n in enumerate(names)}, names


def fmt(x, unit=""):
    """Three significant digits, fixed format for the report (deterministic)."""
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "n/a"
    if math.isinf(x):
        return "never"
    if x == 0:
        return "0"
    return f"{x:.3g}{unit}"


def _gains_text(g):
    return ", ".join(f"{k} = {v:g}" for k, v in g.as_dict().items())


# --------------------------------------------------------------------------- figures

def _figures(outdir, batch, names, veh_batch, veh_names):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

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
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=80, metadata={"Software": None})
        plt.close(fig)
        write_atomic(figdir / name, buf.getvalue())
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
           "|p_d - p| (m, log, floor 1e-9)", "fig15_error_compare.png", transform=lambda y: np.maximum(y, 1e-9), log=True)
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


# --------------------------------------------------------------------------- report

def _row(label, paper, values):
    return f"| {label} | {paper} | " + " | ".join(values) + " |"



def _noslip_claim_rows(results):
    """Table rows: each no-slip headline claim of the paper beside our three laws."""
    rows = []
    for key in NOSLIP_CLAIMS:
        unit = {"pos_err_0.6": " m", "settle_2mm": " s"}.get(key, " deg")
        rows.append(_row(PAPER_CLAIMS[key][1], fmt(PAPER_CLAIMS[key][0], unit),
                         [fmt(results[f"noslip/{v}"][key], unit) for v in ("paper", "exact", "kanayama")]))
    return rows

def generate(outdir):
    """Run every simulation of the reproduction and write ``reproduction.md`` and ``figures/``."""
    outdir = Path(outdir)
    t_start = time.perf_counter()
    bases = base_scenarios()
    ns = bases["paper_noslip_circle"]
    fit = fit_gains(ns, "gain search (1 kHz, no speed limit)")
    gains = fit["gains"]
    _log(f"[reproduce] chosen gains: {_gains_text(gains)}")
    kan, n_kan = fit_kanayama(ns)
    sigma, _ = fit_slip(bases["paper_slip_uncompensated"], gains)
    _log(f"[reproduce] chosen sigma = {sigma:g}")
    runs = paper_runs(bases, gains, kan, sigma)
    batch, res, names = run_named(runs, "paper cases (1 kHz, 30 s)")

    veh_ns = ns.with_(controller={"rate_hz": 100.0}, vehicle={"wheel_speed_limit": 2.5}, simulation={"substeps": 10})
    vfit = fit_gains(veh_ns, "gain search (vehicle defaults: 100 Hz, 2.5 m/s)")
    vkan, _ = fit_kanayama(veh_ns)
    veh_runs = paper_runs(bases, vfit["gains"], vkan, sigma, rate=100.0, limit=2.5)
    veh_batch, vres, veh_names = run_named(veh_runs, "vehicle defaults (100 Hz, 30 s)")
    same_gains = paper_runs(bases, gains, kan, sigma, rate=100.0, limit=2.5)
    _, sres, _ = run_named({k: same_gains[k] for k in ("noslip/paper", "noslip/exact", "slip/uncompensated",
                                                      "slip/compensated", "slip/exact")},
                           "paper-fit gains on the vehicle")

    figures = _figures(outdir, batch, names, veh_batch, veh_names)
    conv = substep_check([runs["noslip/paper"], runs["slip/uncompensated"], runs["slip/exact"]])
    md = _report(fit, gains, kan, n_kan, sigma, res, vfit, vres, vkan, sres, batch, figures, conv)
    md += physical_limit_section(veh_ns, vres)
    write_atomic(outdir / "reproduction.md", md)
    online_estimation.generate(outdir)
    _log(f"[reproduce] wrote {outdir / 'reproduction.md'} and {len(figures)} figures "
         f"in {time.perf_counter() - t_start:.0f} s")


def physical_limit_section(scenario, vres):
    """Markdown: the minimum-time intercept on the vehicle beside the settle times the laws reach.

    The fastest any controller can bring the robot onto the paper's reference from the paper's
    start within the wheel limit (`tuning.physical_limit`), with the 2 mm settle time of the
    committed tuned gains (`tuning/gains.json`) and of the vehicle-fitted gains above as ratios.
    """
    _log("[reproduce] minimum-time intercept (CasADi + IPOPT) ...")
    pose = scenario_minimum_time(scenario, "pose").time
    position = scenario_minimum_time(scenario, "position").time
    tuned = load_gains(SHIPPED_GAINS).gains
    run = scenario.with_(controller={"variant": "exact", "reaching": "tanh", "gains": tuned}, duration=5.0)
    tuned_settle = float(batch_metrics(simulate_batch([run]))["settle_2mm"][0])
    rows = [("exact law, committed tuned gains (tuning/gains.json)", tuned_settle)]
    rows += [(f"{v} law, gains fitted above for the vehicle", vres[f"noslip/{v}"]["settle_2mm"])
             for v in ("paper", "exact", "kanayama")]
    L = ["", "## The physical limit of the transient", "",
         f"No controller can bring this vehicle (R_c = {scenario.vehicle.wheel_radius:g} m, b_w = "
         f"{scenario.vehicle.track_width:g} m, wheel surface speed <= {scenario.vehicle.wheel_speed_limit:g} m/s, "
         f"no slip) from the paper's start onto the paper's reference faster than the minimum-time intercept "
         f"(CasADi Opti + IPOPT, multiple shooting, free final time): **{pose:.3f} s** to the exact pose, "
         f"{position:.3f} s to the position alone. The settle times (within 2 mm to stay) of the laws, as a "
         "ratio of the pose limit:", "",
         "| law and gains | settle to 2 mm | / minimum time |", "|---|---|---|"]
    for label, settle in rows:
        ratio = f"{settle / pose:.2f}x" if math.isfinite(settle) else "never"
        L.append(f"| {label} | {fmt(settle, ' s')} | {ratio} |")
    L.append("")
    return "\n".join(L) + "\n"


def substep_check(runs, fine=10):
    """Largest position difference between the shipped substeps and ``fine`` substeps (short runs)."""
    short = [r.with_(duration=FIT_DURATION) for r in runs]
    a = simulate_batch(short)
    b = simulate_batch([r.with_(simulation={"substeps": fine}) for r in short])
    diff = float(np.max(np.hypot(a.x - b.x, a.y - b.y)))
    return {"substeps": runs[0].simulation.substeps, "fine": fine, "diff": diff}


def _report(fit, gains, kan, n_kan, sigma, res, vfit, vres, vkan, sres, batch, figures, conv):
    L = []
    a = L.append
    ns = res["noslip/paper"]
    a("# Reproduction of the paper's circle results (Figs. 3-15)")
    a("")
    a("Generated by `python -m verify.paper.reproduce` (`make reproduce`); do not edit. Every number below")
    a("comes from the simulations of that run; only the paper's own claims are typed in.")
    a("")
    a("## Setting")
    a("")
    a("* Trajectory X_d = sin t, Y_d = cos t (theta_d = -t, v_d = 1 m/s, omega_d = -1 rad/s), start")
    a("  pose (0.5 m, 0.5 m, 45 deg), 30 s; soft-switching reaching law (tanh, Eqs. 19/26).")
    a("* Paper cases: **controller at 1 kHz with zero-order hold, no wheel-speed limit** (a stand-in")
    a(f"  for the paper's continuous-time MATLAB setting); plant by RK4 with {conv['substeps']} substeps per period")
    a(f"  (re-run with {conv['fine']}: the largest position difference over the first {FIT_DURATION:g} s is "
      f"{fmt(conv['diff'], ' m')}).")
    a("* Vehicle-default cases: 100 Hz, wheel surface speed limited to 2.5 m/s per side,")
    a("  R_c = 0.3 m, b_w = 1.0 m (`verify/sim/plant.py`).")
    a("* Slip: the paper gives no value; a constant lateral slip ratio sigma (Eq. 7) is fitted below.")
    a("  No longitudinal slip in the paper cases. \"no compensation\": the Eq. 18 law (variant")
    a("  `paper_noslip`) believing sigma = 0; \"compensated\": Eq. 25/26 as printed (`paper`) with the")
    a("  true sigma; `paper_fixed` and `exact` are the derivation's corrected laws.")
    a("")
    a("## Gains and slip used (the paper gives neither)")
    a("")
    g = GAIN_GRID
    a(f"Gain grid ({fit['n']} sets, xi1 = xi2, k1 = k2): xi in {list(g['xi'])}, k in {list(g['k'])},")
    a(f"c in {list(g['c'])}, alpha in {list(g['alpha'])}, beta in {list(g['beta'])}. Score: sum of squared log")
    a("ratios ours/paper over the four no-slip claims (error at 0.6 s, heading at 0.6 s and 1 s, within")
    a(f"2 mm from 0.6 s on; a run not settled by {FIT_DURATION:g} s counts as {FIT_DURATION:g} s), runs of {FIT_DURATION:g} s with the")
    a("paper's law. A candidate is admissible only if re-running it at")
    a(f"{CHECK_RATE:g} Hz changes none of these metrics by more than {100 * (math.exp(ADMISSIBLE_DEV) - 1):.0f} %:")
    a("large gains otherwise give rate-dependent (chaotic) transients that say nothing about the")
    a(f"continuous-time law. Of {fit['checked']} re-checked candidates, {fit['admissible']} were admissible.")
    a("")
    a(f"**Chosen gains: {_gains_text(gains)}** (score {fmt(fit['best_score'])}; the grid's lowest score,")
    a(f"admissible or not, is {fmt(float(np.min(fit['score'])))}, and the scores stay within "
      f"{fmt(float(np.sort(fit['score'])[min(9, fit['n'] - 1)]))} over the ten best sets).")
    a("")
    a("Best admissible candidate per c (the trade-off the paper's numbers run into):")
    a("")
    a("| c | xi | k | alpha | beta | error at 0.6 s (m) | heading at 0.6 s (deg) | heading at 1 s (deg) "
      "| within 2 mm after (s) |")
    a("|---|---|---|---|---|---|---|---|---|")
    m = fit["all"]
    for c, j in fit["per_c"]:
        if j is None:
            a(f"| {c:g} | - | - | - | - | none admissible | | |")
            continue
        G = fit["grid"][j]
        a(f"| {c:g} | {G[0]:g} | {G[2]:g} | {G[4]:g} | {G[5]:g} | {fmt(m['pos_err_0.6'][j])} | "
          f"{fmt(m['head_err_0.6'][j])} | {fmt(m['head_err_1.0'][j])} | {fmt(m['settle_2mm'][j])} |")
    a("")
    a(f"Kanayama baseline: grid of {n_kan} (K_x in {list(KANAYAMA_GRID['kx'])}, K_y in {list(KANAYAMA_GRID['ky'])},")
    a(f"K_theta = 2 zeta sqrt(K_y), zeta in {list(KANAYAMA_GRID['zeta'])}), same score: "
      f"**K_x = {kan.kx:g}, K_y = {kan.ky:g}, K_theta = {kan.ktheta:.3g}**.")
    a("")
    a(f"Slip: sigma in {SIGMA_GRID[0]:g} ... {SIGMA_GRID[-1]:g} (step 0.01), the value whose uncompensated")
    a(f"steady-state X-error amplitude ({SLIP_FIT_DURATION:g} s runs) is closest to the paper's 0.065 m:")
    a(f"**sigma = {sigma:g}** (slip angle {math.degrees(math.atan(sigma)):.1f} deg). The compensated")
    a("number (0.03 m) is then a prediction, not a fit.")
    a("")
    a("## Headline numbers")
    a("")
    a("Steady state = last two thirds of the 30 s run; amplitude = peak |X_d - X| there (the")
    a("paper's Figs. 12, 15 show the X and Y errors; |Y_d - Y| and |p_d - p| are in the full table).")
    a("")
    a("| claim | paper | ours (paper's law) | exact law | Kanayama (1990) |")
    a("|---|---|---|---|---|")
    for line in _noslip_claim_rows(res):
        a(line)
    un, co = amplitude(res["slip/uncompensated"]), amplitude(res["slip/compensated"])
    ex, ka = amplitude(res["slip/exact"]), amplitude(res["slip/kanayama"])
    a(_row(PAPER_CLAIMS["uncompensated"][1] + " (fitted via sigma)", "0.065 m",
           [fmt(un, " m"), fmt(ex, " m"), fmt(ka, " m")]))
    a(_row(PAPER_CLAIMS["compensated"][1], "0.03 m", [fmt(co, " m"), fmt(ex, " m"), fmt(ka, " m")]))
    a(_row("improvement factor of compensation", "about 2", [fmt(un / co if co > 0 else math.inf),
                                                             fmt(un / ex if ex > 0 else math.inf), "-"]))
    a("")
    a(f"`paper_fixed` (Eq. 25 re-solved from the paper's Eq. 23) on the same slip: amplitude "
      f"{fmt(amplitude(res['slip/paper_fixed']), ' m')}.")
    a("")
    allm = fit["all"]
    j_min = int(np.nanargmin(np.where(np.isfinite(allm["pos_err_0.6"]), allm["pos_err_0.6"], np.inf)))
    a("Reading the table: where ours differs from the paper by more than a factor of about 2, that")
    a("paper number is **not reproduced** with the paper's law on this plant. Over the whole gain grid")
    a(f"(admissible or not) the smallest error at 0.6 s of the paper's law is {fmt(allm['pos_err_0.6'][j_min], ' m')}")
    a(f"({_gains_text(Gains(*fit['grid'][j_min]))}). From the start pose s_1 = X_e = 0 and")
    a(f"s_2 = theta_e + c Y_e = -0.785 + 0.707 c ({fmt(-math.pi / 4 + math.sqrt(0.5) * gains.c)} rad at c = {gains.c:g}). Once on")
    a("s = 0 the lateral error decays at a rate of about c v_d, and the reaching law's exponents (alpha and")
    a("1 + beta, both > 1) make the final approach slower than exponential. The fastest set above is")
    verdict = "admissible" if fit["ok"][j_min] else "not admissible"
    a(f"{verdict}: at {CHECK_RATE:g} Hz its claim metrics change by up to "
      f"{fmt(100 * (math.exp(fit['deviation'][j_min]) - 1))} %"
      + ("." if fit["ok"][j_min] else " (its fast 1 kHz transient is an artefact of the step rate,"))
    if not fit["ok"][j_min]:
        a("not a property of the continuous-time law).")
    a("")
    names = list(res)
    turns = {v: int(round((np.unwrap(batch.theta[names.index(f"noslip/{v}")])[-1]
                           - batch.thetad[names.index(f"noslip/{v}")][-1]) / (2 * math.pi)))
             for v in ("paper", "exact", "kanayama")}
    jp = names.index("noslip/paper")
    dth = np.degrees(np.arctan2(np.sin(batch.theta[jp] - batch.thetad[jp]), np.cos(batch.theta[jp] - batch.thetad[jp])))
    first = batch.t <= 1.0
    k_max = int(np.argmax(np.abs(dth[first])))
    a("In that transient the paper's law first turns the robot *away* from the reference heading: the heading")
    a(f"error grows from 45 deg to {fmt(float(abs(dth[k_max])), ' deg')} at t = {fmt(float(batch.t[k_max]), ' s')} (Fig. 5), because")
    a("s_2 = theta_e + c Y_e can be brought to 0 faster through theta_e than through Y_e.")
    a("")
    a("Extra full turns of the robot during the no-slip transient (Fig. 5 plots heading modulo 360 deg):")
    a(", ".join(f"{v} {n:+d}" for v, n in turns.items()) + ".")
    a("")
    a("The Kanayama baseline, a smooth law without a sliding surface, does reach the paper's")
    a(f"transient numbers here, with a peak wheel speed of {fmt(res['noslip/kanayama']['peak_wheel_speed'], ' m/s')}.")
    co_ok = abs(math.log(co / PAPER_CLAIMS["compensated"][0])) < math.log(1.5) if co > 0 else False
    a(f"With sigma fitted to the uncompensated 0.065 m, the printed compensation (Eq. 25/26) gives "
      f"{fmt(co, ' m')} against the")
    a(f"paper's 0.03 m: {'reproduced' if co_ok else 'not reproduced'} (within a factor 1.5) without further "
      f"fitting; improvement factor {fmt(un / co if co > 0 else math.inf)}.")
    a(f"The `exact` law leaves {fmt(ex, ' m')}. Under slip the heading error")
    a(f"settles near atan(sigma) = {math.degrees(math.atan(sigma)):.1f} deg in every law: the robot must crab to "
      "follow the circle.")
    a("")
    xe0 = start_error(bases_start(), sigma)
    a(f"Start of the slip runs: X_e(0) = {fmt(xe0)} m by Eq. 20 (0 by Eq. 12), so the denominator 1 + c X_e")
    a(f"of omega in `paper_fixed` and `exact` starts at {fmt(1 + gains.c * xe0)}"
      + (": beyond the law's singular set 1 + c X_e = 0 (c > -1/X_e(0) = "
         f"{fmt(-1 / xe0)}). There |X_e| still shrinks, so the loop would have to cross the set; the"
         if 1 + gains.c * xe0 < 0 else "."))
    if 1 + gains.c * xe0 < 0:
        ex_run = res["slip/exact"]
        a("controller refuses such states (zero command, counted as singular steps: "
          f"{int(ex_run['singular_steps'])} of the exact run's) and waits for the reference to pass in front of "
          "the robot. It then re-enters the domain at its edge, where omega is huge (the paper cases have no "
          "speed limit), which is why `exact` and `paper_fixed` do badly in the table above with these gains "
          f"(exact within 2 mm: {fmt(ex_run['settle_2mm'], ' s')}). The printed Eq. 25 divides by 1 + sigma^2 "
          "and is not affected. With c below that bound, or on the vehicle below (c = "
          f"{vfit['gains'].c:g}, wheel limit), the exact law removes the slip error.")
    a("")
    a("## On the default vehicle (100 Hz, 2.5 m/s)")
    a("")
    pk = ns["peak_wheel_speed"]
    a(f"The paper-case run above needs a peak wheel surface speed of {fmt(pk, ' m/s')} (limit 2.5 m/s):")
    t = batch.t
    early = t <= 0.6
    v_peak = float(np.max(np.abs(batch.v[0][early])))
    w_peak = float(np.max(np.abs(batch.w[0][early])))
    a(f"in the first 0.6 s |v| reaches {fmt(v_peak, ' m/s')} and |omega| {fmt(w_peak, ' rad/s')}. For comparison,")
    turn = abs(math.radians(45.0) + 0.6)  # from +45 deg to theta_d(0.6) = -0.6 rad
    a(f"just turning from 45 deg to theta_d(0.6 s) = -34.4 deg ({fmt(turn)} rad) on the spot at the")
    a(f"largest omega the limit allows (2 x 2.5 m/s / b_w = 5 rad/s) takes {fmt(turn / 5.0, ' s')}, and the")
    (x0, y0, _), _ref0 = bases_start()
    dist = math.hypot(math.sin(0.6) - x0, math.cos(0.6) - y0)
    best_vehicle = min(vres[f"noslip/{v}"]["pos_err_0.6"] for v in ("paper", "exact", "kanayama"))
    a(f"{fmt(dist)} m to X_d(0.6), Y_d(0.6) at 2.5 m/s another {fmt(dist / 2.5, ' s')}: a time-optimal manoeuvre")
    a("could in principle make 0.6 s. Of the tracking laws here (which scale both wheels to keep the")
    a(f"commanded curvature), the best on the vehicle is {fmt(best_vehicle, ' m')} at 0.6 s (tables below).")
    a("")
    a("Paper-fit gains, run on the vehicle:")
    a("")
    a("| run | error at 0.6 s | heading at 1 s | within 2 mm after | steady amplitude | saturated steps | singular |")
    a("|---|---|---|---|---|---|---|")
    for name, r in sres.items():
        a(f"| {name} | {fmt(r['pos_err_0.6'], ' m')} | {fmt(r['head_err_1.0'], ' deg')} | "
          f"{fmt(r['settle_2mm'], ' s')} | {fmt(amplitude(r), ' m')} | {int(r['saturated_steps'])} | "
          f"{int(r['singular_steps'])} |")
    a("")
    a("Gains re-fitted for the vehicle (same grid and score at 100 Hz with the limit; admissible =")
    a(f"no singular step): **{_gains_text(vfit['gains'])}**; Kanayama K_x = {vkan.kx:g}, K_y = {vkan.ky:g},")
    a(f"K_theta = {vkan.ktheta:.3g}. What is reachable then:")
    a("")
    a("| claim | paper | ours (paper's law) | exact law | Kanayama (1990) |")
    a("|---|---|---|---|---|")
    for line in _noslip_claim_rows(vres):
        a(line)
    vun, vco = amplitude(vres["slip/uncompensated"]), amplitude(vres["slip/compensated"])
    a(_row("slip, no compensation: amplitude", "0.065 m",
           [fmt(vun, " m"), fmt(amplitude(vres["slip/exact"]), " m"), fmt(amplitude(vres["slip/kanayama"]), " m")]))
    a(_row("slip, compensated: amplitude", "0.03 m",
           [fmt(vco, " m"), fmt(amplitude(vres["slip/exact"]), " m"), fmt(amplitude(vres["slip/kanayama"]), " m")]))
    a("")
    a("## Figures")
    a("")
    for name in figures:
        a(f"![{name}](figures/{name})")
    a("")
    a("## All metrics")
    a("")
    for title, table in (("Paper cases (1 kHz, no limit)", res), ("Vehicle defaults (100 Hz, 2.5 m/s, re-fitted gains)",
                                                                  vres)):
        a(f"### {title}")
        a("")
        keys = list(METRICS)
        a("| run | " + " | ".join(f"{k} ({METRICS[k][0]})" if METRICS[k][0] else k for k in keys) + " |")
        a("|---" * (len(keys) + 1) + "|")
        for name, r in table.items():
            a(f"| {name} | " + " | ".join(fmt(r[k]) for k in keys) + " |")
        a("")
    return "\n".join(L)


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m verify.paper.reproduce", description=__doc__.splitlines()[0])
    parser.add_argument("--outdir", default=str(OUTDIR), help="where to write (default verify/paper/generated)")
    args = parser.parse_args(argv)
    try:
        generate(Path(args.outdir))
    except OSError as err:
        raise UserError(f"{args.outdir}: cannot write: {err.strerror or err}") from None
    return 0


if __name__ == "__main__":
    sys.exit(run(main))
