"""The physics report's context: the numbers and table rows ``templates/physics.md.j2`` states, from the plan's runs.

`summaries(runs)` gives every run's numbers (`verify.physics.report_runs.summary`, metrics of
`verify.sim.metrics`); `context` gathers what the template needs, by the plan's names
(``verify/physics/report.toml``): ``shipped[case][variant]`` is a run's summary with the shipped
gains (``previous``, ``scaled`` likewise), plus the numbers read from a run's signals.
"""
import math

import numpy as np

from . import checks, heading_study
from .closed_loop import SLIP_CLIP
from .report_runs import OPEN_LOOP_RAMPS, SLIDING, SLIP_WINDOW, SLOW_START_FOLLOWS, steady, summary

CLOSED_LOOP_COLUMNS = ("uncompensated", "identified", "known", "online", "online, b = 1 m", "online, hard stop",
                       "kinematic prediction", "kanayama")
"""The closed-loop table's columns (variants of the plan), in the order its header names them."""
START_ROWS = ("uncompensated", "identified", "known")
"""Rows of the standing-start table before its aids rows."""
SCALED = "k2 scaled"
"""The plan's gain set with the lateral gain scaled (the sloped-turns study)."""


def summaries(runs):
    """{key: summary} of every recorded run (the physics runs with their log's slip and slide numbers)."""
    return {key: summary(rec.result, rec.log or None) for key, rec in runs.items()}


def _by_case(sums, gains):
    out = {}
    for (case, g, variant), s in sums.items():
        if g == gains:
            out.setdefault(case, {})[variant] = s
    return out


def _setting(plan, variant, table, key):
    """A number the plan sets in a variant, e.g. the stiff tyre's compliance."""
    return plan.plan.variants[variant].set[table][key]


def _heading(plan, runs, sums, slips):
    """The sloped-turns study's numbers: identified sigma(theta), the k2 sweep, the long runs."""
    cases = plan.group("sloped turns").cases
    circle = cases[0]
    rows = []
    for case in cases:
        for gains in ("shipped", SCALED):
            rows.append({"case": case, "scaled": gains == SCALED,
                         "uncompensated": sums[(case, gains, "uncompensated")],
                         "identified": sums[(case, gains, "sigma(theta) identified")],
                         "online": sums.get((case, gains, "online")),
                         "slip": slips[(case, gains, "sigma(theta) identified")]})
    sweep = plan.group("lateral gain")
    lap = heading_study.lap_time(runs[(circle, "shipped", "uncompensated")].result.scenarios[0])
    long = {}
    for gains in ("shipped", SCALED):
        r = runs[(circle, gains, "sigma(theta) identified, 70 s")].result
        long["scaled" if gains == SCALED else gains] = {
            "after_first_lap": heading_study.after_first_lap(r, lap),
            "frequency": heading_study.dominant_frequency(r, r.t >= lap)}
    r = runs[(circle, "shipped", "sigma(theta) identified")].result
    return {"rows": rows, "lap": lap, "long": long, "oscillation_hz": heading_study.dominant_frequency(r, steady(r)),
            "sweep": [{"factor": plan.plan.gains[g].k2_scale, **sums[(circle, g, sweep.variants[0])]}
                      for g in sweep.gains],
            "long_run": plan.plan.variants["sigma(theta) identified, 70 s"].set["duration"],
            "chi": plan.plan.identify["heading"].icr_expansion, "target": heading_study.TARGET,
            "scale": plan.plan.gains[SCALED].k2_scale, "circle": circle}


