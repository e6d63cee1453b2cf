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

once on the paper's kinematic plant (`verify.sim.simulate`) with the identified constant
slip as its true slip and no compensation: what the project's own model predicts for the
uncompensated run; and once on the physics plant with the naive baseline, Kanayama's tracker
(`verify.sim.kanayama`, default gains, no slip model): a miss both share is the plant's, not
the sliding-mode law's. Steady state: the last third of each 40 s run. The off-path error is the
robot's offset normal to the reference heading, e = -(X - X_d) sin theta_d + (Y - Y_d) cos theta_d.

``python -m verify.physics report [--out DIR]`` regenerates it (about 2 min on 2 cores).
"""
import io
import math
import sys
import time
from pathlib import Path

import numpy as np

from codegen.generate import load_tuned_gains
from derivations.atomic_write import write_atomic
from tuning.slip_identification import identify_slip
from verify.sim.scenario import load_scenario
from verify.sim.simulate import simulate
from verify.sim.slip_profiles import Profile

from . import checks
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
ESTIMATES = ("uncompensated", "identified", "known")
SLIDING = 0.95
"""A tyre whose tangential force is at least this fraction of its friction limit counts as sliding."""


def _log(msg):
    print(msg, file=sys.stderr, flush=True)


def shipped_gains():
    """The gains the committed C was generated with (`codegen.generate.load_tuned_gains`)."""
    return load_tuned_gains()[0]


def base_scenario(case, gains=None):
    """The case's scenario file with the shipped gains."""
    s = load_scenario(SCENARIOS / f"{case}_uncompensated.toml")
    return s.with_(controller={"gains": gains or shipped_gains()})


def off_path(result, j=0):
    """Signed offset of the robot normal to the reference heading (m; + is left of the path)."""
    th = result.thetad[j]
    return -(result.x[j] - result.xd[j]) * np.sin(th) + (result.y[j] - result.yd[j]) * np.cos(th)


def steady(result):
    """Mask of the last third of the run."""
    return result.t >= result.t[-1] * 2 / 3


def summary(result, log=None):
    """Numbers of one run: steady peak off-path and RMS position error (m), whole-run figures."""
    e = off_path(result)
    pos = np.hypot(result.x[0] - result.xd[0], result.y[0] - result.yd[0])
    m = steady(result)
    out = {"ss_offpath_peak": float(np.max(np.abs(e[m]))), "ss_pos_rms": float(np.sqrt(np.mean(pos[m] ** 2))),
           "max_offpath": float(np.max(np.abs(e))), "max_cmd_v": float(np.max(np.abs(result.v[0]))),
           "max_yaw_dev_deg": float(np.degrees(np.max(np.abs(result.theta[0] - result.thetad[0])))),
           "singular_steps": int(np.sum(result.singular[0])), "saturated_steps": int(np.sum(result.saturated[0]))}
    if log is not None:
        R = result.wheel_radius[0]
        surface = R * np.abs(log["wheel_actual"])
        fwd = np.abs(log["body"][:, 0])
        with np.errstate(invalid="ignore", divide="ignore"):
            slip = np.where(surface > 0.1, (surface - fwd[:, None]) / surface, 0.0)
        out["max_wheel_slip"] = float(np.max(slip))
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
    for label in ESTIMATES:
        if label == "uncompensated":
            s = base
        elif label == "identified":
            s = base.with_(slip=_constant(slip), estimate={"mode": "exact"})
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


def _pct(x):
    return f"{100 * x:.0f} %"


def _mm(x):
    return f"{1e3 * x:.1f}"


def _save(fig, path):
    import matplotlib.pyplot as plt  # noqa: PLC0415

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=80, metadata={"Software": None})
    plt.close(fig)
    write_atomic(path, buf.getvalue())


