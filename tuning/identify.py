"""Estimate the slip of a logged run (the slip model of `derivations.slip_model`) and write a
scenario file of that run the tuner can use.

``python tuning/identify.py LOG.csv --template ROBOT.toml [--out scenario.toml] [--skip SECONDS]
[--windows N] [--sigma-model auto|constant|heading|creep|full] [--icr-expansion auto|fit|VALUE]``:
LOG.csv has a header row with the columns t, x, y, theta, omega_L, omega_R (s, m, m, rad, rad/s,
rad/s; "θ", "ω_L", "ω_R" are accepted too). The estimate is the fit of `tuning.slip_identification`
(signed i_L, i_R; the ICR expansion chi; sigma as a mean plus heading cos/sin terms and creep
terms) with bootstrap standard errors, by Huber regression in cvxpy (``--fit robust``, the
default: GNSS outliers do not move it) or bounded nonlinear least squares (``--fit
least_squares``); ``auto`` fits what the log excites (heading terms when the heading swept, creep
terms when the speed varied, chi when the wheel-speed ratio varied). The scenario written drives
the log's own path (a line, circle or waypoints fitted to it) from its first pose on the
identified vehicle, with the identified slip as its true slip, known to the controller, and the
template's gains (``--gains FILE``: a gains file's); ``--keep-template-path`` keeps the template's
path instead. The vehicle comes from ``--template`` (a scenario file of your robot) or
``--wheel-radius`` and ``--track-width``; without either it refuses to guess. A log (comma, tab or
semicolon separated) is read whole or refused with one line; ``--drop-nonfinite`` drops rows
holding NaN, ``--sort`` sorts rows by time, each saying how many rows it dropped or moved.

On a sloped ground (a log with the IMU's g_x, g_y, g_z columns, ``--slope-deg``, or a template with
``[slip.model]``) it fits the slip model with inputs instead (`tuning.slope_identification`: the
coefficients of ``--coefficients`` the log separates, gravity from the IMU or the ground's plane) and
writes them as the scenario's ``[slip.model]`` on its ``[ground]`` (with a physics-plant template: as
the prior of the IMU field loop, ``estimate.mode = "imu"``, ``estimate.prior = "model"``).
``--example`` simulates a noisy log with known slip into build/identify_example/ and identifies it.
"""
import argparse
import math
import sys
from pathlib import Path

if __name__ == "__main__" and not __package__:
    # Run as `python tuning/<script>.py`: import the checkout this file sits in (not the tuning/
    # folder itself, nor another tree an editable install may point at).
    sys.path[0] = str(Path(__file__).resolve().parents[1])

# first: a Python without the project's packages stops with one line, before NumPy's traceback
import derivations  # noqa: F401

# isort: split
import numpy as np

from common import cli
from common.cli import run
from common.errors import UserError
from common.files import check_writable, write_atomic
from common.validate import option
from derivations.gains import load_gains
from derivations.slip_model import CHI_MAX, CHI_MIN
from tuning.log_path import fit_path
from tuning.slip_identification import FITS, HEADING_NAMES, SIGMA_MODELS, identify_slip
from tuning.slope_identification import SlopeIdentification, fit_log, slope_report
from verify.sim.ground_slip import PLANE_TERMS
from verify.sim.run_log import read_log, write_log
from verify.sim.scenario import dump_scenario, load_scenario, parse_scenario
from verify.sim.simulate import simulate
from verify.sim.slip_profiles import HeadingSlip, Profile

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_TEMPLATE = ROOT / "tuning" / "scenarios" / "targets" / "paper_circle_noslip.toml"
EXAMPLE_DIR = ROOT / "build" / "identify_example"


def _write(path, text):
    try:
        write_atomic(path, text)
    except OSError as err:
        raise UserError(f"{path}: cannot write: {err.strerror or err}") from None


