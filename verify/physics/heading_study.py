"""Sloped turns on the physics plant: a heading-dependent sigma identified from the log, and the lateral gain.

On a side slope the robot's lateral slip follows its heading (the downhill force turns with the
robot), so one constant sigma cannot compensate a turn. This study identifies
sigma(theta) = sigma_0 + sigma_cos cos(theta) + sigma_sin sin(theta) (and signed i_L, i_R) with
`tuning.slip_identification.identify_slip` (``sigma_model="heading"``, the effective track
chi b of the model checks held, `EFFECTIVE_CHI`) from each case's uncompensated run after
`verify.physics.report_runs.IDENTIFY_FROM` s, hands it to the controller (``estimate.mode = "exact"``,
the scenario's ``[slip] heading`` terms at the measured heading), and runs it twice: with the
shipped gains and with the lateral gain k2 scaled by `LATERAL_SCALE`. On the sloped circle it also
sweeps k2 (`K2_SWEEP`, one belief for all), runs the online estimate with the scaled gain, and a
`LONG_RUN` s run whose peak after the first lap covers every heading (the last third of a 40 s
run covers less than half a lap of the 5 m circle).

``run_study(gains)`` returns the numbers, `section(study)` the markdown, `figure(study, path)` the
PNG; `verify.physics.report` calls the three.
"""
import math

import numpy as np

from tuning.slip_identification import identify_slip
from verify.sim.slip_profiles import HeadingSlip, Profile

from .closed_loop import run
from .report_runs import IDENTIFY_FROM, base_scenario, off_path, steady, summary

CASES = ("circle5m_slope10deg", "figure_eight_slope10deg", "circle5m_flat")
"""The turning paths of the report (the contour lines keep one heading: sigma_0 is all there is)."""
LATERAL_SCALE = 0.5
"""Factor on the shipped k2 (the lateral gain of the sliding surface) in the second run of each case."""
K2_SWEEP = (0.4, 0.5, 0.6, 0.7, 0.85, 1.0)
"""Factors on the shipped k2 swept on the sloped circle, with the belief identified at `LATERAL_SCALE`."""
EFFECTIVE_CHI = 2.0
"""The skid-steer's effective-track factor of the model checks (2.00 m on the 1 m track), held fixed."""
LONG_RUN = 70.0
"""s: the sloped circle again for more than two laps (a lap of the 5 m circle at 0.2 rad/s is 31.4 s)."""
TARGET = 5e-3
"""m: the sloped circle's target, steady peak off-path error."""


def scaled(gains, factor):
    """``gains`` with k2 multiplied by ``factor``."""
    return gains.replaced(k2=gains.k2 * factor)


def identify_heading(result, scenario, identify_from):
    """{sigma, i_L, i_R, sigma_cos, sigma_sin} identified from ``result`` after ``identify_from`` s."""
    m = result.t >= identify_from
    v = scenario.vehicle
    w = identify_slip(result.t[m], result.x[0, m], result.y[0, m], result.theta[0, m], result.wl[0, m],
                      result.wr[0, m], v.wheel_radius, v.track_width, sigma_model="heading",
                      icr_expansion=EFFECTIVE_CHI, bootstrap=0).windows[0]
    return {"sigma": w.sigma, "i_L": w.i_L, "i_R": w.i_R, "sigma_cos": w.heading["sigma_cos"],
            "sigma_sin": w.heading["sigma_sin"]}


def with_belief(scenario, slip):
    """``scenario`` with the controller told the identified sigma(theta), i_L, i_R and the effective track."""
    const = {k: Profile("constant", {"value": float(slip[k])}) for k in ("sigma", "i_L", "i_R")}
    return scenario.with_(estimate={"mode": "exact", "icr_expansion": EFFECTIVE_CHI}, slip=const,
                          slip_heading=HeadingSlip(sigma_cos=float(slip["sigma_cos"]),
                                                   sigma_sin=float(slip["sigma_sin"])))


def lap_time(scenario):
    """s: one lap of the scenario's circle, 2 pi / |omega|."""
    return 2 * math.pi / abs(float(scenario.trajectory.params()["omega"]))


def after_first_lap(result, lap):
    """Peak |off-path| (m) over everything after the first lap."""
    return float(np.max(np.abs(off_path(result)[result.t >= lap])))


