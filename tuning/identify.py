"""Estimate the slip (sigma, i_L, i_R) of a logged run and write a scenario file the tuner can use.

``python tuning/identify.py LOG.csv [--out scenario.toml] [--windows N]``: LOG.csv has a header
row with the columns t, x, y, theta, omega_L, omega_R (s, m, m, rad, rad/s, rad/s; "θ", "ω_L",
"ω_R" are accepted too). The estimate is the convex least-squares fit of
`tuning.slip_identification`, with bootstrap standard errors; the scenario written is the
template's (default: the paper's circle) with the identified slip as its true slip, known to the
controller.

``python tuning/identify.py --example`` simulates a noisy log with known slip
(`verify.sim.simulate`), writes it to build/identify_example/, identifies it and prints the truth
beside the estimate.
"""
import argparse
import math
import sys
from pathlib import Path

if __name__ == "__main__" and not __package__:
    # Run as `python tuning/<script>.py`: import the checkout this file sits in (not the tuning/
    # folder itself, nor another tree an editable install may point at).
    sys.path[0] = str(Path(__file__).resolve().parents[1])
import derivations  # noqa: E402,F401 (first: a Python without the project's packages stops with one line)

import numpy as np

from derivations.atomic_write import check_writable, write_atomic
from derivations import cli
from derivations.cli import UserError, run
from derivations.validate import option
from tuning.slip_identification import identify_slip
from verify.sim.scenario import dump_scenario, load_scenario, parse_scenario
from verify.sim.simulate import simulate
from verify.sim.run_log import read_log, write_log
from verify.sim.slip_profiles import Profile

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_TEMPLATE = ROOT / "tuning" / "scenarios" / "targets" / "paper_circle_noslip.toml"
EXAMPLE_DIR = ROOT / "build" / "identify_example"


def _write(path, text):
    try:
        write_atomic(path, text)
    except OSError as err:
        raise UserError(f"{path}: cannot write: {err.strerror or err}") from None


def scenario_text(identification, template, name, vehicle=None):
    """The template scenario with the identified slip as its (known) true slip, as TOML text.

    ``vehicle`` (``wheel_radius``, ``track_width``) replaces the template's, so the scenario
    describes the robot the log came from; the template's wheel-speed limit and rate stay.

    One window gives constant profiles, two windows a step at the window boundary; more windows
    give the time-weighted mean (the windows are listed in the description).
    """

    base = load_scenario(template)
    w = identification.windows
    slip = {}
    for key in ("sigma", "i_L", "i_R"):
        values = [getattr(win, key) for win in w]
        if len(w) == 1:
            slip[key] = Profile("constant", {"value": values[0]})
        elif len(w) == 2:
            slip[key] = Profile("step", {"after": values[1], "before": values[0], "time": w[1].t_start})
        else:
            span = np.array([win.t_end - win.t_start for win in w])
            slip[key] = Profile("constant", {"value": float(np.dot(values, span) / span.sum())})
    windows = "; ".join(f"[{win.t_start:.3g}, {win.t_end:.3g}] s: sigma {win.sigma:.4g} +- {win.sigma_se:.2g}, "
                        f"i_L {win.i_L:.4g} +- {win.i_L_se:.2g}, i_R {win.i_R:.4g} +- {win.i_R_se:.2g}" for win in w)
    if vehicle:
        base = base.with_(vehicle=dict(vehicle))
    scenario = base.with_(name=name, slip=slip, estimate={"mode": "exact", "scale": 1.0, "bias": 0.0, "i_bias": 0.0},
                          description=f"slip identified from a log ({windows}); trajectory from {Path(template).name}")
    return dump_scenario(scenario)


def _report(identification, truth=None):
    header = ["window", "param", "estimate", "std err"] + (["truth", "error"] if truth else [])
    rows = []
    for n, w in enumerate(identification.windows):
        for key in ("sigma", "i_L", "i_R"):
            est, se = getattr(w, key), getattr(w, f"{key}_se")
            row = [f"{n + 1} [{w.t_start:.3g}, {w.t_end:.3g}] s", key, f"{est:.5f}", f"{se:.5f}"]
            if truth:
                tv = truth[n][key]
                row += [f"{tv:.5f}", f"{est - tv:+.5f}"]
            rows.append(row)
    widths = [max(len(str(r[i])) for r in [header] + rows) for i in range(len(header))]
    lines = ["  ".join(str(c).ljust(wd) for c, wd in zip(header, widths)), "  ".join("-" * wd for wd in widths)]
    lines += ["  ".join(str(c).ljust(wd) for c, wd in zip(r, widths)) for r in rows]
    rms = ", ".join(f"{w.residual_rms:.3g}" for w in identification.windows)
    lines.append(f"stride {identification.stride} samples, {identification.bootstrap} bootstrap resamples, "
                 f"residual RMS per window: {rms}")
    return "\n".join(lines)


EXAMPLE_SLIP = {"sigma": {"kind": "step", "before": 0.05, "after": 0.1, "time": 15.0},
                "i_L": {"kind": "constant", "value": 0.08}, "i_R": {"kind": "constant", "value": 0.05}}