def scenario_text(identification, template, name, log=None, gains_path=None):
    """A scenario of the logged run with the identified slip as its (known) true slip, as TOML text.

    With ``log`` (the dict of `read_log` after any skipped start) the scenario drives the log's
    own path (`tuning.log_path.fit_path`: line, circle or waypoints) from the log's first pose,
    for the log's duration, at the log's sample rate, on the identified vehicle (wheel radius,
    track width, identified chi as the true and the believed effective track) with the template's
    gains (the ones the logged run was driven with) or those of the gains file ``gains_path``;
    the template supplies only what a log cannot tell (law variant, reaching law, wheel-speed
    limit, simulation settings). Without ``log``: the template's path and gains. Keys at their
    defaults are left out of the text (`verify.sim.scenario.dump_scenario`).

    sigma_0 and i: one window gives constant profiles, two windows a step at the window boundary;
    more windows give the time-weighted mean (every window is listed in the description). chi and
    the heading terms: the time-weighted mean over the windows.
    """

    base = load_scenario(template)
    if isinstance(identification, SlopeIdentification):  # the slip model on the ground's plane
        fit = identification
        text = ", ".join(f"{k} {fit.values[k]:.4g} +- {fit.se[k]:.2g}" for k in fit.fitted)
        zero = dict.fromkeys(("sigma", "i_L", "i_R"), Profile("constant", {"value": 0.0}))
        # kinematic: the plant steps the model, the controller believes it; physics: the field loop's prior
        estimate = ({"mode": "imu", "prior": "model"} if base.plant == "physics"
                    else {"mode": "exact", "scale": 1.0, "bias": 0.0, "i_bias": 0.0})
        changes = {"name": name, "slip": {"model": fit.values, "heading": None, "slope": None, **zero},
                   "ground": fit.ground, "estimate": estimate,
                   "vehicle": {"wheel_radius": fit.wheel_radius, "track_width": fit.track_width, "icr_expansion": 1.0}}
        return _path_changes(base, changes, f"slip model on the ground, {text}; the others at the prior", template,
                             log, gains_path)
    w = identification.windows
    span = np.array([win.t_end - win.t_start for win in w])

    def mean(values):
        return float(np.dot(values, span) / span.sum())

    slip = {}
    for key in ("sigma", "i_L", "i_R"):
        values = [getattr(win, key) for win in w]
        if len(w) == 1:
            slip[key] = Profile("constant", {"value": values[0]})
        elif len(w) == 2:
            slip[key] = Profile("step", {"after": values[1], "before": values[0], "time": w[1].t_start - w[0].t_start})
        else:
            slip[key] = Profile("constant", {"value": mean(values)})
    chi = mean([win.chi for win in w])
    heading = HeadingSlip(*(mean([win.heading[k] for win in w]) for k in HEADING_NAMES),
                          identification.settings.get("creep_v0", HeadingSlip().creep_v0))
    windows = "; ".join(_window_text(win, identification) for win in w)
    changes = {"name": name, "slip": slip, "slip_heading": heading,
               "estimate": {"mode": "exact", "scale": 1.0, "bias": 0.0, "i_bias": 0.0, "icr_expansion": chi},
               "vehicle": {"wheel_radius": identification.wheel_radius, "track_width": identification.track_width,
                           "icr_expansion": chi}}
    if base.slip.model is not None:
        changes["slip"] = {**slip, "model": None}
    return _path_changes(base, changes, windows, template, log, gains_path)


def _path_changes(base, changes, windows, template, log, gains_path):
    """The scenario text of ``base`` with ``changes`` and the log's path, start, rate and duration (or the
    template's, without ``log``)."""
    if log is None:
        changes["description"] = f"slip identified from a log ({windows}); trajectory from {Path(template).name}"
        return dump_scenario(base.with_(**changes), defaults=False)
    t = log["t"] - log["t"][0]
    trajectory, path_text = fit_path(t, log["x"], log["y"], log["theta"])
    duration = float(t[-1])
    if getattr(trajectory, "closed", True) is False:
        duration = min(duration, trajectory.period)
    gains = base.controller.gains if gains_path is None else load_gains(gains_path).gains
    rate = float(f"{1.0 / float(np.median(np.diff(t))):.6g}")  # 100.00000000000213 -> 100.0
    changes.update(trajectory=trajectory, duration=duration,
                   initial_pose=(float(log["x"][0]), float(log["y"][0]), float(log["theta"][0])),
                   controller={"rate_hz": rate, "gains": gains},
                   description=f"slip identified from a log ({windows}); path of the log, {path_text}; gains from "
                               f"{Path(gains_path or template).name}")
    return dump_scenario(base.with_(**changes), defaults=False)


