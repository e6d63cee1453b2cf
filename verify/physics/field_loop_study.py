"""The field loop's targets on the physics plant: each case with ``estimate.mode = "imu"`` against the
same case uncompensated, shipped gains, 100 Hz, 40 s, peak off-path over the last third.

``python -m verify.physics.field_loop_study [CASE ...]`` runs the named cases (default: all, about
26 runs of 5-70 s each), keeps their numbers in ``verify/physics/generated/field_loop.json`` and
writes ``field_loop.md`` and ``field_loop_circle.png`` (off-path against time on the 10 deg circle)
from it. A case is a scenario stem of ``verify/physics/scenarios/`` (``{stem}_imu.toml`` and
``{stem}_uncompensated.toml``) with changes applied to both (friction, slope, noise).

Examples
--------
>>> [c.name for c in CASES][:2]
['contour10', 'contour10_mu04']
>>> scenarios(CASE_BY_NAME["circle15_mu06"])[0].ground.slope_deg
15.0
"""
import argparse
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from common import cli
from common.errors import UserError
from common.files import json_text, read_json, save_png, write_atomic
from verify.sim.scenario import load_scenario

from .closed_loop import run
from .report_runs import SLIP_WINDOW, off_path, shipped_gains, steady, summary

HERE = Path(__file__).resolve().parent
SCENARIOS = HERE / "scenarios"
OUT = HERE / "generated"
FIGURE_CASE = "circle10"
FIGURE_RATE = 10.0
"""Samples per second kept of the figure case's off-path (Hz)."""


@dataclass(frozen=True)
class Case:
    name: str
    stem: str
    label: str
    target: str
    changes: dict = field(default_factory=dict)
    port: str = ""
    field_changes: dict = field(default_factory=dict)
    """Changes for the field loop's run only (e.g. its pose filter, which the uncompensated loop has not)."""
    """What a NumPy port of the same loop measured on the same case (the estimator's reference)."""


NOISE = {"simulation": {"noise_std": 0.002, "heading_noise_std": math.radians(0.2)}, "physics": {"imu_noise_deg": 0.5}}
POSE_FILTER = {"estimate": {"pose_filter": {"position_gain": 0.2, "heading_gain": 0.5}}}
"""The field loop's pose filter on the noisy case (`derivations.pose_filter`)."""
CASES = (
    Case("contour10", "contour_10deg", "contour line 10 deg, mu 0.8", "<= 1 mm", port="0.02 mm"),
    Case("contour10_mu04", "contour_10deg", "contour line 10 deg, mu 0.4", "<= 1 mm", {"ground": {"friction": 0.4}},
         port="0.01 mm"),
    Case("contour15", "contour_15deg", "contour line 15 deg, mu 0.8", "<= 1 mm", port="0.04 mm"),
    Case("contour15_mu04", "contour_15deg", "contour line 15 deg, mu 0.4", "<= 1 mm", {"ground": {"friction": 0.4}},
         port="0.04 mm"),
    Case("circle_flat", "circle5m_flat", "flat 5 m circle", "<= 1 mm", port="0.00 mm"),
    Case("circle_flat_from_rest", "circle5m_flat", "flat 5 m circle from rest, reference from rest at 0.5 m/s^2",
         "<= 2 mm", {"physics": {"rolling_start": False}, "trajectory": {"start_accel": 0.5}}),
    Case("circle10", "circle5m_slope10deg", "10 deg 5 m circle, mu 0.8", "<= 5 mm", port="6.13 mm"),
    Case("circle15_mu06", "circle5m_slope10deg", "15 deg 5 m circle, mu 0.6", "<= 10 mm",
         {"ground": {"slope_deg": 15.0, "friction": 0.6}}, port="16.29 mm"),
    Case("figure_eight10", "figure_eight_slope10deg", "10 deg figure-eight", "<= 30 mm", port="198.03 mm"),
    Case("circle10_noisy", "circle5m_slope10deg", "10 deg circle, 2 mm / 0.2 deg pose, 0.5 deg IMU noise, "
         "pose filter 0.2 / 0.5", "<= 8 mm", NOISE, port="8.61 mm (with a pose predictor)", field_changes=POSE_FILTER),
    Case("circle10_noisy_unfiltered", "circle5m_slope10deg",
         "10 deg circle, 2 mm / 0.2 deg pose, 0.5 deg IMU noise, no pose filter", "<= 8 mm", NOISE),
    Case("standing_start15_mu04", "standing_start_15deg_mu04", "standing start 15 deg, mu 0.4, step reference",
         "<= 0.2 m, slip <= 10 %", port="2.529 m"),
    Case("standing_start15_mu04_soft", "standing_start_15deg_mu04",
         "standing start 15 deg, mu 0.4, reference from rest at 0.2 m/s^2", "<= 0.2 m, slip <= 10 %",
         {"trajectory": {"start_accel": 0.2}}, port="0.128 m"),  # its slip was read pointwise, not comparable
    Case("standing_start15_mu04_planned", "standing_start_15deg_mu04_planned",
         "standing start 15 deg, mu 0.4, speed plan (eta 0.7), no turn limit or ramp in the file",
         "<= 0.1 m, slip <= 10 %"),
)
CASE_BY_NAME = {c.name: c for c in CASES}
VARIANTS = ("imu", "uncompensated")


def scenarios(case):
    """(imu, uncompensated) scenarios of a case, shipped gains."""
    out = []
    for variant in VARIANTS:
        s = load_scenario(SCENARIOS / f"{case.stem}_{variant}.toml")
        s = s.with_(controller={"gains": shipped_gains()}, **case.changes)
        out.append(s.with_(**case.field_changes) if variant == "imu" and case.field_changes else s)
    return tuple(out)


