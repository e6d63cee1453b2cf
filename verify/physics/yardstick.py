"""A yardstick for the field loop: the sloped turns with the slip the plant showed known in advance.

``python -m verify.physics.yardstick [--out DIR]`` runs the field loop's sloped-turn cases
(`verify.physics.field_loop_study`: the 10 deg circle, the 15 deg circle at mu 0.6, the noisy 10 deg
circle with the pose filter off, as the told loop has none, and the 10 deg figure-eight) as an
iterative-learning experiment, with the shipped gains and with k2 halved, and writes ``yardstick.json``,
``yardstick.md`` and ``yardstick.png`` (steady peak against iteration) to ``verify/physics/generated/``.

Each iteration runs the case's field-loop file with ``estimate.mode = "exact"``: the controller is told,
each period, the (sigma, i_L, i_R) of a table indexed by the phase of the periodic reference (t modulo
one lap, 2 pi / |omega|; `Periodic` slip profiles of `verify.sim.slip_profiles`, one knot per `BINS`-th
of a lap) and the effective track b chi with chi held at `CHI`. Iteration 0 is told zero slip. After
each run the slip the plant showed over every period (`verify.physics.closed_loop.measured_slip`, with the
commanded wheel speeds and the believed track b chi: the three body motions of a period from its two wheel
speeds, so a per-period chi would add nothing) is binned by phase, the latest lap through each bin kept,
its first `HARMONICS` harmonics of the lap kept (the learning filter), and the table moves
`LEARNING_GAIN` of the way towards it (`learn`). At a fixed point the controller is told exactly the slip
it meets. ``oracle`` (the sigma of the previous period, low-pass) and ``uncompensated`` (the case's
``*_uncompensated.toml``) are run beside it. The steady state is the last third of 40 s
(`verify.physics.report_runs.steady`); `regions` splits the last iteration's steady window by the
reference's turn radius, and `replay` runs the last table through the kinematic simulator (what the law
leaves where the plant shows exactly the slip it is told). The exact-mode loop has no look-ahead gain
schedule (the field loop's ``asmc_lookahead_gain``): its c is the gain set's.

Examples
--------
>>> GAIN_SETS["k2 x 0.5"], CASES[0]
(0.5, 'circle10')
"""
import argparse
import math
import sys
from pathlib import Path

import numpy as np

from common import cli
from common.errors import UserError
from common.files import json_text, save_png, write_atomic
from verify.sim.simulate import simulate
from verify.sim.slip_profiles import SLIP_CHANNELS, Profile

from .closed_loop import SLIP_CLIP, measured_slip, run
from .field_loop_study import CASE_BY_NAME, scenarios
from .heading_study import lap_time
from .report_runs import SLIDING, off_path, steady

HERE = Path(__file__).resolve().parent
OUT = HERE / "generated"
CASES = ("circle10", "circle15_mu06", "circle10_noisy_unfiltered", "figure_eight10")
"""Field-loop cases (`verify.physics.field_loop_study.CASES`) the yardstick runs."""
GAIN_SETS = {"shipped": 1.0, "k2 x 0.5": 0.5}
"""Gain sets: the factor on the shipped lateral gain k2."""
CHI = 2.0
"""The effective-track scale the controller is told (the model checks' 2 m track; the field loop estimates 1.9-2.4)."""
BINS = 600
"""Knots of the phase table per lap (0.05 s apart on a 31.4 s lap)."""
HARMONICS = 8
"""Harmonics of the lap the learning keeps (8 per 31.4 s: up to 0.25 Hz, below the 0.6 Hz oscillation of the law)."""
LEARNING_GAIN = 0.5
"""Share of the way from the told table to the filtered shown slip per iteration (at 1 the iteration diverges)."""
ITERATIONS = 10
"""Runs of the learning per case and gain set (iteration 0: zero slip told)."""
RADII = (2.0, 10.0)
"""m: turn radii that split the steady window into tight turns, between, and near a curvature reversal."""
REGIONS = ("tight", "between", "reversal")


def gains_of(scale):
    """The shipped gains with k2 times ``scale``."""
    from .report_runs import shipped_gains

    g = shipped_gains()
    return g if scale == 1.0 else g.replaced(k2=g.k2 * scale)


def shown_slip(result, chi=CHI):
    """(sigma, i_L, i_R) the plant showed over each period of a run, shape (n_t, 3), NaN where not measured.

    Row k is period k (from tick k to k + 1: the command held over it), clipped to +-`SLIP_CLIP` as the
    loop clips what it measures; the last row is NaN.
    """
    s = result.scenarios[0]
    R, track = s.vehicle.wheel_radius, s.vehicle.track_width * chi
    x, y, th, wl, wr = (getattr(result, name)[0].tolist() for name in ("x", "y", "theta", "wl", "wr"))
    period = float(result.t[1] - result.t[0])
    out = np.full((len(x), 3), np.nan)
    for k in range(len(x) - 1):
        m = measured_slip((x[k], y[k], th[k]), (x[k + 1], y[k + 1], th[k + 1]), period, wl[k], wr[k], R, track)
        out[k] = [math.nan if v is None else min(max(v, -SLIP_CLIP), SLIP_CLIP) for v in m]
    return out