def _window_text(win, identification):
    parts = [f"[{win.t_start:.3g}, {win.t_end:.3g}] s"]
    for key in identification.fitted:
        flag = " (at bound)" if key in win.at_bound else ""
        parts.append(f"{key} {win.value(key):.4g} +- {win.se(key):.2g}{flag}")
    return ", ".join(parts)


def _report(identification, truth=None):
    header = ["window", "param", "estimate", "std err"] + (["truth", "error"] if truth else [])
    rows = []
    for n, w in enumerate(identification.windows):
        for key in identification.fitted:
            est, se = w.value(key), w.se(key)
            row = [f"{n + 1} [{w.t_start:.3g}, {w.t_end:.3g}] s", key, f"{est:.5f}",
                   f"{se:.5f}" + (" at bound" if key in w.at_bound else "")]
            if truth:
                tv = truth[n][key]
                row += [f"{tv:.5f}", f"{est - tv:+.5f}"]
            rows.append(row)
    widths = [max(len(str(r[i])) for r in [header] + rows) for i in range(len(header))]
    lines = ["  ".join(str(c).ljust(wd) for c, wd in zip(header, widths)), "  ".join("-" * wd for wd in widths)]
    lines += ["  ".join(str(c).ljust(wd) for c, wd in zip(r, widths)) for r in rows]
    rms = ", ".join(f"{w.residual_rms:.3g}" for w in identification.windows)
    st = identification.settings
    held = "fitted" if st.get("icr_expansion") is None else f"held at {st['icr_expansion']:g}"
    lines.append(f"{st.get('fit', 'least_squares')} fit, sigma model {st.get('sigma_model')}, chi {held}; "
                 f"stride {identification.stride} samples, "
                 f"{identification.bootstrap} bootstrap resamples, residual RMS per window: {rms}")
    return "\n".join(lines)


def choose_sigma_model(data, wheel_radius):
    """The sigma terms a log identifies (``auto``: heading terms if the heading swept, creep terms if the
    speed varied) and whether chi can be told from the longitudinal slip.

    Returns
    -------
    sigma_model : str
        A key of `tuning.slip_identification.SIGMA_MODELS`.
    fit_chi : bool
        True when the wheel-speed ratio varied (the turn rate is not tied to one speed ratio).
    """
    theta = np.unwrap(data["theta"])
    spread = 1.0 - abs(np.mean(np.exp(1j * theta)))  # 0: one heading, 1: all headings evenly
    wl, wr = data["omega_L"], data["omega_R"]
    v = wheel_radius * (wl + wr) / 2
    moving = np.abs(v) > 0.05
    heading = spread > 0.1
    creep = bool(moving.any()) and np.percentile(np.abs(v[moving]), 90) > 1.5 * np.percentile(np.abs(v[moving]), 10)
    model = {(False, False): "constant", (True, False): "heading", (False, True): "creep", (True, True): "full"}
    ratio = (wr - wl)[moving] / np.where(np.abs(wr + wl) > 0, wr + wl, 1.0)[moving]
    fit_chi = bool(moving.any()) and float(np.std(ratio)) > 0.02
    return model[(heading, bool(creep))], fit_chi


EXAMPLE_SLIP = {"sigma": {"kind": "step", "before": 0.05, "after": 0.1, "time": 15.0},
                "i_L": {"kind": "constant", "value": 0.08}, "i_R": {"kind": "constant", "value": 0.05}}