def measure(scenario):
    """(numbers, off-path samples) of one run."""
    log = {}
    result = run(scenario, log=log)
    out = summary(result, log)
    keep = {k: out[k] for k in ("ss_offpath_peak", "max_offpath", "max_wheel_slip", "singular_steps",
                                "recovering_steps", "ramped_steps")}
    keep["error_codes"] = int(np.sum(log["codes"] != 0) + np.sum(log["estimator_codes"] != 0))
    if "track_scale" in log:
        keep.update(track_scale_end=float(log["track_scale"][-1]), sigma_end=float(result.sigma_est[0, -1]),
                    aid_engaged_steps=int(np.sum(log["aid_engaged"])),
                    turn_limited_steps=int(np.sum(log["turn_limited"])))
    every = max(1, int(round(scenario.controller.rate_hz / FIGURE_RATE)))
    trace = {"t": result.t[::every].tolist(), "off_path": off_path(result)[::every].tolist(),
             "steady_from": float(result.t[steady(result)][0])}
    return keep, trace


def _mm(x):
    return f"{1e3 * x:.2f} mm" if x < 0.1 else f"{x:.3f} m"


def table(results):
    """The Markdown report of the measured cases."""
    lines = ["# The field loop on the physics plant", "",
             "Generated by `python -m verify.physics.field_loop_study`. Peak off-path over the last third of 40 s, "
             "shipped gains, 100 Hz. `imu`: `estimate.mode = \"imu\"` (the generated C IMU slope estimator with the "
             "calibrated prior, the look-ahead gain schedule, the aid rule, recovery blend); `uncompensated`: the "
             "same case's `*_uncompensated.toml`. *Port*: a NumPy port of the same loop (NumPy estimator, same "
             "prior; on the noisy case a Python prototype of the pose filter), measured earlier.", "",
             "| case | target | imu | uncompensated | port | imu: chi end, aid steps, codes |",
             "|---|---|---|---|---|---|"]
    for case in CASES:
        if case.name not in results:
            continue
        imu, unc = results[case.name]["imu"], results[case.name]["uncompensated"]
        start = case.name.startswith("standing")
        cell = lambda r: (f"{_mm(r['max_offpath'])} peak, slip {100 * r['max_wheel_slip']:.1f} %" if start
                          else _mm(r["ss_offpath_peak"]))
        lines.append(f"| {case.label} | {case.target} | {cell(imu)} | {cell(unc)} | {case.port} | "
                     f"{imu['track_scale_end']:.2f}, {imu['aid_engaged_steps']}, {imu['error_codes']} |")
    lines += ["", "Standing starts: the peak off-path over the whole run. "
              "Slip: the fastest wheel's, distance-based (`verify.physics.report_runs.wheel_slip`: the largest "
              f"share of {SLIP_WINDOW:g} m of a wheel's travel the body did not cover), whole run. The field loop's "
              "aid rule engages its own turn limit and ramp at a standing start; the uncompensated loop has neither. "
              "Machine: 2 shared cores; the numbers are deterministic (seeded noise), the run times are not.", ""]
    return "\n".join(lines)


def figure(traces, path):
    """Off-path against time of the figure case, imu and uncompensated."""

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 3.2))
    for variant, style in zip(VARIANTS, ("C3-", "C0-")):
        tr = traces[variant]
        ax.plot(tr["t"], 1e3 * np.asarray(tr["off_path"]), style, lw=1, label=variant)
    ax.axvspan(traces["imu"]["steady_from"], traces["imu"]["t"][-1], color="0.92", label="last third")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("off-path (mm)")
    ax.set_title(CASE_BY_NAME[FIGURE_CASE].label, fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    save_png(fig, path)


def main(argv=None):
    """Run the named cases (default all), update the JSON, write the table and figure."""
    parser = argparse.ArgumentParser(description=cli.description(__doc__))
    parser.add_argument("cases", nargs="*", help=f"case names (default all): {', '.join(CASE_BY_NAME)}")
    parser.add_argument("--tables-only", action="store_true", help="only rewrite the table and figure from the JSON")
    parser.add_argument("--out", type=Path, default=OUT, help="output folder (default verify/physics/generated)")
    args = cli.parse_args(parser, argv)
    unknown = [c for c in args.cases if c not in CASE_BY_NAME]
    if unknown:
        raise UserError(f"field_loop_study: unknown case {unknown[0]!r} (one of {', '.join(CASE_BY_NAME)})")
    store = args.out / "field_loop.json"
    data = read_json(store) if store.exists() else {"results": {}, "traces": {}}
    for name in [] if args.tables_only else args.cases or list(CASE_BY_NAME):
        for variant, s in zip(VARIANTS, scenarios(CASE_BY_NAME[name])):
            numbers, trace = measure(s)
            data["results"].setdefault(name, {})[variant] = numbers
            if name == FIGURE_CASE:
                data["traces"][variant] = trace
            print(f"{name} {variant}: {_mm(numbers['ss_offpath_peak'])}", file=sys.stderr, flush=True)
        write_atomic(store, json_text(data).encode())
    results = {k: v for k, v in data["results"].items() if set(v) == set(VARIANTS)}
    write_atomic(args.out / "field_loop.md", table(results).encode())
    if set(data["traces"]) == set(VARIANTS):
        figure(data["traces"], args.out / "field_loop_circle.png")
    return 0


if __name__ == "__main__":
    raise SystemExit(cli.run(main))
