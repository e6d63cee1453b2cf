"""The physics report's Markdown: its tables and computed sentences, and `markdown`, the whole page."""
import math

import numpy as np

from . import checks, heading_study
from .closed_loop import SLIP_CLIP
from .report_runs import (
    AIDS,
    AIDS_VARIANTS,
    CASES,
    ESTIMATES,
    IDENTIFY_FROM,
    ONLINE_CASES,
    OPEN_LOOP_RAMPS,
    SLIDING,
    SLOW_START_FOLLOWS,
    STIFF_TYRE,
    TIMESTEP_CHECK,
    previous_gains,
    steady,
)


def _pct(x):
    return f"{100 * x:.0f} %"


def _mm(x):
    return f"{1e3 * x:.1f}"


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


def markdown(rows, results, fine, gains, figures, creep, diagnostic):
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