EXAMPLE_NOISE = (0.002, 0.002, math.radians(0.2))
"""Log noise of the example: 2 mm on x and y, 0.2 deg on theta (Gaussian, seeded)."""


def simulate_example_log(path, slip=None, duration=30.0, noise=EXAMPLE_NOISE, seed=1, figure_eight=True,
                         trajectory=None, vehicle=None, estimate=None, initial_pose=None):
    """Simulate a closed-loop run with known slip and write a noisy log; return the scenario.

    The run is a figure-eight (its changing curvature separates i_L from i_R and chi) tracked by
    the exact law; the log holds the true pose plus Gaussian noise and the applied wheel speeds.
    ``slip`` is a scenario ``[slip]`` table (it may hold ``heading`` or ``slope``), ``trajectory``,
    ``vehicle``, ``estimate`` and ``initial_pose`` scenario tables replacing the defaults.
    """

    slip = slip or EXAMPLE_SLIP
    if trajectory is None:
        trajectory = {"kind": "figure_eight", "size": 2.5, "omega": 0.4} if figure_eight else {"kind": "circle"}
    table = {"name": "identify_example", "duration": duration, "trajectory": trajectory,
             "initial_pose": initial_pose or {"x": 0.0, "y": 0.0, "theta_deg": 45.0},
             "controller": {"variant": "exact", "reaching": "tanh"}, "slip": slip,
             "estimate": estimate or {"mode": "exact"}}
    if vehicle:
        table["vehicle"] = vehicle
    scenario = parse_scenario(table)
    [(batch, j)] = simulate([scenario])
    rng = np.random.default_rng(seed)
    n = len(batch.t)
    pose = [batch.x[j], batch.y[j], batch.theta[j]]
    noisy = [p + s * rng.standard_normal(n) for p, s in zip(pose, noise)]
    write_log(path, batch.t, *noisy, batch.wl[j], batch.wr[j])
    return scenario


def _truth(scenario, identification):
    """Time-averaged true slip over each window (chi and the heading terms are constant)."""
    out = []
    for w in identification.windows:
        t = np.linspace(w.t_start, w.t_end, 2001)
        row = {k: float(np.mean(scenario.slip[k](t, scenario.duration))) for k in ("sigma", "i_L", "i_R")}
        row.update(scenario.slip_heading.table(), chi=scenario.vehicle.icr_expansion)
        out.append(row)
    return out