def context(plan, runs, slips, rows, creep, open_loop, flat_ramp, gains, previous):
    """The template's context (plain data) from the plan's recorded runs and the model checks."""
    import mujoco

    sums = summaries(runs)
    shipped, prev, scaled = _by_case(sums, "shipped"), _by_case(sums, "previous"), _by_case(sums, SCALED)
    start = plan.group("start-up aids").cases[0]
    closed = [c for c in plan.group("closed loop").cases if c != start]
    online_cases = plan.group("online estimate").cases
    aids_changed = plan.group("start-up aids, one changed").variants
    track = {name: values for name, _, values in rows}
    step = checks.TIMESTEPS[0]

    def signal(key, name):
        return getattr(runs[key].result, name)[0]

    def key(case, variant, g="shipped"):
        return (case, g, variant)

    slope, line = "circle5m_slope10deg", "contour_10deg"
    r_slope = runs[key(slope, "online")].result
    m = steady(r_slope)
    r_aids = runs[key(start, "aids")].result
    aids_file = r_aids.scenarios[0]
    free = []
    for variant in plan.group("online estimate, free i").variants:
        rec = runs[key(line, variant)]
        free.append({"chi": rec.result.scenarios[0].estimate.icr_expansion, "i_L": float(rec.result.i_L_est[0, -1]),
                     "i_R": float(rec.result.i_R_est[0, -1]), "peak_i": float(np.max(np.abs(rec.log["i_est"]))),
                     **sums[key(line, variant)]})
    ratios = [b / w for b, w in flat_ramp.values()]
    timestep = plan.plan.variants["uncompensated, 0.5 ms"].set["physics"]["timestep"]
    numbers = {
        "b_eff": track["turn 1 m/s, 0.2 rad/s, skid_steer: effective track (m), actual wheel speeds"][step],
        "diff_track": track["turn 1 m/s, 0.2 rad/s, differential: effective track (m), actual wheel speeds"][step],
        "known_sigma_peak": float(np.max(np.abs(signal(key(slope, "known"), "sigma")))),
        "uncompensated_sigma_peak": float(np.max(np.abs(signal(key(slope, "uncompensated"), "sigma")))),
        "line_sigma_est_end": float(signal(key(line, "online"), "sigma_est")[-1]),
        "line_sigma_end": float(signal(key(line, "online"), "sigma")[-1]),
        "slope_sigma_min": float(np.min(r_slope.sigma[0, m])), "slope_sigma_max": float(np.max(r_slope.sigma[0, m])),
        "uphill_deg": float(np.degrees(np.mean(r_aids.theta[0, steady(r_aids)] - r_aids.thetad[0, steady(r_aids)]))),
        "slip_angle_deg": math.degrees(math.atan(aids_file.controller.turn_limit_per_speed
                                                 * aids_file.vehicle.wheelbase / 2)),
    }
    return {
        "mujoco_version": mujoco.__version__, "gains_k2": gains.k2,
        "base_timestep": runs[key(line, "uncompensated")].result.scenarios[0].physics.timestep,
        "gains": list(gains.as_dict().items()), "previous_gains": list(previous.as_dict().items()),
        "checks_table": checks.checks_table(rows), "identify_from": plan.plan.identify["constant"].after_s,
        "shipped": shipped, "previous": prev, "scaled": scaled, "slips": slips, "numbers": numbers,
        "closed_loop": [{"case": c, "cells": [shipped[c].get(v) for v in CLOSED_LOOP_COLUMNS],
                         "slip": slips[key(c, "identified")]} for c in closed],
        "start": start, "start_rows": [(v, shipped[start][v]) for v in START_ROWS],
        "aids_changed": aids_changed, "online_cases": online_cases,
        "aids_file": {"name": f"{start}_{plan.plan.variants['aids'].file}", "start_accel": aids_file.trajectory.start_accel,
                      "turn_limit": aids_file.controller.turn_limit,
                      "turn_limit_per_speed": aids_file.controller.turn_limit_per_speed,
                      "accel_limit": aids_file.controller.accel_limit, "wheelbase": aids_file.vehicle.wheelbase},
        "stiff_tyre": _setting(plan, "aids, stiff tyre", "physics", "tyre_compliance"),
        "stiff_tyre_online": _setting(plan, "online, stiff tyre", "physics", "tyre_compliance"),
        "free": free, "timestep": timestep,
        "timestep_rows": [{"case": c, "coarse": shipped[c]["uncompensated"]["ss_offpath_peak"],
                           "fine": shipped[c]["uncompensated, 0.5 ms"]["ss_offpath_peak"]}
                          for c in plan.group("timestep").cases],
        "creep": list(creep), "creep_speeds": list(checks.CREEP_SPEEDS), "creep_slope": checks.CREEP_SLOPE,
        "sliding": SLIDING, "slip_window": SLIP_WINDOW, "slip_clip": SLIP_CLIP, "slow_ramp": checks.SLOW_RAMP,
        "open_loop": [{"accel": a, "slide": open_loop[a][0], "slip": open_loop[a][1]} for a in OPEN_LOOP_RAMPS],
        "flat_ramp": [{"label": label, "body": b, "wheel": w} for label, (b, w) in flat_ramp.items()],
        "follows": all(SLOW_START_FOLLOWS[0] <= r <= SLOW_START_FOLLOWS[1] for r in ratios),
        "heading": _heading(plan, runs, sums, slips),
    }
