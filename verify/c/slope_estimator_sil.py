"""Software-in-the-loop check of the generated IMU estimator against its NumPy reference.

``python -m verify.c.slope_estimator_sil [--seconds S] [--rows N]`` runs the checks below on a drive
on a 10 deg plane (`drive_rows`), double and float. The C calls (``asmc_estimator_init_imu``,
``asmc_estimator_set_reference``, ``asmc_estimator_update_imu``, through `codegen.binding`) against
`derivations.slope_estimator_numeric` on the same inputs:

* `compare_start`: the state ``asmc_estimator_init_imu`` leaves against ``estimator_init``;
* `compare_sequence`: a whole input sequence (pose, gravity, wheels, dt, reference per period,
  e.g. a closed loop on the slope model) from init, the state carried in C;
* `compare_rows`: independent periods from states along such a run, with inputs that trip every
  error code (NaN/Inf in each field, dt <= 0, an uninitialised state, a gravity vector off unit
  length): codes equal, and on an error the state unchanged and the last good estimate out.

Error metric ``|c - p| / max(1, |p|)`` over the estimate and the whole state. Double: <= 1e-12.
Float: the reference is evaluated in double at the float-rounded inputs; the error is measured
and reported (`FLOAT_BOUND` is the bound the tests hold it to), since a window decision (NIS
gate, monitor) taken the other way in float changes the rest of a run.

Examples
--------
>>> rows = np.array([[0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.01, 0.0, 0.0]])
>>> codes, estimates, states, windows = reference_sequence(rows)
>>> int(codes[0]), round(float(estimates[0, 3]), 4)   # chi of the prior
(0, 1.793)
"""
import argparse
import math
import sys
from pathlib import Path

import numpy as np

from codegen.binding import Library, build
from common.cli import run
from common.errors import UserError
from derivations import slope_estimator as se
from derivations import slope_estimator_numeric as sn
from derivations.slip_model import CREEP_V0
from derivations.slope_model import plane_gravity_numeric, plant_rates_numeric

ROOT = Path(__file__).resolve().parents[2]
DEFAULT_BUILD = ROOT / "build" / "slope_estimator_sil"
TOLERANCE = {"double": 1e-12}
FLOAT_BOUND = 1e-3
DTYPE = {"double": np.float64, "single": np.float32}
VEHICLE = (0.3, 1.0)
NS = len(se.STATE_NAMES)
FIELDS = ("x", "y", "theta", "g_x", "g_y", "g_z", "left", "right", "dt", "v_d", "omega_d")
"""Columns of a sequence row (`codegen.binding.SLOPE_SEQUENCE_IN`)."""


def _rounded(x, precision):
    return np.asarray(x, dtype=float).astype(DTYPE[precision]).astype(np.float64)


def _update(state, rows, params, vehicle):
    """The reference on rows of `FIELDS` from states: (code, new state, estimate (n, 5), flags)."""
    code, new, est, flags = sn.estimator_update(state, rows[:, 0:3], rows[:, 3:6], rows[:, 6:8], rows[:, 9:11],
                                                rows[:, 8], params, vehicle)
    return code, new, np.stack(est, axis=1), flags


def reference_sequence(rows, params=sn.DEFAULT_PARAMS, vehicle=VEHICLE):
    """(codes (n,), estimates (n, 5), states after each period (n, NS)) of the reference from init,
    and the number of windows accepted, rejected and ended while unfit."""
    rows = np.atleast_2d(np.asarray(rows, dtype=float))
    _, state = sn.estimator_init(params, vehicle)
    codes, estimates, states = np.empty(len(rows), dtype=int), np.empty((len(rows), 5)), np.empty((len(rows), NS))
    windows = {"accepted": 0, "rejected": 0, "unfit": 0, "frozen": 0}
    for k in range(len(rows)):
        c, state, e, flags = _update(state, rows[k:k + 1], params, vehicle)
        codes[k], estimates[k], states[k] = c[0], e[0], state[0]
        for key in windows:
            windows[key] += int(flags[key][0] > 0.5 and flags["window_end"][0] > 0.5)
    return codes, estimates, states, windows