def parse_args(argv):
    p = argparse.ArgumentParser(prog="python tuning/identify.py", description=cli.description(__doc__))
    p.add_argument("log", nargs="?", help="log CSV (t, x, y, theta, omega_L, omega_R)")
    p.add_argument("--example", action="store_true", help="simulate a noisy log with known slip and identify it")
    p.add_argument("--out", help="scenario TOML to write (default: beside the log, <log>_slip.toml)")
    p.add_argument("--template", help="scenario of your robot: its vehicle (wheel radius, track width, wheel-speed "
                   "limit), law and simulation settings are kept (or give --wheel-radius and --track-width)")
    p.add_argument("--name", help="scenario name (default: from the log file name)")
    p.add_argument("--windows", type=option(integer=True, low=1),
                   help="piecewise-constant windows (default 1; example 2)")
    p.add_argument("--stride", type=option(integer=True, low=1),
                   help="samples per difference equation (default ~0.1 s)")
    p.add_argument("--wheel-radius", type=option(low=0, low_open=True),
                   help="R_c (m; default: the template's vehicle.wheel_radius)")
    p.add_argument("--track-width", "--track", type=option(low=0, low_open=True),
                   help="geometric b_w (m; default: the template's vehicle.track_width)")
    p.add_argument("--drop-nonfinite", action="store_true",
                   help="drop log rows holding NaN or inf (default: refuse the log), and say how many")
    p.add_argument("--sort", action="store_true", help="sort the rows by time, drop a row repeating an earlier "
                   "time (default: refuse a log whose time does not increase), and say how many")
    p.add_argument("--skip", type=float, default=0.0, metavar="SECONDS", help="ignore the first SECONDS of the log")
    p.add_argument("--sigma-model", default="auto", help="sigma terms to fit: auto (from what the log excites), "
                   "constant, heading (mean + cos/sin of heading), creep (mean + creep velocity cos/sin), full")
    p.add_argument("--icr-expansion", default="auto", help="chi = effective / geometric track: auto (fit when the "
                   "wheel-speed ratio varies, else 1), fit, or a number to hold it at")
    p.add_argument("--gains", help="gains file for the written scenario's controller (default: the template's "
                   "gains, those the logged run was driven with)")
    p.add_argument("--keep-template-path", action="store_true",
                   help="write the template's trajectory, start and gains instead of the log's own")
    p.add_argument("--bootstrap", type=option(integer=True, low=0), default=100, help="bootstrap resamples (SEs)")
    p.add_argument("--seed", type=option(integer=True, low=0), default=0, help="bootstrap seed")
    p.add_argument("--fit", choices=tuple(FITS), default="robust",
                   help="robust (default: Huber regression in cvxpy, GNSS outliers do not move it) or least_squares")
    p.add_argument("--slope-deg", type=option(low=-60, high=60), help="the ground's slope (deg; default: the "
                   "template's [ground]): fit the slip model with inputs (tuning/slope_identification.py), as does "
                   "a log with IMU columns g_x, g_y, g_z or a template with [slip.model]")
    p.add_argument("--downhill-deg", type=option(), help="the direction the ground falls towards (deg from +X; "
                   "default: the template's [ground])")
    p.add_argument("--coefficients", default=",".join(PLANE_TERMS), help="slip-model coefficients that may be "
                   "fitted, comma-separated (default: those the kinematic plant steps); the rest stay at the prior")
    return cli.parse_args(p, argv)


def _chi_option(text):
    if text in ("auto", "fit"):
        return text
    try:
        value = float(text)
    except ValueError:
        raise UserError(f"--icr-expansion {text!r}: expected auto, fit or a number") from None
    if not CHI_MIN <= value <= CHI_MAX:
        raise UserError(f"--icr-expansion {text}: must lie in [{CHI_MIN:g}, {CHI_MAX:g}]")
    return value


def skip_start(data, seconds):
    """The log without its first ``seconds`` (`UserError` if fewer than 20 samples would remain)."""
    if not (math.isfinite(seconds) and seconds >= 0):
        raise UserError(f"--skip {seconds:g}: must be a finite number of seconds >= 0")
    keep = data["t"] >= data["t"][0] + seconds
    if np.count_nonzero(keep) < 20:
        raise UserError(f"--skip {seconds:g}: leaves {np.count_nonzero(keep)} samples of a "
                        f"{data['t'][-1] - data['t'][0]:.3g} s log; need at least 20")
    return {k: v[keep] for k, v in data.items()}


def _vehicle(args, template):
    """(wheel radius, track width, what was assumed or None); `UserError` without a template or both sizes."""
    if args.template is None and not args.example and None in (args.wheel_radius, args.track_width):
        raise UserError("no vehicle: give --template my_robot.toml (a scenario file of your robot) or "
                        "--wheel-radius R --track-width B (m); the slip is identified relative to them")
    radius = args.wheel_radius if args.wheel_radius is not None else template.vehicle.wheel_radius
    track = args.track_width if args.track_width is not None else template.vehicle.track_width
    assumed = None
    if args.template is None and not args.example:
        c = template.controller
        assumed = (f"assumed (no --template): the {c.variant}/{c.reaching} law, its gains, a "
                   f"{template.vehicle.wheel_speed_limit:g} m/s wheel-speed limit and the simulation settings of "
                   f"{DEFAULT_TEMPLATE.relative_to(ROOT)}")
    return radius, track, assumed


