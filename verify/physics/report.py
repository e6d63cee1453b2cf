"""The physics report: model checks and closed-loop runs on the MuJoCo plant, written to
``verify/physics/generated/`` (``physics.md`` and PNG figures).

Every closed-loop case (the scenario files in ``verify/physics/scenarios``, run with the shipped
gains ``ASMC_TUNED_GAINS`` from ``tuning/gains.json``) runs three ways on the physics plant:

* **uncompensated**: the controller is told sigma = i_L = i_R = 0 (the file as shipped);
* **identified**: constant (sigma, i_L, i_R) identified by `tuning.slip_identification` (the
  code behind ``tuning/identify.py``) from the uncompensated run's log after `IDENTIFY_FROM` s
  (pose measured at the controller ticks, commanded wheel speeds), then told to the controller;
* **known sigma**: the ``oracle`` estimate, the sigma measured on the plant over the previous
  period (low-pass filtered), as if a perfect estimator existed (i_L = i_R = 0: a measured
  longitudinal slip fed back drifts, see `verify.physics.closed_loop`);
* **online**: the case's ``*_online.toml`` file: the generated C estimator (``asmc_estimator_update``)
  running in the loop, sigma not given; the file believes the skid-steer's effective track
  (``estimate.icr_expansion = 2``, the model check's 2.0 m), holds the i prior (``P0_p`` tiny,
  ``lambda_p = 1``) and uses the recovery blend (``asmc_control_recover``); **online, b = 1 m**:
  the same with the geometric track believed; **online, hard stop**: with ``asmc_control``;

once on the paper's kinematic plant (`verify.sim.simulate`) with the identified constant
slip as its true slip and no compensation: what the project's own model predicts for the
uncompensated run; and once on the physics plant with the naive baseline, Kanayama's tracker
(`verify.sim.kanayama`, default gains, no slip model): a miss both share is the plant's, not
the sliding-mode law's. The standing start also runs with its start-up aids (``standing_start_15deg_mu04_aids.toml``:
soft-start reference, ``asmc_turn_limit``, ``asmc_ramp``, ``asmc_control_recover``, online estimate), once
per aid removed or changed (`AIDS_VARIANTS`), and every online run and the aids run repeat with the
previous gains (`PREVIOUS_GAINS`) as a diagnostic. The turning paths also run with a heading-dependent
sigma identified from the log, with the shipped and a halved lateral gain (`verify.physics.heading_study`).
Steady state: the last third of each 40 s run. The off-path error is the
robot's offset normal to the reference heading, e = -(X - X_d) sin theta_d + (Y - Y_d) cos theta_d.

``python -m verify.physics report [--out DIR]`` regenerates it (about 6 min on 2 cores).
"""
import io
import math
import sys
import time
from pathlib import Path

import numpy as np

from codegen.gains_header import load_tuned_gains
from common.files import write_atomic
from derivations.gains import load_gains
from tuning.slip_identification import identify_slip
from verify.sim.metrics import off_path_error, steady_mask
from verify.sim.scenario import load_scenario
from verify.sim.simulate import simulate
from verify.sim.slip_profiles import Profile

from . import checks, heading_study
from .closed_loop import SLIP_CLIP, run

HERE = Path(__file__).resolve().parent
SCENARIOS = HERE / "scenarios"
GENERATED = HERE / "generated"
IDENTIFY_FROM = 5.0
"""s: the start transient is left out of the identification log."""
CASES = ("contour_10deg", "contour_15deg", "circle5m_slope10deg", "circle5m_flat", "circle5m_flat_differential",
         "figure_eight_slope10deg", "standing_start_15deg_mu04")
TIMESTEP_CHECK = ("contour_10deg", "circle5m_slope10deg")
"""Cases also run uncompensated at a 0.5 ms MuJoCo step."""
ESTIMATES = ("uncompensated", "identified", "known", "online", "online, b = 1 m", "online, hard stop")
PREVIOUS_GAINS = HERE / "previous_gains.json"
"""A firmware gains file: the gains shipped before the requirement-based re-tuning (``tuning/gains.json`` before commit
2ec4288): gentler (xi1 100 against 1000), run beside the shipped ones as a diagnostic."""
ONLINE_CASES = ("contour_10deg", "contour_15deg", "circle5m_slope10deg", "circle5m_flat", "figure_eight_slope10deg")
"""Cases with an ``*_online.toml`` file (the skid-steer robot)."""
AIDS = "standing_start_15deg_mu04_aids"
SLIDING = 0.95
"""A tyre whose tangential force is at least this fraction of its friction limit counts as sliding."""


def _log(msg):
    print(msg, file=sys.stderr, flush=True)


def shipped_gains():
    """The gains the committed C was generated with (`codegen.gains_header.load_tuned_gains`)."""
    return load_tuned_gains()[0]


def base_scenario(case, gains=None, variant="uncompensated"):
    """The case's scenario file (``{case}_{variant}.toml``) with the shipped (or the given) gains."""
    s = load_scenario(SCENARIOS / f"{case}_{variant}.toml")
    return s.with_(controller={"gains": gains or shipped_gains()})


def previous_gains():
    """The gains of `PREVIOUS_GAINS` (`derivations.gains.load_gains`)."""
    return load_gains(PREVIOUS_GAINS).gains


def off_path(result, j=0):
    """Signed offset of run ``j`` normal to the reference heading (m; + is left of the path)."""
    return off_path_error(result)[j]


def steady(result):
    """Mask of the steady state (`verify.sim.metrics.steady_mask`: the last third of the run)."""
    return steady_mask(result.t)