def _error(c, p):
    err = np.abs(c - p) / np.maximum(1.0, np.abs(p))
    return np.where(np.isnan(err) & (np.isnan(c) == np.isnan(p)), 0.0, err)


def compare_start(lib, precision, params=sn.DEFAULT_PARAMS, vehicle=VEHICLE):
    """Worst error of the init state (C) against ``estimator_init``, and the C init code."""
    code, state = lib.slope_init(np.array(params.as_tuple()), np.array(vehicle))
    _, ref = sn.estimator_init(params, vehicle)
    return {"precision": precision, "code": code, "worst": float(_error(state, ref[0]).max())}


def compare_sequence(lib, precision, rows, params=sn.DEFAULT_PARAMS, vehicle=VEHICLE):
    """A run from init in C against the reference at the same (rounded) inputs.

    Returns a dict: steps, codes_equal, worst (estimate and state), worst_estimate, final_state_error,
    and the reference's windows accepted, rejected, unfit, frozen (so a test sees which branches it reached).
    """
    rows = _rounded(rows, precision)
    code, out = lib.slope_sequence(np.array(params.as_tuple()), np.array(vehicle), rows)
    ref_codes, ref_est, ref_states, windows = reference_sequence(rows, params, vehicle)
    err_est, err_state = _error(out[:, 1:6], ref_est), _error(out[:, 6:], ref_states)
    return {"precision": precision, "steps": len(rows), "init_code": code,
            "codes_equal": bool(np.array_equal(out[:, 0], ref_codes)),
            "worst": float(max(err_est.max(), err_state.max())), "worst_estimate": float(err_est.max()),
            "final_state_error": float(err_state[-1].max()), "windows": windows}


def drive_rows(seconds=4.0, dt=0.01, slope_deg=10.0, pose_noise=0.001, seed=0, coefficients=None):
    """(n, len(FIELDS)) inputs of a drive on a tilted plane: wheel speeds that speed up, slow down and turn
    both ways, the pose from `derivations.slope_model.plant_rates_numeric` (the model's plant, ten Euler
    substeps a period) measured with noise, the gravity of the plane at the heading, and as reference the
    wheels' geometric body speeds. For checks that need realistic inputs without a controller (PIL)."""
    rng = np.random.default_rng(seed)
    coef = np.array(sn.DEFAULT_PARAMS.prior if coefficients is None else coefficients, dtype=float)
    plant, gravity = plant_rates_numeric(), plane_gravity_numeric()
    slope, r, b = math.radians(slope_deg), *VEHICLE
    pose, wheels, rows = np.zeros(3), np.zeros(2), []
    for k in range(int(round(seconds / dt))):
        t = k * dt
        g = np.array(gravity(slope, -math.pi / 2, pose[2]), dtype=float)
        v, w = 1.0 + 0.4 * math.sin(0.9 * t), 0.5 * math.sin(0.7 * t)
        rows.append([*(pose + rng.normal(0, pose_noise, 3)), *g, *wheels, dt, v, w])
        wheels = np.array([v - w * b / 2, v + w * b / 2]) / r  # held over the coming period
        for _ in range(10):
            rate = plant(pose[2], *wheels, *g[:2], r, b, *coef, CREEP_V0)
            pose = pose + np.array(rate, dtype=float) * dt / 10
            g = np.array(gravity(slope, -math.pi / 2, pose[2]), dtype=float)
    return np.array(rows)