def dominant_frequency(result, window):
    """Hz: the strongest frequency of the off-path error over ``window`` (mean removed), above one per lap."""
    e = off_path(result)[window]
    e = e - e.mean()
    dt = float(result.t[1] - result.t[0])
    spectrum = np.abs(np.fft.rfft(e * np.hanning(e.size)))
    freq = np.fft.rfftfreq(e.size, dt)
    keep = freq > 0.1
    return float(freq[keep][np.argmax(spectrum[keep])])


def run_study(gains, progress=None):
    """Every run of the study: a dict the `section` and `figure` read."""
    say = progress or (lambda _: None)
    out = {"cases": {}}
    for case in CASES:
        out["cases"][case] = {}
        for label, factor in (("shipped", 1.0), ("scaled", LATERAL_SCALE)):
            base = base_scenario(case, scaled(gains, factor))
            unc = run(base)
            slip = identify_heading(unc, base, IDENTIFY_FROM)
            ident = run(with_belief(base, slip))
            out["cases"][case][label] = {"uncompensated": summary(unc), "identified": summary(ident), "slip": slip,
                                         "result": ident}
            if label == "scaled":
                online = run(base_scenario(case, scaled(gains, factor), "online"))
                out["cases"][case]["online scaled"] = summary(online)
            say(f"{case}, k2 x {factor:g}: identified sigma(theta) "
                f"{1e3 * out['cases'][case][label]['identified']['ss_offpath_peak']:.1f} mm")
    case = CASES[0]
    belief = out["cases"][case]["scaled"]["slip"]
    out["sweep"] = {f: summary(run(with_belief(base_scenario(case, scaled(gains, f)), belief))) for f in K2_SWEEP}
    say("k2 sweep on the sloped circle")
    lap = lap_time(base_scenario(case, gains))
    out["lap"] = lap
    out["long"] = {}
    for label, factor in (("shipped", 1.0), ("scaled", LATERAL_SCALE)):
        slip = out["cases"][case][label]["slip"]
        r = run(with_belief(base_scenario(case, scaled(gains, factor)), slip).with_(duration=LONG_RUN))
        out["long"][label] = {"result": r, "after_first_lap": after_first_lap(r, lap),
                              "frequency": dominant_frequency(r, r.t >= lap)}
    r = out["cases"][case]["shipped"]["result"]
    out["oscillation_hz"] = dominant_frequency(r, steady(r))
    say(f"{LONG_RUN:g} s runs on the sloped circle")
    return out


def _mm(x):
    return f"{1e3 * x:.1f}"