def _figures(outdir, results, creep):
    import matplotlib  # noqa: PLC0415

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    names = []
    panels = [c for c in CASES if c != "standing_start_15deg_mu04"]
    fig, axes = plt.subplots(len(panels), 1, figsize=(8, 2.2 * len(panels)), sharex=True)
    for ax, case in zip(axes, panels):
        runs = results[case][0]
        for label, style in (("uncompensated", "C0-"), ("identified", "C1--"), ("known", "C2-"),
                             ("kinematic prediction", "k:")):
            r = runs[label][0]
            ax.plot(r.t, 1e3 * off_path(r), style, lw=1, label=label)
        ax.set_ylabel("off-path (mm)")
        ax.set_title(case.replace("_", " "), fontsize=9)
        ax.axvspan(r.t[-1] * 2 / 3, r.t[-1], color="0.92")
        lim = max(5.0, 1.3e3 * max(np.max(np.abs(off_path(runs[k][0])[steady(runs[k][0])])) for k in runs))
        ax.set_ylim(-lim, lim)
    axes[0].legend(fontsize=7, ncol=4, loc="upper right")
    axes[-1].set_xlabel("t (s)  (shaded: steady state, last third)")
    fig.tight_layout()
    _save(fig, outdir / "offpath.png")
    names.append("offpath.png")

    runs, _, logs = results["standing_start_15deg_mu04"]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.6))
    for label, style in (("uncompensated", "C0-"), ("identified", "C1--"), ("known", "C2-")):
        r = runs[label][0]
        a1.plot(r.t, off_path(r), style, lw=1, label=label)
        surface = r.wheel_radius[0] * np.abs(logs[label]["wheel_actual"]).max(axis=1)
        a2.plot(r.t, surface, style, lw=1, label=f"{label}: fastest wheel")
    a2.plot(r.t, np.abs(logs["uncompensated"]["body"][:, 0]), "k:", lw=1, label="uncompensated: body speed")
    a1.set(xlabel="t (s)", ylabel="off-path (m)", title="standing start, 15 deg, friction 0.4", xlim=(0, 10))
    a2.set(xlabel="t (s)", ylabel="speed (m/s)", title="wheel surface speed vs body speed", xlim=(0, 10))
    a1.legend(fontsize=7)
    a2.legend(fontsize=7)
    fig.tight_layout()
    _save(fig, outdir / "standing_start.png")
    names.append("standing_start.png")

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
    lines = ["| case | uncompensated | identified | known sigma (oracle) | kinematic model, uncompensated, identified slip "
             "| Kanayama baseline | identified sigma, i_L, i_R |",
             "|---|---|---|---|---|---|---|"]
    for case in CASES:
        if case == "standing_start_15deg_mu04":
            continue
        runs, slip, _ = results[case]
        cells = [f"{_mm(runs[k][1]['ss_offpath_peak'])} ({_mm(runs[k][1]['ss_pos_rms'])})"
                 for k in (*ESTIMATES, "kinematic prediction", "kanayama")]
        lines.append(f"| {case} | " + " | ".join(cells) +
                     f" | {slip['sigma']:.4f}, {slip['i_L']:.4f}, {slip['i_R']:.4f} |")
    return "\n".join(lines)


def _start_table(results):
    runs, _, _ = results["standing_start_15deg_mu04"]
    lines = ["| estimate | max off-path (m) | steady peak off-path (mm) | peak law command v (m/s) | "
             "peak wheel slip | peak sideways slide (m/s) | peak heading error (deg) | saturated steps | "
             "zero-command (error-code) steps |",
             "|---|---|---|---|---|---|---|---|---|"]
    for k in ESTIMATES:
        s = runs[k][1]
        k = "known sigma" if k == "known" else k
        lines.append(f"| {k} | {s['max_offpath']:.3f} | {_mm(s['ss_offpath_peak'])} | {s['max_cmd_v']:.2f} | "
                     f"{100 * s['max_wheel_slip']:.0f} % | {s['max_slide_speed']:.3f} | {s['max_yaw_dev_deg']:.1f} | "
                     f"{s['saturated_steps']} | {s['singular_steps']} |")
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
    fine = {}
    for case in TIMESTEP_CHECK:
        s = base_scenario(case, gains)
        r = run(s.with_(physics={"timestep": 0.0005}))
        fine[case] = summary(r)
        _log(f"[physics] {case} at 0.5 ms done")
    figures = _figures(outdir, results, creep)
    md = _markdown(rows, results, fine, gains, figures, creep)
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

    return f"""- **Contour line: the model holds.** Given the sigma identified from the physics log, the kinematic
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


def _markdown(rows, results, fine, gains, figures, creep):
    import mujoco  # noqa: PLC0415

    g = ", ".join(f"{k} = {v:.4g}" for k, v in gains.as_dict().items())
    return f"""# The controller on a physics-engine plant (MuJoCo {mujoco.__version__})

Generated by `python -m verify.physics report` (`verify/physics/report.py`); do not edit.
The robot (`verify/physics/model.py`): 300 kg skid-steer, four 0.3 m wheels on a 1 m track and
1 m wheelbase, centre of mass 0.72 m up, sprung hubs (2.5 Hz), stiff velocity-servo wheels
(150 N m limit, 0.5 kg m^2 armature), slope by rotated gravity, elliptic friction cones, tyre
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
column; *Kanayama baseline*: Kanayama et al. (1990) with its default gains on the physics plant, no
slip model.

{_closed_loop_table(results)}

![off-path error](offpath.png)

### Where the paper's model departs from the physics

{_departures(rows, results, creep)}

### Standing start on 15 deg, friction 0.4

The robot at rest on the contour line; the reference leaves at 1 m/s. Wheel slip: (R |w| - |v_forward|) / R |w|
of the fastest-turning wheel, where it turns faster than 0.1 m/s at its surface.

{_start_table(results)}

![standing start](standing_start.png)

### Timestep

{_timestep_table(results, fine)}
"""