def phase_bins(t, lap, bins=BINS):
    """(knot, lap index) of times ``t``: knot j sits at phase j / bins and gathers phases within half a bin.

    Examples
    --------
    >>> knot, laps = phase_bins(np.array([0.0, 0.9, 1.1, 9.9, 10.2]), 10.0, 10)
    >>> knot.tolist(), laps.tolist()
    ([0, 1, 1, 0, 0], [0, 0, 0, 1, 1])
    """
    u = np.floor(np.asarray(t, dtype=float) / lap * bins + 0.5).astype(int)
    return u % bins, u // bins


def lowpass(values, harmonics=HARMONICS):
    """A periodic table with only its mean and first ``harmonics`` harmonics (zero-phase).

    Examples
    --------
    >>> k = np.arange(8)
    >>> np.round(lowpass(1 + np.cos(2 * np.pi * k / 8) + np.cos(6 * np.pi * k / 8), 1), 12).tolist()[:3]
    [2.0, 1.707106781187, 1.0]
    """
    spectrum = np.fft.rfft(values)
    spectrum[harmonics + 1:] = 0
    return np.fft.irfft(spectrum, len(values))


def learn(t, shown, table, lap, gain=LEARNING_GAIN, harmonics=HARMONICS):
    """The next told table (bins, 3): per knot the mean shown slip of the latest lap through its whole bin (the told
    value where nothing was measured), low-passed (`lowpass`), and ``gain`` of the way from ``table`` towards it.

    Examples
    --------
    >>> t = np.arange(0.0, 15.0, 0.1)
    >>> shown = np.stack([np.sin(2 * np.pi * t / 10)] * 3, axis=1)
    >>> new = learn(t, shown, np.zeros((20, 3)), 10.0, gain=1.0, harmonics=3)
    >>> bool(np.allclose(new[:, 0], np.sin(2 * np.pi * np.arange(20) / 20), atol=0.01))
    True
    """
    knot, laps = phase_bins(t, lap, len(table))
    u = laps * len(table) + knot  # a knot's half-bin on each side must lie inside the run
    whole = ((u - 0.5) * lap / len(table) >= t[0]) & ((u + 0.5) * lap / len(table) <= t[-1])
    new = np.array(table, dtype=float)
    for c in range(new.shape[1]):
        ok = np.isfinite(shown[:, c]) & whole
        latest = np.full(len(table), -1)
        np.maximum.at(latest, knot[ok], laps[ok])
        keep = ok & (laps == latest[knot])
        count = np.bincount(knot[keep], minlength=len(table))
        total = np.bincount(knot[keep], shown[keep, c], minlength=len(table))
        target = np.where(count > 0, total / np.maximum(count, 1), new[:, c])
        new[:, c] += gain * (lowpass(target, harmonics) - new[:, c])
    return new


def told(scenario, table, lap):
    """``scenario`` told the phase table: mode exact, chi `CHI`, one `Periodic` profile per slip channel."""
    values = np.clip(table, -SLIP_CLIP, SLIP_CLIP)
    slip = {name: Profile("periodic", {"period": lap, "values": tuple(float(v) for v in values[:, i])})
            for i, name in enumerate(SLIP_CHANNELS)}
    return scenario.with_(estimate={"mode": "exact", "icr_expansion": CHI}, slip=slip)


def numbers(result, log):
    """Steady peak and RMS off-path (m), counted steps and the log's sliding share of one run."""
    e, m = off_path(result), steady(result)
    return {"peak": float(np.max(np.abs(e[m]))), "rms": float(np.sqrt(np.mean(e[m] ** 2))),
            "recovering_steps": int(np.sum(result.recovering[0])), "saturated_steps": int(np.sum(result.saturated[0])),
            "sliding_share": float(np.mean(log["friction_usage"][m] >= SLIDING))}


