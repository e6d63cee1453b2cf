"""The speed plan's rollover limit on the physics plant: one sloped circle at its nominal speed and on a speed
plan that bounds the load-transfer ratio, the largest measured load-transfer ratio of each run.

``python -m verify.physics.rollover_study [--out DIR] [--tables-only]`` runs the two scenario files
(`NOMINAL`, `PLANNED`: about 10 s each), keeps their numbers and traces in ``rollover.json`` and writes
``rollover.md`` and ``rollover.png`` (load-transfer ratio and reference speed against the position along the
path) from it, in ``verify/physics/generated/`` by default.

The load-transfer ratio LTR = (N_right - N_left) / (N_right + N_left) is the plant's (`Robot.load_transfer_ratio`,
the tyres' normal forces at the start of each 10 ms period, logged as ``ltr`` by `verify.physics.closed_loop.run`);
1 in a period: one side's wheels carry nothing. Measured over the steady part (t >= `START`: before it the
chassis settles onto the slope from the level start), as the peak of its `WINDOW` mean and the peak of single
periods. The point-mass LTR (`verify.sim.speed_plan.point_mass_ltr`) is what the plan bounds, of each reference.

Examples
--------
>>> window_mean(np.array([0.0, 1.0, 2.0, 3.0, 4.0]), 3).tolist()
[1.0, 2.0, 3.0]
>>> path_position(np.array([0.0, 1.0, 2.0]), np.array([1.0, 1.0, 3.0])).tolist()
[0.0, 1.0, 3.0]
"""
import argparse
import sys
from pathlib import Path

import numpy as np

from common import cli
from common.files import check_writable, json_text, read_json, save_png, write_atomic
from verify.sim.scenario import load_scenario
from verify.sim.speed_plan import plan_scenario, point_mass_ltr

from .closed_loop import run
from .report_runs import off_path, shipped_gains

HERE = Path(__file__).resolve().parent
OUT = HERE / "generated"
NOMINAL = HERE / "scenarios" / "rollover_circle3m_slope10deg_imu.toml"
PLANNED = HERE / "scenarios" / "rollover_circle3m_slope10deg_imu_planned.toml"
RUNS = ("nominal", "planned")
START = 5.0
"""s: the steady part starts here (the chassis rolls onto its springs from the level start until about 4 s)."""
WINDOW = 0.5
"""s: the window of the mean LTR (a side's load over 0.75 m of path at 1.5 m/s)."""
UNLOADED = 0.99
"""|LTR| at or above this in a period: one side's wheels carry (nearly) nothing."""
KEEP_EVERY = 10
"""Every how many periods the JSON keeps of a trace (0.1 s)."""


def window_mean(values, n):
    """Means of every ``n`` consecutive values (``len(values) - n + 1`` of them)."""
    return np.convolve(values, np.ones(n) / n, mode="valid")


def path_position(t, v):
    """The position along the path (m) of a reference moving at ``v`` (m/s) at times ``t`` (trapezoids)."""
    return np.concatenate([[0.0], np.cumsum(np.diff(t) * (v[1:] + v[:-1]) / 2)])


def scenarios():
    """(nominal, planned) scenarios, shipped gains."""
    return tuple(load_scenario(p).with_(controller={"gains": shipped_gains()}) for p in (NOMINAL, PLANNED))


def point_mass(planned):
    """The plan of ``planned`` and the point-mass LTR along its path at the nominal and the planned speeds."""
    plan = plan_scenario(planned, planned.trajectory.plan)
    path, ground, vehicle = plan.path, planned.ground, planned.vehicle
    return plan, {"nominal": point_mass_ltr(path, vehicle, ground, path.v_nom),
                  "planned": point_mass_ltr(path, vehicle, ground, plan.v)}


