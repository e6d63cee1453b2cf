"""The physics report's runs: the case list and what each case runs (`run_case`: the estimates of
`ESTIMATES`, the kinematic prediction, Kanayama's baseline), the diagnostics (`run_diagnostic`: the
start-up aids, the previous gains, a stiffer tyre), and the numbers kept of one run (`summary`).

Examples
--------
>>> CASES[0], ESTIMATES[0]
('contour_10deg', 'uncompensated')
>>> base_scenario("contour_10deg").name
'contour_10deg_uncompensated'
"""
import math
import time
from pathlib import Path

import numpy as np

from codegen.gains_header import load_tuned_gains
from derivations.gains import load_gains
from tuning.slip_identification import identify_slip
from verify.sim.metrics import off_path_error, steady_mask
from verify.sim.scenario import load_scenario
from verify.sim.simulate import simulate
from verify.sim.slip_profiles import Profile

from .closed_loop import run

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