def regions(result, log, shown):
    """The steady window split by the reference's turn radius v_d / |omega_d| (`RADII`): per region its share,
    peak off-path (m), RMS shown-minus-told sigma, sliding share, recovering and saturated steps."""
    m = steady(result)
    radius = np.abs(result.vd[0]) / np.maximum(np.abs(result.wd[0]), 1e-9)
    e, miss = np.abs(off_path(result)), shown[:, 0] - result.sigma_est[0]
    out = {}
    wheres = (radius < RADII[0], (radius >= RADII[0]) & (radius <= RADII[1]), radius > RADII[1])
    for name, where in zip(REGIONS, wheres):
        w = m & where
        if not w.any():
            continue
        ok = w & np.isfinite(miss)
        out[name] = {"share": float(w.sum() / m.sum()), "peak": float(e[w].max()),
                     "sigma_miss_rms": float(np.sqrt(np.mean(miss[ok] ** 2))),
                     "sliding_share": float(np.mean(log["friction_usage"][w] >= SLIDING)),
                     "recovering_steps": int(result.recovering[0][w].sum()),
                     "saturated_steps": int(result.saturated[0][w].sum())}
    return out


def replay(scenario, table, lap):
    """Steady peak off-path (m) of the kinematic simulator whose true slip is the told table (chi `CHI`), the
    controller told the same: what the law leaves where the plant shows exactly the slip it is told."""
    s = told(scenario, table, lap).with_(plant="kinematic", vehicle={"icr_expansion": CHI})
    [(batch, j)] = simulate([s])
    return float(np.max(np.abs(off_path(batch, j)[steady(batch)])))


def study(name, scale, say=lambda text: None):
    """One case and gain set: uncompensated, oracle and `ITERATIONS` learning runs."""
    imu, unc = (s.with_(controller={"gains": gains_of(scale)}) for s in scenarios(CASE_BY_NAME[name]))
    lap = lap_time(imu)
    out = {}
    for label, s in (("uncompensated", unc), ("oracle", imu.with_(estimate={"mode": "oracle", "icr_expansion": CHI}))):
        log = {}
        out[label] = numbers(run(s, log=log), log)
        say(f"{label} {1e3 * out[label]['peak']:.2f} mm")
    table, out["iterations"] = np.zeros((BINS, 3)), []
    for it in range(ITERATIONS):
        log = {}
        result = run(told(imu, table, lap), log=log)
        shown = shown_slip(result)
        row = numbers(result, log)
        miss = (shown[:, 0] - result.sigma_est[0])[steady(result)]
        row["sigma_miss_rms"] = float(np.sqrt(np.nanmean(miss ** 2)))
        out["iterations"].append(row)
        say(f"iteration {it}: {1e3 * row['peak']:.2f} mm")
        if it == ITERATIONS - 1:
            out["regions"] = regions(result, log, shown)
            out["told_sigma_range"] = [float(table[:, 0].min()), float(table[:, 0].max())]
            out["kinematic_peak"] = replay(imu, table, lap)
            m, R = steady(result), imu.vehicle.wheel_radius
            out["peak_command_share"] = float(np.max(result.peak_command[0][m]) / imu.vehicle.wheel_speed_limit)
            out["inner_wheel_min"] = float(R * np.min(np.minimum(np.abs(result.wl[0][m]), np.abs(result.wr[0][m]))))
        table = learn(result.t, shown, table, lap)
    return out


def _mm(x):
    return f"{1e3 * x:.2f}"