def summary(result, log=None):
    """Numbers of one run: steady peak off-path and RMS position error (m), whole-run figures."""
    e = off_path(result)
    pos = np.hypot(result.x[0] - result.xd[0], result.y[0] - result.yd[0])
    m = steady(result)
    out = {"ss_offpath_peak": float(np.max(np.abs(e[m]))), "ss_pos_rms": float(np.sqrt(np.mean(pos[m] ** 2))),
           "max_offpath": float(np.max(np.abs(e))), "max_cmd_v": float(np.max(np.abs(result.v[0]))),
           "max_yaw_dev_deg": float(np.degrees(np.max(np.abs(result.theta[0] - result.thetad[0])))),
           "singular_steps": int(np.sum(result.singular[0])), "saturated_steps": int(np.sum(result.saturated[0])),
           "recovering_steps": int(np.sum(result.recovering[0])) if result.recovering is not None else 0,
           "ramped_steps": int(np.sum(result.ramped[0])) if result.ramped is not None else 0}
    if log is not None:
        R = result.wheel_radius[0]
        surface = R * np.abs(log["wheel_actual"])
        fwd = np.abs(log["body"][:, 0])
        with np.errstate(invalid="ignore", divide="ignore"):
            slip = np.where(surface > 0.1, (surface - fwd[:, None]) / surface, 0.0)
        out["max_wheel_slip"] = float(np.max(slip))
        # Per side: the ground speed under it, v -+ omega b_eff / 2 with the track the controller
        # believes (b chi_est), against the wheel's surface speed: spin without the turning share.
        s = result.scenarios[0]
        half = s.vehicle.track_width * s.estimate.icr_expansion / 2
        side = np.stack([log["body"][:, 0] - log["body"][:, 2] * half, log["body"][:, 0] + log["body"][:, 2] * half], 1)
        wheel = R * log["wheel_actual"]
        with np.errstate(invalid="ignore", divide="ignore"):
            spin = np.where(np.abs(wheel) > 0.1, 1 - side / wheel, 0.0)  # > 0: wheelspin, < 0: the ground is faster
        out["max_side_spin"] = float(np.max(spin))
        out["max_side_skid"] = float(np.max(-spin))
        out["max_slide_speed"] = float(np.max(np.abs(log["body"][:, 1])))
        out["sliding_fraction"] = float(np.mean(log["friction_usage"] >= SLIDING))
    return out


def identify(result, scenario):
    """Constant (sigma, i_L, i_R) from the run's log after `IDENTIFY_FROM` s (`tuning.slip_identification`)."""
    m = result.t >= IDENTIFY_FROM
    v = scenario.vehicle
    # A constant sigma on the geometric track: the heading terms of the full model cannot be told
    # from sigma_0 on a straight run (they would trade against it up to the |sigma| bound).
    ident = identify_slip(result.t[m], result.x[0, m], result.y[0, m], result.theta[0, m], result.wl[0, m],
                          result.wr[0, m], v.wheel_radius, v.track_width, sigma_model="constant",
                          icr_expansion=1.0, bootstrap=0)
    w = ident.windows[0]
    return {"sigma": w.sigma, "i_L": w.i_L, "i_R": w.i_R}


def _constant(slip):
    return {k: Profile("constant", {"value": float(v)}) for k, v in slip.items()}


def run_case(case, gains=None, progress=None):
    """Every run of one case: {label: (result, summary)} and the identified slip."""
    base = base_scenario(case, gains)
    runs = {}
    logs = {}
    slip = None  # identified from the uncompensated run, which ESTIMATES lists first
    for label in ESTIMATES:
        if label.startswith("online") and case not in ONLINE_CASES:
            continue
        if label == "uncompensated":
            s = base
        elif label == "identified":
            s = base.with_(slip=_constant(slip), estimate={"mode": "exact"})
        elif label == "online":
            s = base_scenario(case, gains, "online")
        elif label == "online, b = 1 m":
            s = base_scenario(case, gains, "online").with_(estimate={"icr_expansion": 1.0})
        elif label == "online, hard stop":
            s = base_scenario(case, gains, "online").with_(controller={"recovery": {"mode": "stop"}})
        else:
            s = base.with_(estimate={"mode": "oracle"})
        log = {}
        t0 = time.perf_counter()
        r = run(s, log=log)
        runs[label] = (r, summary(r, log))
        logs[label] = log
        if progress:
            progress(f"{case}/{label}: {time.perf_counter() - t0:.1f} s")
        if label == "uncompensated":
            slip = identify(r, s)
    kin = base.with_(plant="kinematic", slip=_constant(slip), estimate={"mode": "none"})
    [(batch, j)] = simulate([kin])
    runs["kinematic prediction"] = (batch, summary(batch))
    log = {}
    r = run(base.with_(controller={"variant": "kanayama"}), log=log)
    runs["kanayama"] = (r, summary(r, log))
    logs["kanayama"] = log
    if progress:
        progress(f"{case}/kanayama baseline")
    return runs, slip, logs


