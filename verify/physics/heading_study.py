"""Sloped turns on the physics plant: the numbers and the figure of the heading-dependent sigma study.

On a side slope the robot's lateral slip follows its heading (the downhill force turns with the
robot), so one constant sigma cannot compensate a turn. The report's plan (``verify/physics/report.toml``,
groups "sloped turns", "lateral gain", "sloped turns, long") identifies
sigma(theta) = sigma_0 + sigma_cos cos(theta) + sigma_sin sin(theta) (and signed i_L, i_R) from each
turning case's uncompensated run (`verify.campaign.plan.identify`, the effective track held), tells it to
the controller, and runs it with the shipped gains and with the lateral gain k2 scaled; on the sloped
circle it also sweeps k2 with one belief and runs a long run whose peak after the first lap covers every
heading (the last third of a 40 s run covers less than half a lap of the 5 m circle). This module reads
those runs: `lap_time`, `after_first_lap`, `dominant_frequency` and `figure`.
"""
import math

import numpy as np

from .report_runs import off_path

TARGET = 5e-3
"""m: the sloped circle's target, steady peak off-path error."""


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


def figure(long, sweep, scale, path, save):
    """Off-path error of the long sloped-circle runs (``long``: {"shipped", "scaled"}: result) and the k2 sweep
    (``sweep``: [{factor, ss_offpath_peak}]), k2 scaled by ``scale`` in the second: ``save(fig, path)``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.6), gridspec_kw={"width_ratios": [2, 1]})
    for label, style, name in (("shipped", "C0-", "shipped gains"),
                               ("scaled", "C3-", f"k2 x {scale:g}")):
        r = long[label]
        a1.plot(r.t, 1e3 * off_path(r), style, lw=0.8, label=f"{name}, sigma(theta) identified")
    a1.axhspan(-1e3 * TARGET, 1e3 * TARGET, color="0.9", label="target band")
    a1.set(xlabel="t (s)", ylabel="off-path (mm)", title="5 m circle on 10 deg (physics plant)", ylim=(-130, 130))
    a1.legend(fontsize=7, loc="upper right")
    a2.plot([s["factor"] for s in sweep], [1e3 * s["ss_offpath_peak"] for s in sweep], "o-")
    a2.axhline(1e3 * TARGET, color="C3", lw=0.8, ls="--", label="target")
    a2.set(xlabel="k2 / shipped k2 (-)", ylabel="steady peak off-path (mm)", title="lateral gain, belief fixed",
           yscale="log")
    a2.legend(fontsize=7)
    fig.tight_layout()
    save(fig, path)