EXAMPLE_NOISE = (0.002, 0.002, math.radians(0.2))
"""Log noise of the example: 2 mm on x and y, 0.2 deg on theta (Gaussian, seeded)."""


def simulate_example_log(path, slip=None, duration=30.0, noise=EXAMPLE_NOISE, seed=1, figure_eight=True):
    """Simulate a closed-loop run with known slip and write a noisy log; return the truth table.

    The run is a figure-eight (its changing curvature separates i_L from i_R) tracked by the
    exact law; the log holds the true pose plus Gaussian noise and the applied wheel speeds.
    """

    slip = slip or EXAMPLE_SLIP
    trajectory = {"kind": "figure_eight", "size": 2.5, "omega": 0.4} if figure_eight else {"kind": "circle"}
    scenario = parse_scenario({"name": "identify_example", "duration": duration, "trajectory": trajectory,
                               "initial_pose": {"x": 0.0, "y": 0.0, "theta_deg": 45.0},
                               "controller": {"variant": "exact", "reaching": "tanh"}, "slip": slip,
                               "estimate": {"mode": "exact"}})
    [(batch, j)] = simulate([scenario])
    rng = np.random.default_rng(seed)
    n = len(batch.t)
    pose = [batch.x[j], batch.y[j], batch.theta[j]]
    noisy = [p + s * rng.standard_normal(n) for p, s in zip(pose, noise)]
    write_log(path, batch.t, *noisy, batch.wl[j], batch.wr[j])
    return scenario


def _truth(scenario, identification):
    """Time-averaged true slip over each window."""
    out = []
    for w in identification.windows:
        t = np.linspace(w.t_start, w.t_end, 2001)
        out.append({k: float(np.mean(scenario.slip[k](t, scenario.duration))) for k in ("sigma", "i_L", "i_R")})
    return out


def parse_args(argv):
    p = argparse.ArgumentParser(prog="python tuning/identify.py", description=__doc__.splitlines()[0])
    p.add_argument("log", nargs="?", help="log CSV (t, x, y, theta, omega_L, omega_R)")
    p.add_argument("--example", action="store_true", help="simulate a noisy log with known slip and identify it")
    p.add_argument("--out", help="scenario TOML to write (default: beside the log, <log>_slip.toml)")
    p.add_argument("--template", default=str(DEFAULT_TEMPLATE), help="scenario whose trajectory etc. are kept")
    p.add_argument("--name", help="scenario name (default: from the log file name)")
    p.add_argument("--windows", type=option(integer=True, low=1), help="piecewise-constant windows (default 1; example 2)")
    p.add_argument("--stride", type=option(integer=True, low=1), help="samples per difference equation (default ~0.1 s)")
    p.add_argument("--wheel-radius", type=option(low=0, low_open=True),
                   help="R_c (m; default: the template's vehicle.wheel_radius)")
    p.add_argument("--track-width", type=option(low=0, low_open=True),
                   help="b_w (m; default: the template's vehicle.track_width)")
    p.add_argument("--bootstrap", type=option(integer=True, low=0), default=100,
                   help="bootstrap resamples for the standard errors")
    p.add_argument("--seed", type=option(integer=True, low=0), default=0, help="bootstrap seed")
    return cli.parse_args(p, argv)


def main(argv=None):
    args = parse_args(argv)
    if args.example and args.log is not None:
        raise UserError("give a LOG.csv or --example, not both")
    if not args.example and args.log is None:
        raise UserError("no log given: python tuning/identify.py LOG.csv (columns t, x, y, theta, omega_L, "
                        "omega_R), or --example for a simulated one (see --help)")
    if not Path(args.template).is_file():
        raise UserError(f"{args.template}: no such template scenario")
    template = load_scenario(args.template)  # a bad template fails before the fit
    vehicle = {"wheel_radius": args.wheel_radius if args.wheel_radius is not None else template.vehicle.wheel_radius,
               "track_width": args.track_width if args.track_width is not None else template.vehicle.track_width}
    if args.out is not None:
        check_writable(args.out)
    scenario = None
    if args.example:
        log_path = EXAMPLE_DIR / "log.csv"
        print(f"simulating a noisy log with known slip -> {log_path}", file=sys.stderr)
        scenario = simulate_example_log(log_path)
        windows = args.windows if args.windows is not None else 2
    else:
        log_path = Path(args.log)
        windows = args.windows if args.windows is not None else 1
    data = read_log(log_path)
    ident = identify_slip(data["t"], data["x"], data["y"], data["theta"], data["omega_L"], data["omega_R"],
                          vehicle["wheel_radius"], vehicle["track_width"], args.stride, windows, bootstrap=args.bootstrap,
                          seed=args.seed)
    name = args.name or f"{log_path.stem}_identified"
    out = Path(args.out) if args.out else log_path.with_name(f"{log_path.stem}_slip.toml")
    text = scenario_text(ident, args.template, name, vehicle)
    _write(out, text)
    print(_report(ident, _truth(scenario, ident) if scenario is not None else None))
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(run(main))