def run_diagnostic(gains, progress=None):
    """The standing start with its aids (``gains`` and `PREVIOUS_GAINS`), and every online case's
    uncompensated and online runs with `PREVIOUS_GAINS`: {case: {label: (result, summary, log)}}."""
    out = {AIDS: {}}
    for which, g in (("shipped", gains), ("previous", previous_gains())):
        log = {}
        r = run(load_scenario(SCENARIOS / f"{AIDS}.toml").with_(controller={"gains": g}), log=log)
        out[AIDS][which] = (r, summary(r, log), log)
        if progress:
            progress(f"{AIDS} ({which} gains)")
    for which, g in (("shipped", gains), ("previous", previous_gains())):
        log = {}
        r = run(load_scenario(SCENARIOS / f"{AIDS}.toml").with_(controller={"gains": g},
                                                                 physics={"tyre_compliance": STIFF_TYRE}), log=log)
        out[AIDS][f"stiff {which}"] = (r, summary(r, log), log)
    for label, change in AIDS_VARIANTS.items():
        log = {}
        s = load_scenario(SCENARIOS / f"{AIDS}.toml")
        if "start_accel" in change:  # the same path, another soft-start rate
            s = s.with_(trajectory=s.trajectory.replaced(start_accel=change["start_accel"]))
        r = run(s.with_(controller={"gains": gains, **{k: v for k, v in change.items() if k != "start_accel"}}),
                log=log)
        out[AIDS][label] = (r, summary(r, log), log)
    from derivations.estimator_numeric import DEFAULT_ESTIMATOR

    for chi in (1.0, 2.0):  # the estimator's default settings: i_L, i_R estimated and fed back
        log = {}
        s = base_scenario("contour_10deg", gains, "online").with_(estimate={"online": DEFAULT_ESTIMATOR,
                                                                           "icr_expansion": chi})
        r = run(s, log=log)
        out[f"free i, chi {chi:g}"] = (r, summary(r, log), log)
    for case in ONLINE_CASES:
        out[case] = {}
        for variant in ("uncompensated", "online"):
            log = {}
            r = run(base_scenario(case, previous_gains(), variant), log=log)
            out[case][variant] = (r, summary(r, log), log)
        for which, g in (("shipped", gains), ("previous", previous_gains())):
            log = {}
            r = run(base_scenario(case, g, "online").with_(physics={"tyre_compliance": STIFF_TYRE}), log=log)
            out[case][f"stiff {which}"] = (r, summary(r, log), log)
        if progress:
            progress(f"{case} (previous gains)")
    return out


AIDS_VARIANTS = {"no turn limit": {"turn_limit": math.inf}, "no ramp": {"accel_limit": math.inf},
                 "reference 0.15 m/s^2": {"start_accel": 0.15}, "reference 0.3 m/s^2": {"start_accel": 0.3},
                 "turn limit 0.03 rad/m": {"turn_limit_per_speed": 0.03},
                 "turn limit 0.08 rad/m": {"turn_limit_per_speed": 0.08},
                 "turn limit 0.05 rad/s at rest": {"turn_limit": 0.05}}
"""The standing start with aids also runs, shipped gains, with one aid removed or changed (sensitivity)."""
STIFF_TYRE = 0.02
"""s: the standing start with aids also runs with this tyre compliance (a tenth of the default)."""
SLOW_START_FOLLOWS = (0.95, 1.0)
"""Body over wheel-surface speed of the slow-start check that counts as the body following its wheels."""
OPEN_LOOP_RAMPS = (0.25, 0.5)
"""m/s^2: straight wheel ramps from rest on the standing start's ground, run open loop."""


def open_loop_start(accel, duration=6.0):
    """Peak sideways slide (m/s) and peak fastest-wheel slip of a straight wheel-speed ramp from rest
    at ``accel`` (m/s^2 of surface speed, to 1 m/s) on the standing start's ground, no controller."""
    from .model import Robot

    s = load_scenario(SCENARIOS / "standing_start_15deg_mu04_uncompensated.toml")
    robot = Robot(s.vehicle, s.ground, s.physics)
    robot.reset(s.initial_pose)
    R, period = s.vehicle.wheel_radius, 1.0 / s.controller.rate_hz
    slide = slip = 0.0
    for k in range(int(round(duration / period))):
        v = min(1.0, accel * k * period)
        robot.command(v / R, v / R)
        robot.advance(period)
        body = robot.velocity()
        slide = max(slide, abs(body.left))
        surface = R * max(abs(w) for w in robot.wheel_speeds())
        if surface > 0.1:
            slip = max(slip, (surface - abs(body.forward)) / surface)
    return slide, slip


def _pct(x):
    return f"{100 * x:.0f} %"


def _mm(x):
    return f"{1e3 * x:.1f}"


def _save(fig, path):
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=80, metadata={"Software": None})
    plt.close(fig)
    write_atomic(path, buf.getvalue())