def measure(scenario):
    """(numbers, trace) of one run: measured LTR, off-path, time and path covered."""
    log = {}
    result = run(scenario, log=log)
    t, ltr = result.t, np.abs(log["ltr"])
    n = int(round(WINDOW * scenario.controller.rate_hz))
    mean = window_mean(ltr, n)
    centre = window_mean(t, n)
    steady, steady_mean = t >= START, t[:mean.size] >= START  # whole windows in the steady part
    e = np.abs(off_path(result))
    s = path_position(t, result.vd[0])
    numbers = {"ltr_window_peak": float(np.max(mean[steady_mean])),
               "ltr_window_peak_s": float(np.interp(centre[steady_mean][np.argmax(mean[steady_mean])], t, s)),
               "ltr_period_peak": float(np.max(ltr[steady])),
               "unloaded_periods": int(np.sum(ltr[steady] >= UNLOADED)), "steady_periods": int(np.sum(steady)),
               "ss_offpath_peak": float(np.max(e[steady])), "max_offpath": float(np.max(e)),
               "duration": float(t[-1]), "path_covered": float(s[-1]),
               "min_speed": float(np.min(result.vd[0])), "max_speed": float(np.max(result.vd[0]))}
    keep = slice(None, None, KEEP_EVERY)
    trace = {"s": s[keep].tolist(), "vd": result.vd[0][keep].tolist(),
             "s_mean": np.interp(centre, t, s)[keep].tolist(), "ltr_mean": mean[keep].tolist(),
             "s_start": float(np.interp(START, t, s)),
             "s_unloaded": s[steady][ltr[steady] >= UNLOADED].tolist()}
    return numbers, trace


def collect():
    """Everything the table and figure show: both runs, the plan and the point-mass LTR of each reference."""
    nominal, planned = scenarios()
    plan, pm = point_mass(planned)
    settings = plan.settings
    data = {"ltr_max": settings.ltr_max, "accel_limit": settings.accel_limit, "plan_time": plan.time,
            "nominal_time": plan.nominal_time,
            "path_length": float(plan.path.s[-1]), "rollover_active": plan.active_text("rollover"),
            "plan_min_speed": float(np.min(plan.v)),
            "point_mass": {"s": plan.path.s.tolist(), **{k: v.tolist() for k, v in pm.items()}},
            "point_mass_peak": {k: float(np.max(v)) for k, v in pm.items()},
            "scenarios": {"nominal": NOMINAL.name, "planned": PLANNED.name}, "results": {}, "traces": {}}
    for name, scenario in zip(RUNS, (nominal, planned)):
        data["results"][name], data["traces"][name] = measure(scenario)
        print(f"{name}: LTR {data['results'][name]['ltr_window_peak']:.3f} ({WINDOW:g} s mean peak)",
              file=sys.stderr, flush=True)
    return data


def table(data):
    """The Markdown report."""
    r = data["results"]
    row = lambda label, fmt, key: f"| {label} | " + " | ".join(fmt(r[k][key]) for k in RUNS) + " |"
    unloaded = lambda x: f"{x['unloaded_periods']} of {x['steady_periods']}"
    pm = data["point_mass_peak"]
    ratio = lambda k: r[k]["ltr_window_peak"] / np.interp(r[k]["ltr_window_peak_s"], data["point_mass"]["s"],
                                                          data["point_mass"][k])
    lines = ["# The speed plan's rollover limit on the physics plant", "",
             "Generated by `python -m verify.physics.rollover_study`. The default robot (centre of mass 0.72 m up on "
             "a 1 m track, 300 kg) on a 3 m circle at 1.5 m/s on a 10 deg slope, friction 0.8, the field loop "
             f"(`estimate.mode = \"imu\"`), shipped gains, 100 Hz: `{data['scenarios']['nominal']}` at the nominal "
             f"speed, `{data['scenarios']['planned']}` on a speed plan with LTR_max {data['ltr_max']:g} and a "
             f"{data['accel_limit']:g} m/s^2 drive limit over the same {data['path_length']:.1f} m of path (2.5 laps). "
             f"The plan slows to "
             f"{data['plan_min_speed']:.2f} m/s where the slope and the turn load the downhill side together "
             f"(rollover active over {data['rollover_active']}), traversal {data['plan_time']:.2f} s against "
             f"{data['nominal_time']:g} s ({data['plan_time'] / data['nominal_time']:.3f}x).", "",
             "| | nominal | planned |", "|---|---|---|",
             f"| point-mass LTR of the reference, peak (what the plan bounds) | {pm['nominal']:.3f} | "
             f"{pm['planned']:.3f} |",
             row(f"measured LTR, peak of the {WINDOW:g} s mean", "{:.3f}".format, "ltr_window_peak"),
             row("  at path position (m)", "{:.1f}".format, "ltr_window_peak_s"),
             "|  over the point-mass LTR there | " + " | ".join(f"{ratio(k):.2f}" for k in RUNS) + " |",
             row("measured LTR, peak of single 10 ms periods", "{:.3f}".format, "ltr_period_peak"),
             f"| periods with a side unloaded (LTR >= {UNLOADED:g}) | "
             + " | ".join(unloaded(r[k]) for k in RUNS) + " |",
             row("off-path peak, steady part (mm)", lambda x: f"{1e3 * x:.1f}", "ss_offpath_peak"),
             row("off-path peak, whole run (mm)", lambda x: f"{1e3 * x:.1f}", "max_offpath"),
             row("run time (s)", "{:.2f}".format, "duration"),
             row("path covered (m)", "{:.2f}".format, "path_covered"), "",
             f"Measured over the steady part, t >= {START:g} s (before it the chassis rolls onto its springs from the "
             "level start). LTR = (N_right - N_left) / (N_right + N_left) of the tyres' normal forces, sampled at the "
             "start of each period, as a magnitude. The point mass is rigid: the plant's sprung chassis rolls "
             "outwards under the load and reads more, and the skid-steer's scrub unloads single periods on the light "
             "side. Machine: 2 shared cores; the "
             "numbers are deterministic, the run times are not.", ""]
    return "\n".join(lines)