def main(argv=None):
    args = parse_args(argv)
    if args.example and args.log is not None:
        raise UserError("give a LOG.csv or --example, not both")
    if not args.example and args.log is None:
        raise UserError("no log given: python tuning/identify.py LOG.csv (columns t, x, y, theta, omega_L, "
                        "omega_R), or --example for a simulated one (see --help)")
    if args.sigma_model != "auto" and args.sigma_model not in SIGMA_MODELS:
        raise UserError(f"--sigma-model {args.sigma_model!r}: choose auto, {', '.join(SIGMA_MODELS)}")
    chi_choice = _chi_option(args.icr_expansion)
    template_path = Path(args.template) if args.template is not None else DEFAULT_TEMPLATE
    if not template_path.is_file():
        raise UserError(f"{template_path}: no such template scenario")
    template = load_scenario(template_path)  # a bad template fails before the fit
    if args.gains is not None and not args.keep_template_path:
        load_gains(args.gains)  # so does a bad gains file
    if args.out is not None:
        check_writable(args.out)
    scenario = None
    if args.example:
        log_path = EXAMPLE_DIR / "log.csv"
        print(f"simulating a noisy log with known slip -> {log_path}", file=sys.stderr)
        scenario = simulate_example_log(log_path)
        windows = args.windows if args.windows is not None else 2
        template = template.with_(vehicle={"wheel_radius": scenario.vehicle.wheel_radius,
                                           "track_width": scenario.vehicle.track_width})
    else:
        log_path = Path(args.log)
        windows = args.windows if args.windows is not None else 1
    radius, track, assumed = _vehicle(args, template)
    log = read_log(log_path, args.drop_nonfinite, args.sort, report=lambda line: print(line, file=sys.stderr))
    data = skip_start(log, args.skip)
    if assumed:
        print(assumed, file=sys.stderr)
    name = args.name or f"{log_path.stem}_identified"
    out = Path(args.out) if args.out else log_path.with_name(f"{log_path.stem}_slip.toml")
    if not args.example and ("g_x" in data or args.slope_deg is not None or template.slip.model is not None):
        for flag, value in (("--sigma-model", args.sigma_model), ("--icr-expansion", args.icr_expansion)):
            if value != "auto":  # options of the slope-free fit: refused, not ignored
                raise UserError(f"{flag} {value}: the log is on a slope (IMU columns, --slope-deg or the template's "
                                "[slip.model]); its slip model's terms are chosen with --coefficients")
        ident = fit_log(data, template, radius, track, args.slope_deg, args.downhill_deg,
                        [c.strip() for c in args.coefficients.split(",")], lambda line: print(line, file=sys.stderr),
                        stride=args.stride, bootstrap=args.bootstrap, seed=args.seed, fit=args.fit)
        _write(out, scenario_text(ident, template_path, name, None if args.keep_template_path else data, args.gains))
        print(slope_report(ident))
        print(f"wrote {out}")
        return 0
    auto_model, fit_chi = choose_sigma_model(data, radius)
    sigma_model = auto_model if args.sigma_model == "auto" else args.sigma_model
    chi = (None if fit_chi else 1.0) if chi_choice == "auto" else None if chi_choice == "fit" else chi_choice
    held = "fitted" if chi is None else f"held at {chi:g}"
    print(f"identifying ({args.fit}): sigma model {sigma_model}, chi {held}, "
          f"{args.bootstrap} bootstrap resamples", file=sys.stderr)
    ident = identify_slip(data["t"], data["x"], data["y"], data["theta"], data["omega_L"], data["omega_R"],
                          radius, track, args.stride, windows, sigma_model=sigma_model, icr_expansion=chi,
                          bootstrap=args.bootstrap, seed=args.seed, fit=args.fit)
    text = scenario_text(ident, template_path, name, None if args.keep_template_path else data, args.gains)
    _write(out, text)
    print(_report(ident, _truth(scenario, ident) if scenario is not None else None))
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(run(main))