def report(data, field):
    """The Markdown table: per case and gain set, uncompensated, oracle, each iteration; the field loop beside."""
    head = " | ".join(f"it {i}" for i in range(ITERATIONS))
    lines = ["# A yardstick for the field loop: the slip known in advance", "",
             "Generated by `python -m verify.physics.yardstick`. Steady peak off-path over the last third of 40 s, "
             "100 Hz, mm (RMS in brackets). *it k*: the controller told, per period, the slip the plant showed on "
             f"the previous iteration at the same phase of the lap (learning gain {LEARNING_GAIN:g}, "
             f"{HARMONICS} harmonics of the lap, chi = {CHI:g}; it 0: zero slip told). *oracle*: the sigma of the "
             f"previous period (low-pass 2 s), i_L = i_R = 0, chi = {CHI:g}. *kinematic replay*: the kinematic "
             "simulator with the last iteration's table as its true slip and told the same. *field loop*: "
             "`estimate.mode = \"imu\"`, shipped gains (`field_loop.md`).", "",
             f"| case | gains | field loop | uncompensated | oracle | {head} | best | kinematic replay |",
             "|---|---|---|---|---|" + "---|" * ITERATIONS + "---|---|"]
    for name in CASES:
        for gains in GAIN_SETS:
            r = data["cases"][name][gains]
            its = r["iterations"]
            cells = " | ".join(f"{_mm(i['peak'])} ({_mm(i['rms'])})" for i in its)
            best = min(range(len(its)), key=lambda i: its[i]["peak"])
            loop = f"{_mm(field[name])} (target {CASE_BY_NAME[name].target})" if gains == "shipped" else ""
            lines.append(f"| {CASE_BY_NAME[name].label} | {gains} | {loop} | {_mm(r['uncompensated']['peak'])} | "
                         f"{_mm(r['oracle']['peak'])} | {cells} | **{_mm(its[best]['peak'])}** (it {best}) | "
                         f"{_mm(r['kinematic_peak'])} |")
    lines += ["", "Last iteration, steady window split by the reference's turn radius (tight < "
              f"{RADII[0]:g} m, reversal > {RADII[1]:g} m): share of the window, peak off-path (mm), RMS of the "
              "sigma shown minus the sigma told, share of periods with a tyre at its friction limit, recovering "
              "and saturated steps; over the whole steady window, the law's peak wheel command as a share of the "
              "wheel limit and the slowest wheel's surface speed (m/s).", "",
              "| case | gains | region | share | peak | sigma miss | sliding | recovering | saturated | peak command "
              "| slowest wheel |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for name in CASES:
        for gains in GAIN_SETS:
            r = data["cases"][name][gains]
            for region in (k for k in REGIONS if k in r["regions"]):
                q = r["regions"][region]
                lines.append(f"| {CASE_BY_NAME[name].label} | {gains} | {region} | {100 * q['share']:.0f} % | "
                             f"{_mm(q['peak'])} | {q['sigma_miss_rms']:.3f} | {100 * q['sliding_share']:.0f} % | "
                             f"{q['recovering_steps']} | {q['saturated_steps']} | "
                             f"{100 * r['peak_command_share']:.0f} % | {r['inner_wheel_min']:.2f} |")
    lines += ["", "Machine: 2 shared cores; the runs are deterministic (seeded noise), the run times are not.", ""]
    return "\n".join(lines)


def figure(data, field, path):
    """Steady peak off-path against iteration, one panel per case, a line per gain set."""

    import matplotlib
    import matplotlib.ticker

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(CASES), figsize=(3.2 * len(CASES), 3.2))
    for ax, name in zip(axes, CASES):
        for gains, color in zip(GAIN_SETS, ("C0", "C3")):
            r = data["cases"][name][gains]
            ax.plot(range(ITERATIONS), [1e3 * i["peak"] for i in r["iterations"]], "o-", color=color, ms=3,
                    label=f"learned, {gains}")
            ax.axhline(1e3 * r["oracle"]["peak"], color=color, ls=":", lw=0.8, label=f"oracle, {gains}")
        ax.axhline(1e3 * field[name], color="k", ls="--", lw=0.8, label="field loop, shipped")
        ax.axhline(float(CASE_BY_NAME[name].target.split()[1]), color="C2", lw=0.8, label="target")  # "<= 5 mm"
        ax.set(yscale="log", xlabel="iteration (-)", ylabel="steady peak off-path (mm)")
        ax.yaxis.set_major_locator(matplotlib.ticker.LogLocator(subs=(1.0, 2.0, 5.0)))
        ax.yaxis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
        ax.yaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.set_title(CASE_BY_NAME[name].label, fontsize=8)
    axes[0].legend(fontsize=6)
    fig.tight_layout()
    save_png(fig, path)


def field_loop_peaks(folder=OUT):
    """{case: the field loop's steady peak (m)} from the committed ``field_loop.json``."""
    from common.files import read_json

    store = folder / "field_loop.json"
    if not store.exists():
        raise UserError(f"yardstick: {store} is missing; run python -m verify.physics.field_loop_study first")
    results = read_json(store)["results"]
    missing = [c for c in CASES if c not in results]
    if missing:
        raise UserError(f"yardstick: {store} has no case {missing[0]!r}; run the field loop study on it")
    return {c: results[c]["imu"]["ss_offpath_peak"] for c in CASES}


def main(argv=None):
    """Run every case and gain set, write the JSON, the table and the figure."""
    parser = argparse.ArgumentParser(description=cli.description(__doc__))
    parser.add_argument("--out", type=Path, default=OUT, help="output folder (default verify/physics/generated)")
    args = cli.parse_args(parser, argv)
    field = field_loop_peaks()
    data = {"settings": {"chi": CHI, "bins": BINS, "harmonics": HARMONICS, "learning_gain": LEARNING_GAIN,
                         "iterations": ITERATIONS, "radii": list(RADII)}, "cases": {}}
    for name in CASES:
        for gains, scale in GAIN_SETS.items():
            say = lambda text: print(f"{name}, {gains}: {text}", file=sys.stderr, flush=True)
            data["cases"].setdefault(name, {})[gains] = study(name, scale, say)
    args.out.mkdir(parents=True, exist_ok=True)
    write_atomic(args.out / "yardstick.json", json_text(data).encode())
    write_atomic(args.out / "yardstick.md", report(data, field).encode())
    figure(data, field, args.out / "yardstick.png")
    return 0


if __name__ == "__main__":
    raise SystemExit(cli.run(main))