def perturbed_rows(states, rows, n, seed=0):
    """(n, NS + len(FIELDS)) independent periods: a state of a run with the period that followed it,
    its inputs jittered, and about 10 % errors (NaN/Inf in one field, dt <= 0, a state not ready, a
    gravity vector off unit length)."""
    rng = np.random.default_rng(seed)
    k = rng.integers(0, len(states) - 1, n)
    state, inputs = states[k].copy(), rows[k + 1].copy()
    inputs[:, 0:3] += rng.normal(0, 0.002, (n, 3))
    inputs[:, 6:8] *= rng.uniform(0.9, 1.1, (n, 2))
    kind = rng.random(n)
    bad = kind < 0.04
    cols = rng.integers(0, len(FIELDS), bad.sum())
    inputs[np.flatnonzero(bad), cols] = rng.choice([np.nan, np.inf, -np.inf], bad.sum())
    dt_bad = (kind >= 0.04) & (kind < 0.06)
    inputs[dt_bad, 8] = rng.choice([0.0, -0.01], dt_bad.sum())
    state[(kind >= 0.06) & (kind < 0.08), se.STATE_NAMES.index("ready")] = 0.0
    off = (kind >= 0.08) & (kind < 0.10)
    inputs[off, 3:6] *= rng.choice([0.5, 1.5, 0.0], off.sum())[:, None]
    return np.hstack([state, inputs])


def compare_rows(lib, precision, rows, params=sn.DEFAULT_PARAMS, vehicle=VEHICLE):
    """Independent periods (`perturbed_rows`) in C against the reference: codes, errors, unchanged state."""
    rows = _rounded(rows, precision)
    _, out = lib.slope_rows(np.array(params.as_tuple()), np.array(vehicle), rows)
    code, new, est, _ = _update(rows[:, :NS], rows[:, NS:], params, vehicle)
    ok = code == 0
    err = np.maximum(_error(out[:, 1:6], est).max(axis=1), _error(out[:, 6:], new).max(axis=1))
    last = np.stack(sn.estimate_of(rows[:, :NS]), axis=1)
    ready = rows[:, se.STATE_NAMES.index("ready")] > 0.5
    last = np.where(ready[:, None], last, [0.0, 0.0, 0.0, 1.0, 0.0])  # the C: zero slip before an init
    rounded_state = _rounded(rows[~ok, :NS], precision)
    unchanged = bool(np.array_equal(out[~ok, 6:], rounded_state)
                     and np.array_equal(out[~ok, 1:6], _rounded(last[~ok], precision)))
    codes = {int(c): int((code == c).sum()) for c in np.unique(code)}
    return {"precision": precision, "rows": len(rows), "codes_equal": bool(np.array_equal(out[:, 0], code)),
            "codes": codes, "unchanged_on_error": unchanged, "worst": float(err[ok].max(initial=0.0)),
            "rows_over": {t: int((err[ok] > t).sum()) for t in (1e-12, 1e-6, FLOAT_BOUND)}}


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m verify.c.slope_estimator_sil", description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=20.0, help="length of the drive (default 20 s, 100 Hz)")
    parser.add_argument("--rows", type=int, default=2000, help="independent periods per precision (default 2000)")
    parser.add_argument("--build", type=Path, default=DEFAULT_BUILD)
    args = parser.parse_args(argv)
    if not args.seconds >= 0.1 or args.rows < 1:
        raise UserError(f"--seconds must be >= 0.1 and --rows >= 1, got {args.seconds:g}, {args.rows}")
    rows = drive_rows(args.seconds)
    _, _, states, _ = reference_sequence(rows)
    periods = perturbed_rows(states, rows, args.rows, seed=1)
    failed = False
    for precision in ("double", "single"):
        lib = Library(build(args.build, precision))
        bound = TOLERANCE.get(precision, FLOAT_BOUND)
        start, seq, one = (compare_start(lib, precision), compare_sequence(lib, precision, rows),
                           compare_rows(lib, precision, periods))
        ok = (start["code"] == 0 and start["worst"] <= bound and seq["codes_equal"] and seq["worst"] <= bound
              and one["codes_equal"] and one["unchanged_on_error"] and one["worst"] <= bound
              and lib.null_checks("slope") == 0)
        failed |= not ok
        print(f"{precision}: start {start['worst']:.2e}; {seq['steps']} periods from init: worst {seq['worst']:.2e} "
              f"(estimate {seq['worst_estimate']:.2e}), windows {seq['windows']}; {one['rows']} periods: worst "
              f"{one['worst']:.2e}, codes {one['codes']} equal {one['codes_equal']}, state unchanged on errors "
              f"{one['unchanged_on_error']} (bound {bound:g}) {'PASS' if ok else 'FAIL'}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(run(main))