def figure(data, path):
    """LTR (window mean, point mass) and reference speed against the position along the path, both runs."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, av) = plt.subplots(2, 1, figsize=(8, 5), sharex=True, gridspec_kw={"height_ratios": (2, 1)})
    pm = data["point_mass"]
    for name, colour in zip(RUNS, ("C3", "C0")):
        tr = data["traces"][name]
        ax.plot(tr["s_mean"], tr["ltr_mean"], f"{colour}-", lw=1.2, label=f"{name}: measured, {WINDOW:g} s mean")
        ax.plot(pm["s"], pm[name], f"{colour}--", lw=1, label=f"{name}: point mass")
        if tr["s_unloaded"]:
            ax.plot(tr["s_unloaded"], np.full(len(tr["s_unloaded"]), 1.03), f"{colour}|", ms=8,
                    label=f"{name}: a 10 ms period with a side unloaded")
        av.plot(tr["s"], tr["vd"], f"{colour}-", lw=1.2, label=name)
    ax.axhline(data["ltr_max"], color="k", lw=0.8, ls=":", label=f"LTR_max {data['ltr_max']:g}")
    start = max(data["traces"][k]["s_start"] for k in RUNS)
    for a in (ax, av):
        a.axvspan(0.0, start, color="0.92", lw=0)
    ax.set_ylim(0.0, 1.08)
    ax.set_ylabel("|load-transfer ratio| (-)")
    ax.set_title("3 m circle at 1.5 m/s on 10 deg, physics plant (grey: start, not measured)", fontsize=9)
    ax.legend(fontsize=7, ncol=2, loc="upper center", bbox_to_anchor=(0.5, 0.95))
    av.set_ylabel("reference speed (m/s)")
    av.set_xlabel("position along the path (m)")
    av.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    save_png(fig, path)


def main(argv=None):
    """Run both scenarios (unless ``--tables-only``), write the JSON, the table and the figure."""
    parser = argparse.ArgumentParser(description=cli.description(__doc__))
    parser.add_argument("--tables-only", action="store_true", help="only rewrite the table and figure from the JSON")
    parser.add_argument("--out", type=Path, default=OUT, help="output folder (default verify/physics/generated)")
    args = cli.parse_args(parser, argv)
    store = args.out / "rollover.json"
    for name in ("rollover.json", "rollover.md", "rollover.png"):  # before the runs, not after them
        check_writable(args.out / name)
    if args.tables_only:
        data = read_json(store)
    else:
        data = collect()
        write_atomic(store, json_text(data).encode())
    write_atomic(args.out / "rollover.md", table(data).encode())
    figure(data, args.out / "rollover.png")
    return 0


if __name__ == "__main__":
    raise SystemExit(cli.run(main))