def section(study, shipped_k2):
    """Markdown: the table and the computed sentences."""
    lines = ["| case | gains | uncompensated | sigma(theta) identified | online estimate | "
             "identified sigma_0, sigma_cos, sigma_sin, i_L, i_R |", "|---|---|---|---|---|---|"]
    for case, runs in study["cases"].items():
        for label in ("shipped", "scaled"):
            row = runs[label]
            s = row["slip"]
            gains = "shipped" if label == "shipped" else f"k2 x {LATERAL_SCALE:g} ({shipped_k2 * LATERAL_SCALE:.3g})"
            online = _mm(runs["online scaled"]["ss_offpath_peak"]) if label == "scaled" else "see above"
            lines.append(f"| {case} | {gains} | {_mm(row['uncompensated']['ss_offpath_peak'])} | "
                         f"**{_mm(row['identified']['ss_offpath_peak'])}** | {online} | "
                         f"{s['sigma']:+.4f}, {s['sigma_cos']:+.4f}, {s['sigma_sin']:+.4f}, {s['i_L']:+.4f}, "
                         f"{s['i_R']:+.4f} |")
    circle, eight = study["cases"][CASES[0]], study["cases"]["figure_eight_slope10deg"]
    best = circle["scaled"]["identified"]["ss_offpath_peak"]
    long_s, long_k = study["long"]["shipped"], study["long"]["scaled"]
    sweep = "; ".join(f"x {f:g}: {_mm(s['ss_offpath_peak'])} mm" for f, s in study["sweep"].items())
    verdict = "met" if best <= TARGET else "missed"
    text = f"""Steady peak off-path error over the last third of 40 s, mm. *sigma(theta) identified*: the
uncompensated run's log (after the start) fitted with the heading model sigma_0 + sigma_cos cos theta +
sigma_sin sin theta, signed i_L, i_R and the effective track {EFFECTIVE_CHI:g} b held
(`tuning.slip_identification.identify_slip`, `sigma_model = "heading"`), then told to the controller
(`estimate.mode = "exact"`, the `[slip] heading` terms at the measured heading); one identification, no
iteration. *online estimate*: the `*_online.toml` file with the same scaled gain.

{chr(10).join(lines)}

- **5 m circle on 10 deg: {_mm(best)} mm with sigma(theta) identified and k2 x {LATERAL_SCALE:g}
  (target <= {_mm(TARGET)} mm: {verdict}).** Over every heading ({LONG_RUN:g} s run, peak after the first
  {study['lap']:.1f} s lap): {_mm(long_k['after_first_lap'])} mm. With the shipped gains the same
  identification leaves {_mm(circle['shipped']['identified']['ss_offpath_peak'])} mm
  ({_mm(long_s['after_first_lap'])} mm over every heading): their error is an oscillation at
  {study['oscillation_hz']:.2f} Hz ({long_s['frequency']:.2f} Hz over the long run, in bursts on part of each lap:
  the 40 s run's last third falls mostly between them; with k2 x {LATERAL_SCALE:g} the strongest frequency of
  the residual is {long_k['frequency']:.2f} Hz), which a slip belief, a feed-forward term, cannot remove. The lateral gain sets it (the belief fixed, identified at k2 x {LATERAL_SCALE:g}): {sweep}.
- Why the gain, a likely mechanism not proven here: turning on a slope moves the point the chassis pivots
  about (the load shifts downhill), so on part of the lap a yaw correction first pushes the robot sideways the
  wrong way, which bounds the lateral bandwidth; the kinematic tuning plant has no such effect, so the tuner's
  k2 is too high for this robot. A user with such a robot lowers k2 and
  identifies sigma(theta) from a lap of its own log (`python tuning/identify.py LOG --sigma-model heading`).
- **The figure-eight on 10 deg is not helped:** {_mm(eight['shipped']['identified']['ss_offpath_peak'])} mm with
  sigma(theta) identified and the shipped k2, {_mm(eight['scaled']['identified']['ss_offpath_peak'])} mm with
  k2 x {LATERAL_SCALE:g} (uncompensated {_mm(eight['shipped']['uncompensated']['ss_offpath_peak'])} and
  {_mm(eight['scaled']['uncompensated']['ss_offpath_peak'])} mm); its error is not a heading-dependent offset.
- **The online estimate does not get there** ({_mm(circle['online scaled']['ss_offpath_peak'])} mm with the
  scaled gain): it estimates one sigma, and the sigma the plant shows each period swings with the heading
  and the yaw; an online estimate of sigma(theta) is not built."""
    return text


def figure(study, path, save):
    """Off-path error of the long sloped-circle runs and the k2 sweep: ``save(fig, path)``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.6), gridspec_kw={"width_ratios": [2, 1]})
    for label, style, name in (("shipped", "C0-", "shipped gains"),
                               ("scaled", "C3-", f"k2 x {LATERAL_SCALE:g}")):
        r = study["long"][label]["result"]
        a1.plot(r.t, 1e3 * off_path(r), style, lw=0.8, label=f"{name}, sigma(theta) identified")
    a1.axhspan(-1e3 * TARGET, 1e3 * TARGET, color="0.9", label="target band")
    a1.set(xlabel="t (s)", ylabel="off-path (mm)", title="5 m circle on 10 deg (physics plant)", ylim=(-130, 130))
    a1.legend(fontsize=7, loc="upper right")
    factors = list(study["sweep"])
    a2.plot(factors, [1e3 * study["sweep"][f]["ss_offpath_peak"] for f in factors], "o-")
    a2.axhline(1e3 * TARGET, color="C3", lw=0.8, ls="--", label="target")
    a2.set(xlabel="k2 / shipped k2 (-)", ylabel="steady peak off-path (mm)", title="lateral gain, belief fixed",
           yscale="log")
    a2.legend(fontsize=7)
    fig.tight_layout()
    save(fig, path)