def _figures(outdir, results, creep, diagnostic):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = []
    panels = [c for c in CASES if c != "standing_start_15deg_mu04"]
    fig, axes = plt.subplots(len(panels), 1, figsize=(8, 2.2 * len(panels)), sharex=True)
    for ax, case in zip(axes, panels):
        runs = results[case][0]
        for label, style in (("uncompensated", "C0-"), ("identified", "C1--"), ("known", "C2-"),
                             ("online", "C3-"), ("kinematic prediction", "k:")):
            if label not in runs:
                continue
            r = runs[label][0]
            ax.plot(r.t, 1e3 * off_path(r), style, lw=1, label=label)
        ax.set_ylabel("off-path (mm)")
        ax.set_title(case.replace("_", " "), fontsize=9)
        ax.axvspan(r.t[-1] * 2 / 3, r.t[-1], color="0.92")
        lim = max(5.0, 1.3e3 * max(np.max(np.abs(off_path(runs[k][0])[steady(runs[k][0])])) for k in runs))
        ax.set_ylim(-lim, lim)
    axes[0].legend(fontsize=7, ncol=5, loc="upper right")
    axes[-1].set_xlabel("t (s)  (shaded: steady state, last third)")
    fig.tight_layout()
    _save(fig, outdir / "offpath.png")
    names.append("offpath.png")

    runs, _, logs = results["standing_start_15deg_mu04"]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.6))
    starts = [(label, style, runs[label][0], logs[label]) for label, style in
              (("uncompensated", "C0-"), ("identified", "C1--"), ("known", "C2-"))]
    starts += [(f"with aids ({which} gains)", style, diagnostic[AIDS][which][0], diagnostic[AIDS][which][2])
               for which, style in (("shipped", "C3-"), ("previous", "C4--"))]
    starts.append(("with aids, no turn limit", "C5-.", *(diagnostic[AIDS]["no turn limit"][i] for i in (0, 2))))
    for label, style, r, log in starts:
        a1.plot(r.t, off_path(r), style, lw=1, label=label)
        surface = r.wheel_radius[0] * np.abs(log["wheel_actual"]).max(axis=1)
        a2.plot(r.t, surface, style, lw=1, label=f"{label}: fastest wheel")
    a2.plot(r.t, np.abs(logs["uncompensated"]["body"][:, 0]), "k:", lw=1, label="uncompensated: body speed")
    a1.set(xlabel="t (s)", ylabel="off-path (m, linear within 0.05 m)", title="standing start, 15 deg, friction 0.4",
           xlim=(0, 10))
    a1.set_yscale("symlog", linthresh=0.05)  # metres of slide beside a 0.13 m start
    ticks = [-10, -1, -0.1, 0, 0.1, 1, 10]
    a1.set_yticks(ticks, [f"{t:g}" for t in ticks])
    a2.set(xlabel="t (s)", ylabel="speed (m/s)", title="wheel surface speed vs body speed", xlim=(0, 10))
    a1.legend(fontsize=7)
    a2.legend(fontsize=7)
    fig.tight_layout()
    _save(fig, outdir / "standing_start.png")
    names.append("standing_start.png")

    fig, axes = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    for ax, case in zip(axes, ("contour_10deg", "circle5m_slope10deg")):
        r = results[case][0]["online"][0]
        ax.plot(r.t, r.sigma[0], "0.6", lw=0.6, label="measured over each period (plant)")
        ax.plot(r.t, r.sigma_est[0], "C3-", lw=1.2, label="online estimate (generated C)")
        ax.set(ylabel="sigma (-)", title=f"{case.replace('_', ' ')}, online estimate, shipped gains")
        ax.set_ylim(-0.6, 0.6)
    axes[0].legend(fontsize=7, loc="upper right")
    axes[-1].set_xlabel("t (s)")
    fig.tight_layout()
    _save(fig, outdir / "online_sigma.png")
    names.append("online_sigma.png")

    fig, ax = plt.subplots(figsize=(5, 3.4))
    v = np.array(checks.CREEP_SPEEDS)
    ax.plot(v, creep, "o-", label="MuJoCo plant (1 ms)")
    ax.plot(v, creep[1] * 1.0 / v, "k:", label="creep speed constant (sigma ~ 1/v)")
    ax.set(xlabel="speed along the contour line (m/s)", ylabel="sigma (-)",
           title=f"lateral creep on {checks.CREEP_SLOPE:g} deg")
    ax.legend(fontsize=8)
    fig.tight_layout()
    _save(fig, outdir / "creep.png")
    names.append("creep.png")
    return names


def _closed_loop_table(results):
    lines = ["| case | uncompensated | identified | known sigma (oracle) | online estimate (C) | "
             "online, b 1 m | online, hard stop | kinematic model, uncompensated, identified slip "
             "| Kanayama baseline | identified sigma, i_L, i_R |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for case in CASES:
        if case == "standing_start_15deg_mu04":
            continue
        runs, slip, _ = results[case]
        cells = [f"{_mm(runs[k][1]['ss_offpath_peak'])} ({_mm(runs[k][1]['ss_pos_rms'])})" if k in runs else "—"
                 for k in (*ESTIMATES, "kinematic prediction", "kanayama")]
        lines.append(f"| {case} | " + " | ".join(cells) +
                     f" | {slip['sigma']:.4f}, {slip['i_L']:.4f}, {slip['i_R']:.4f} |")
    return "\n".join(lines)


def _start_table(results, diagnostic):
    runs, _, _ = results["standing_start_15deg_mu04"]
    lines = ["| run | max off-path (m) | steady peak off-path (mm) | peak law command v (m/s) | "
             "peak wheel slip | peak side spin | ground ahead of wheel | peak sideways slide (m/s) | "
             "peak heading error (deg) | saturated steps | zero-command (error-code) steps | recovering steps | "
             "ramped steps |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    rows = [(("known sigma" if k == "known" else k), runs[k][1]) for k in ESTIMATES if k in runs]
    rows += [(f"**with aids**, {which} gains", diagnostic[AIDS][which][1]) for which in ("shipped", "previous")]
    rows += [(f"with aids, {which} gains, tyre compliance {STIFF_TYRE:g} s", diagnostic[AIDS][f"stiff {which}"][1])
             for which in ("shipped", "previous")]
    rows += [(f"with aids, {label}", diagnostic[AIDS][label][1]) for label in AIDS_VARIANTS]
    for k, s in rows:
        lines.append(f"| {k} | {s['max_offpath']:.3f} | {_mm(s['ss_offpath_peak'])} | {s['max_cmd_v']:.3g} | "
                     f"{100 * s['max_wheel_slip']:.0f} % | {100 * s['max_side_spin']:.0f} % | "
                     f"{100 * s['max_side_skid']:.0f} % | {s['max_slide_speed']:.3f} | "
                     f"{s['max_yaw_dev_deg']:.1f} | {s['saturated_steps']} | {s['singular_steps']} | "
                     f"{s['recovering_steps']} | {s['ramped_steps']} |")
    return "\n".join(lines)


def _diagnostic_table(results, diagnostic):
    lines = ["| case | uncompensated, shipped gains | uncompensated, previous gains | online, shipped gains | "
             "online, previous gains | online, shipped: peak law v (m/s), zero-command steps | "
             "online, previous: peak law v (m/s), zero-command steps | "
             f"online, shipped, tyre compliance {STIFF_TYRE:g} s | online, previous, tyre compliance {STIFF_TYRE:g} s |",
             "|---|---|---|---|---|---|---|---|---|"]
    for case in ONLINE_CASES:
        now, before = results[case][0], diagnostic[case]
        cell = lambda s: f"{_mm(s['ss_offpath_peak'])} ({_mm(s['ss_pos_rms'])})"
        burst = lambda s: f"{s['max_cmd_v']:.3g}, {s['singular_steps']}"
        lines.append(f"| {case} | {cell(now['uncompensated'][1])} | {cell(before['uncompensated'][1])} | "
                     f"{cell(now['online'][1])} | {cell(before['online'][1])} | {burst(now['online'][1])} | "
                     f"{burst(before['online'][1])} | {cell(before['stiff shipped'][1])} | "
                     f"{cell(before['stiff previous'][1])} |")
    return "\n".join(lines)


def _timestep_table(results, fine):
    lines = ["| case (uncompensated) | 1 ms: steady peak off-path (mm) | 0.5 ms | difference (mm) |",
             "|---|---|---|---|"]
    for case in TIMESTEP_CHECK:
        a = results[case][0]["uncompensated"][1]["ss_offpath_peak"]
        b = fine[case]["ss_offpath_peak"]
        lines.append(f"| {case} | {_mm(a)} | {_mm(b)} | {1e3 * (b - a):+.2f} |")
    return "\n".join(lines)


def generate(outdir=GENERATED):
    """Run the model checks and every case; write ``physics.md`` and the figures to ``outdir``."""
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    t_start = time.perf_counter()
    _log("[physics] model checks ...")
    rows = checks.model_checks(lambda m: _log(f"[physics] check {m}"))
    creep = [checks.straight(v, checks.CREEP_SLOPE, checks.TIMESTEPS[0])[1] for v in checks.CREEP_SPEEDS]
    gains = shipped_gains()
    results = {}
    for n, case in enumerate(CASES):
        _log(f"[physics] case {n + 1}/{len(CASES)}: {case}")
        results[case] = run_case(case, gains, lambda m: _log(f"[physics]   {m}"))
    _log("[physics] standing start with aids, previous gains (diagnostic) ...")
    diagnostic = run_diagnostic(gains, lambda m: _log(f"[physics]   {m}"))
    diagnostic["open loop"] = {a: open_loop_start(a) for a in OPEN_LOOP_RAMPS}
    diagnostic["flat ramp"] = {label: checks.slow_start(**kw) for label, kw in (
        ("1 ms, tyre compliance 0.2 s", {}), ("0.5 ms", {"timestep": 0.0005}),
        (f"tyre compliance {STIFF_TYRE:g} s", {"tyre_compliance": STIFF_TYRE}))}
    fine = {}
    for case in TIMESTEP_CHECK:
        s = base_scenario(case, gains)
        r = run(s.with_(physics={"timestep": 0.0005}))
        fine[case] = summary(r)
        _log(f"[physics] {case} at 0.5 ms done")
    _log("[physics] sloped turns: sigma(theta) identified, the lateral gain ...")
    diagnostic["heading"] = heading_study.run_study(gains, lambda m: _log(f"[physics]   {m}"))
    figures = _figures(outdir, results, creep, diagnostic)
    heading_study.figure(diagnostic["heading"], outdir / "heading_slip.png", _save)
    figures.append("heading_slip.png")
    md = _markdown(rows, results, fine, gains, figures, creep, diagnostic)
    write_atomic(outdir / "physics.md", md)
    _log(f"[physics] wrote {outdir / 'physics.md'} and {len(figures)} figures in "
         f"{time.perf_counter() - t_start:.0f} s")
    return results


def _departures(rows, results, creep):
    """Computed sentences: where the kinematic model and the physics part."""
    track = {name: values for name, _, values in rows}
    b_eff = track["turn 1 m/s, 0.2 rad/s, skid_steer: effective track (m), actual wheel speeds"][checks.TIMESTEPS[0]]
    speeds = checks.CREEP_SPEEDS
    line = results["contour_10deg"][0]
    flat = results["circle5m_flat"]
    diff = results["circle5m_flat_differential"]
    diff_track = track["turn 1 m/s, 0.2 rad/s, differential: effective track (m), actual wheel speeds"][
        checks.TIMESTEPS[0]]
    slope = results["circle5m_slope10deg"]
    eight = results["figure_eight_slope10deg"][0]
    start = results["standing_start_15deg_mu04"][0]["uncompensated"][1]

    def pk(runs, k):
        return _mm(runs[k][1]["ss_offpath_peak"])

    holds = abs(line["kinematic prediction"][1]["ss_offpath_peak"] - line["uncompensated"][1]["ss_offpath_peak"]) < 1e-3
    return f"""- **Contour line: {'the model holds' if holds else 'the model does not predict this run'}.** Given the sigma identified from the physics log, the kinematic
  simulator predicts the uncompensated offset as {pk(line, 'kinematic prediction')} mm (physics
  {pk(line, 'uncompensated')} mm), and the compensation with that constant sigma leaves {pk(line, 'identified')} mm.
- **sigma is not a ground constant.** The creep is a sideways *speed* set by the side load:
  sigma = {creep[0]:.4f} / {creep[1]:.4f} / {creep[2]:.4f} at {speeds[0]:g} / {speeds[1]:g} / {speeds[2]:g} m/s
  on {checks.CREEP_SLOPE:g} deg, and on a circle it changes sign with the heading relative to the slope.
- **Effective track width.** The skid-steer robot turns as if its track were {b_eff} m (geometric 1 m):
  the law needs about twice the wheel-speed difference it computes with b = 1 m, which the paper's
  model can only express as longitudinal slip of opposite sign on the two sides (negative on the inner
  side): the signed identification finds i = {flat[1]['i_L']:.3f} / {flat[1]['i_R']:.3f} on the flat circle.
- **Turning paths.** On the flat 5 m circle the physics gives {pk(flat[0], 'uncompensated')} mm where the model
  predicts {pk(flat[0], 'kinematic prediction')} mm; on the 10 deg circle {pk(slope[0], 'uncompensated')} mm vs
  {pk(slope[0], 'kinematic prediction')} mm; the figure-eight {pk(eight, 'uncompensated')} mm vs
  {pk(eight, 'kinematic prediction')} mm. The identified constant gives {pk(flat[0], 'identified')},
  {pk(slope[0], 'identified')} and {pk(eight, 'identified')} mm; Kanayama's tracker, which knows nothing of
  slip, {pk(flat[0], 'kanayama')}, {pk(slope[0], 'kanayama')} and {pk(eight, 'kanayama')} mm (peak heading error
  {slope[0]['kanayama'][1]['max_yaw_dev_deg']:.0f} deg on the sloped circle): on the slopes the turning paths
  are hard for both laws. On every circle a tyre is at its friction limit (>= {SLIDING:g} of it) in
  {_pct(flat[0]['uncompensated'][1]['sliding_fraction'])} (flat) and {_pct(slope[0]['uncompensated'][1]['sliding_fraction'])} (10 deg) of the periods (contour line:
  {_pct(line['uncompensated'][1]['sliding_fraction'])}): a skid-steer robot turns by sliding its tyres sideways, so in a turn the
  response to a command is set by Coulomb friction, which the kinematic model has no term for.
  Handing the controller the sigma measured each period (*known sigma*) helps on the flat circle
  ({pk(flat[0], 'known')} mm) but not on the slopes ({pk(slope[0], 'known')} mm circle, {pk(eight, 'known')} mm figure-eight):
  on the sloped circle the measured sigma reaches {np.max(np.abs(slope[0]['known'][0].sigma[0])):.2f} (clip {SLIP_CLIP:g}) during the yaw bursts the
  law itself commands, against {np.max(np.abs(slope[0]['uncompensated'][0].sigma[0])):.2f} in the uncompensated run. The
  two-wheel differential robot (effective track {diff_track} m) on the same flat circle: RMS
  {_mm(diff[0]['uncompensated'][1]['ss_pos_rms'])} mm where the model predicts {_mm(diff[0]['kinematic prediction'][1]['ss_pos_rms'])} mm, but an irregular wander on top (peak
  {pk(diff[0], 'uncompensated')} mm; its cause, caster or body dynamics, is not analysed here).
- **Traction.** The tuning plant has no traction limit. From standing on 15 deg with friction 0.4 the law
  commands up to {start['max_cmd_v']:.1f} m/s, the wheels slip up to {100 * start['max_wheel_slip']:.0f} %,
  the robot slides sideways at up to {start['max_slide_speed']:.2f} m/s, turns {start['max_yaw_dev_deg']:.0f} deg
  off the path heading and strays {start['max_offpath']:.2f} m before it settles."""


def _verdict(value, target):
    return f"target <= {_mm(target)} mm: {'met' if value <= target else 'missed'}"


def _online_notes(results, diagnostic):
    """Computed sentences on the online estimate and the start-up aids, against the targets."""
    def on(case, label="online"):
        return results[case][0][label][1]

    line10, line15 = on("contour_10deg"), on("contour_15deg")
    flat, flat_b1 = on("circle5m_flat"), on("circle5m_flat", "online, b = 1 m")
    slope, eight = on("circle5m_slope10deg"), on("figure_eight_slope10deg")
    r_line = results["contour_10deg"][0]["online"][0]
    r_slope = results["circle5m_slope10deg"][0]["online"][0]
    m = steady(r_slope)
    kan = results["circle5m_slope10deg"][0]["kanayama"][1]
    unc = results["circle5m_slope10deg"][0]["uncompensated"][1]
    aids = diagnostic[AIDS]["shipped"][1]
    heading = diagnostic["heading"]["cases"]["circle5m_slope10deg"]["scaled"]["identified"]
    aids_prev = diagnostic[AIDS]["previous"][1]
    slow, fast = (diagnostic["open loop"][a] for a in OPEN_LOOP_RAMPS)
    flat_ramp = diagnostic["flat ramp"]
    ratios = [b / w for b, w in flat_ramp.values()]
    follows = all(SLOW_START_FOLLOWS[0] <= r <= SLOW_START_FOLLOWS[1] for r in ratios)
    ramp_txt = (f"The model check behind this start: open loop on flat ground, after 1 s of a {checks.SLOW_RAMP:g} "
                "m/s^2 wheel ramp from rest, the body moves at "
                + "; ".join(f"{b:.3f} m/s with the wheel surface at {w:.3f} m/s ({label})"
                            for label, (b, w) in flat_ramp.items())
                + (": the body follows its wheels with a small longitudinal slip, the same at both timesteps "
                   "and with either tyre, so the start is this model's physics, not a contact artefact." if follows else
                   ": a body faster than its wheels on flat ground has no physical cause, so **this start is not "
                   "trustworthy on this model** (a soft-contact artefact)."))
    prev = {c: diagnostic[c]["online"][1] for c in ONLINE_CASES}
    aids_file = diagnostic[AIDS]["shipped"][0].scenarios[0]
    no_turn = diagnostic[AIDS]["no turn limit"][1]
    r_aids = diagnostic[AIDS]["shipped"][0]
    uphill = float(np.degrees(np.mean(r_aids.theta[0, steady(r_aids)] - r_aids.thetad[0, steady(r_aids)])))
    unc_start = results["standing_start_15deg_mu04"][0]["uncompensated"][1]
    variants_txt = "; ".join(f"{label}: {diagnostic[AIDS][label][1]['max_offpath']:.3f} m, "
                             f"{_pct(diagnostic[AIDS][label][1]['max_wheel_slip'])} slip"
                             for label in AIDS_VARIANTS if label != "no turn limit")
    stop15 = on("contour_15deg", "online, hard stop")
    free = {chi: diagnostic[f"free i, chi {chi:g}"] for chi in (1.0, 2.0)}
    free_txt = "; ".join(
        f"believing b chi with chi = {chi:g}: i_L, i_R end at {r.i_L_est[0, -1]:.3f}, {r.i_R_est[0, -1]:.3f} "
        f"(peak |i| {np.max(np.abs(log['i_est'])):.2f}), steady peak off-path {_mm(s['ss_offpath_peak'])} mm, "
        f"largest off-path {_mm(s['max_offpath'])} mm" for chi, (r, s, log) in free.items())
    return f"""- **Contour lines, sigma not given:** {_mm(line10['ss_offpath_peak'])} mm on 10 deg
  ({_verdict(line10['ss_offpath_peak'], 1e-3)}) and {_mm(line15['ss_offpath_peak'])} mm on 15 deg
  ({_verdict(line15['ss_offpath_peak'], 1e-3)}); the estimate ends at {r_line.sigma_est[0, -1]:.4f}
  where the plant's sigma is {r_line.sigma[0, -1]:.4f} (`online_sigma.png`). With the hard stop instead of
  the recovery blend the 15 deg line gives {_mm(stop15['ss_offpath_peak'])} mm ({stop15['singular_steps']}
  zero-command steps, peak law command {stop15['max_cmd_v']:.3g} m/s).
- **Online estimate of i_L, i_R:** the files hold the i prior at 0 (the plant's longitudinal slip
  is about 0.001 in the model checks). With the estimator's default settings on the 10 deg line
  (i estimated and fed back to the wheel helper): {free_txt}.
- **Flat 5 m circle:** {_mm(flat['ss_offpath_peak'])} mm ({_verdict(flat['ss_offpath_peak'], 2e-3)}) with the
  effective track believed, {_mm(flat_b1['ss_offpath_peak'])} mm with the geometric 1 m: the miss of the
  paper's model on a flat turn is the skid-steer's effective track width, not slip.
- **5 m circle on 10 deg:** online estimate {_mm(slope['ss_offpath_peak'])} mm
  ({_verdict(slope['ss_offpath_peak'], 5e-3)}); sigma(theta) identified from the log with k2 x
  {heading_study.LATERAL_SCALE:g}: {_mm(heading['ss_offpath_peak'])} mm ({_verdict(heading['ss_offpath_peak'], 5e-3)};
  *Sloped turns* below);
  figure-eight on 10 deg: {_mm(eight['ss_offpath_peak'])} mm. Why: on the sloped circle a tyre is at its
  friction limit in {_pct(slope['sliding_fraction'])} of the periods, and the sigma the plant shows each period
  spans {np.min(r_slope.sigma[0, m]):+.2f} to {np.max(r_slope.sigma[0, m]):+.2f} over the steady state
  (against one slowly varying sigma in the paper's model, which the estimator follows with a lag); the
  law's peak command is {slope['max_cmd_v']:.3g} m/s ({slope['singular_steps']} zero-command steps). Kanayama's tracker, no slip model, on the same plant: {_mm(kan['ss_offpath_peak'])} mm; the law
  uncompensated: {_mm(unc['ss_offpath_peak'])} mm; with a ten times stiffer tyre (online, shipped gains)
  {_mm(diagnostic['circle5m_slope10deg']['stiff shipped'][1]['ss_offpath_peak'])} mm, so the tyre-compliance
  assumption is not the cause. What is: a sigma that follows the heading, which one estimated
  sigma cannot follow, and the shipped lateral gain, which sets off an oscillation on this plant
  (*Sloped turns* below).
- **Standing start, 15 deg, friction 0.4, with the aids** (`{AIDS}.toml`: reference from rest at
  {aids_file.trajectory.start_accel:g} m/s^2, turn limit {aids_file.controller.turn_limit:g} rad/s at rest plus
  {aids_file.controller.turn_limit_per_speed:g} rad/s per m/s of applied speed (`asmc_turn_limit`), wheel ramp
  {aids_file.controller.accel_limit:g} m/s^2, recovery blend, online estimate): off-path peak
  {aids['max_offpath']:.3f} m (target <= 0.2 m: {'met' if aids['max_offpath'] <= 0.2 else 'missed'}),
  fastest-wheel slip {_pct(aids['max_wheel_slip'])}, side spin {_pct(aids['max_side_spin'])}
  (target <= 10 %: {'met' if max(aids['max_wheel_slip'], aids['max_side_spin']) <= 0.1 else 'missed'}),
  steady peak {_mm(aids['ss_offpath_peak'])} mm; {aids['recovering_steps']} recovering and {aids['ramped_steps']}
  ramped steps; previous gains {aids_prev['max_offpath']:.3f} m, {_pct(aids_prev['max_wheel_slip'])}.
  **The turn limit is the aid that matters:** without it the same file gives
  {no_turn['max_offpath']:.2f} m off the path and {_pct(no_turn['max_wheel_slip'])} slip, and without the
  reference's soft start and the ramp as well (uncompensated row) {unc_start['max_offpath']:.2f} m. Why: at rest a
  tyre of this robot already uses most of its friction holding it on the slope (the uphill tyres all of it:
  the CoM is 0.72 m up on a 1 m track, so the load moves downhill), the robot creeps downhill, and the
  high-gain law answers the first millimetres with a turn on the spot; a skid-steer turns by sliding its
  tyres sideways, a sliding tyre no longer holds the robot, and it slides downhill faster (without the turn
  limit: up to {no_turn['max_slide_speed']:.2f} m/s sideways, and the heading, unwrapped, up to
  {no_turn['max_yaw_dev_deg']:.0f} deg from the path's). Bounding the turn correction by the applied speed bounds the yaw-induced slip angle of the
  tyres (atan({aids_file.controller.turn_limit_per_speed:g} x {aids_file.vehicle.wheelbase:g} m / 2) =
  {math.degrees(math.atan(aids_file.controller.turn_limit_per_speed * aids_file.vehicle.wheelbase / 2)):.1f} deg):
  the robot first rolls, then turns uphill by the {uphill:.1f} deg its creep needs (steady heading offset). Open loop, no controller, a straight wheel ramp from rest at
  {OPEN_LOOP_RAMPS[0]:g} m/s^2 slides the robot sideways at up to {slow[0]:.2f} m/s (wheel slip {_pct(slow[1])}),
  at {OPEN_LOOP_RAMPS[1]:g} m/s^2 at {fast[0]:.2f} m/s (wheel slip {_pct(fast[1])}), far below the equal-load
  traction limit 2.8 m/s^2 of `verify.sim.plant.traction_accel_limit`: the reference's start rate is kept
  below the first. Sensitivity (shipped gains, one aid changed): {variants_txt}. {ramp_txt} With the tyre
  compliance {STIFF_TYRE:g} s the aids give an off-path peak of
  {diagnostic[AIDS]['stiff shipped'][1]['max_offpath']:.2f} m (shipped gains) and
  {diagnostic[AIDS]['stiff previous'][1]['max_offpath']:.2f} m (previous).
- **Gains (diagnostic):** the previous, gentler gains give {', '.join(f"{_mm(prev[c]['ss_offpath_peak'])}" for c in ONLINE_CASES)}
  mm with the online estimate on {', '.join(ONLINE_CASES)} (table below)."""


def _markdown(rows, results, fine, gains, figures, creep, diagnostic):
    import mujoco

    g = ", ".join(f"{k} = {v:.4g}" for k, v in gains.as_dict().items())
    return f"""# The controller on a physics-engine plant (MuJoCo {mujoco.__version__})

Generated by `python -m verify.physics report` (`verify/physics/report.py`); do not edit.
The robot (`verify/physics/model.py`): 300 kg skid-steer, four 0.3 m wheels on a 1 m track and
1 m wheelbase, centre of mass 0.72 m up, sprung hubs (2.5 Hz), PI speed-loop wheel drives
(300 N m limit, 0.5 kg m^2 armature, MuJoCo's Euler step), slope by rotated gravity, elliptic friction cones, tyre
compliance 0.2 s (an assumption: it sets how fast a tyre creeps under a side load). The
controller: the generated C (`codegen/generated/`, double) through ctypes at 100 Hz, wheel
speeds held over each period, pose measured at the period start, shipped gains ({g}).

## Model checks

Open loop, wheel speeds held; mean over the last 2 s of an 8 s drive (`verify/physics/checks.py`).

{checks.checks_table(rows)}

![lateral creep](creep.png)

## Closed loop, 40 s runs

Steady-state **peak off-path error** over the last third, mm (in brackets: RMS position error over
the same window, mm, which includes any lag along the path). *identified*: constant slip fitted by
`tuning/identify.py`'s least squares to the uncompensated run after {IDENTIFY_FROM:g} s (constant sigma,
signed i_L, i_R, the geometric track); *known sigma*: the sigma measured on the
plant each period, handed to the controller (i = 0); *kinematic model*: the project's simulator with the
identified slip as its truth and no compensation, i.e. what the paper's model predicts for the first
column; *online estimate (C)*: the generated C estimator in the loop (`*_online.toml`: sigma not given,
estimated from the measured pose and the applied wheel speeds each period; i_L, i_R held at their prior 0,
since a longitudinal slip estimated and fed back on a skid-steer drifts: see *Online estimate* below), the
controller believing the effective track 2 m of the model checks (`estimate.icr_expansion = 2`) and
using the recovery blend (`asmc_control_recover`); *online, b 1 m*: the same believing the geometric track;
*online, hard stop*: the same with `asmc_control` (zero command outside the domain); *Kanayama baseline*: Kanayama et al. (1990) with its default gains on the physics plant, no
slip model. A dash: not run (the differential robot has no online file).

{_closed_loop_table(results)}

![off-path error](offpath.png)

### Online estimate and start-up aids: the targets

{_online_notes(results, diagnostic)}

![online sigma estimate](online_sigma.png)

### Sloped turns: a heading-dependent sigma and the lateral gain

{heading_study.section(diagnostic["heading"], gains.k2)}

![heading-dependent sigma and the lateral gain](heading_slip.png)

### Where the paper's model departs from the physics

{_departures(rows, results, creep)}

### Standing start on 15 deg, friction 0.4

The robot at rest on the contour line; the reference leaves at 1 m/s (with aids: from rest, see above).
Wheel slip: (R |w| - |v_forward|) / R |w| of the fastest-turning wheel, where it turns faster than 0.1 m/s
at its surface (in a turn it counts the turning share too); side spin: 1 - (v -+ omega b_eff / 2) / R w
per side, with the track the controller believes (wheelspin); *ground ahead*: the largest (v_side - R w) / R w,
the ground under a side moving faster than its wheel surface. *with aids*: `{AIDS}.toml`, the firmware's call order
estimator -> `asmc_control_recover` -> `asmc_turn_limit` -> `asmc_wheel_speeds` -> `asmc_ramp` each period;
*with aids, ...*: the same with one aid removed or changed (shipped gains).

{_start_table(results, diagnostic)}

![standing start](standing_start.png)

### Diagnostic: the previous gains

The shipped gains ({g}) against the gains shipped before them
({", ".join(f"{k} = {v:.4g}" for k, v in previous_gains().as_dict().items())}), uncompensated and with the online
estimate: steady peak off-path, mm (RMS position error, mm); the law's peak command and zero-command
steps of the online runs; and the online runs with a ten times stiffer tyre (compliance {STIFF_TYRE:g} s), to
tell the tyre-compliance assumption apart from the plant's friction limit.

{_diagnostic_table(results, diagnostic)}

### Timestep

{_timestep_table(results, fine)}
"""
