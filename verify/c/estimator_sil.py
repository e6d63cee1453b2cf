"""Software-in-the-loop check of the generated online slip estimator against its Python reference.

``python -m verify.c.estimator_sil [--n N] [--seed S]`` compiles ``codegen/generated/*.c`` with
the harnesses of `codegen.binding` (strict flags, double and float with
``-DASMC_SINGLE -Wdouble-promotion``), loads it through that ctypes binding and compares
``asmc_estimator_update`` with `derivations.estimator_numeric.estimator_update`:

* ``rows``: N independent updates from drawn states (estimates, PD covariances, previous pose)
  and measurements (displacements of realistic size, plus far-off poses that trip the outlier
  gate, standing still, turning on the spot, NaN/Inf in every field, dt <= 0);
* ``closed loop``: whole runs of the shipped online scenarios, the measured poses and applied
  wheel speeds of `verify.sim.simulate` fed through the C estimator from init.

Error metric ``|c - p| / max(1, |p|)``; tolerances 1e-12 (double) and 1e-4 (float; the
reference is evaluated in double at the float-rounded inputs). Error codes must be equal
everywhere. In float a row whose gate decision (accepted / outlier) differs from the double
reference because a gated quantity sits within rounding of its threshold is counted and
code-checked only; in double none may differ.
"""
import argparse
import sys
from pathlib import Path

import numpy as np

from codegen.binding import ESTIMATOR_IN, Library, build
from common.cli import run
from common.errors import UserError
from derivations.estimator_numeric import DEFAULT_ESTIMATOR, estimator_init, estimator_update
from verify.sim.sampler import StepSampler
from verify.sim.scenario import SCENARIO_DIR, load_scenario
from verify.sim.simulate import simulate_batch

ROOT = Path(__file__).resolve().parents[2]
DEFAULT_BUILD = ROOT / "build" / "estimator_sil"
TOLERANCE = {"double": 1e-12, "single": 1e-4}
DTYPE = {"double": np.float64, "single": np.float32}
VEHICLE = (0.3, 1.0)


def draw_rows(n, seed=0):
    """(n, ESTIMATOR_IN) inputs: state, previous pose, has_prev, pose now, wheels, dt."""
    rng = np.random.default_rng(seed)
    r = np.empty((n, ESTIMATOR_IN))
    r[:, 0] = rng.uniform(-0.55, 0.55, n)                       # sigma
    r[:, 1] = 10 ** rng.uniform(-4, 2, n)                        # P_sigma
    r[:, 2:4] = rng.uniform(0.12, 1.45, (n, 2))                  # p_L, p_R
    a, c = 10 ** rng.uniform(-4, 1.5, (2, n))
    r[:, 4], r[:, 6] = a, c
    r[:, 5] = rng.uniform(-0.9, 0.9, n) * np.sqrt(a * c)         # positive definite
    r[:, 7:9] = rng.uniform(-50, 50, (n, 2))
    r[:, 9] = rng.uniform(-np.pi, np.pi, n)
    r[:, 10] = rng.random(n) < 0.95                              # a few first calls
    dt = np.where(rng.random(n) < 0.9, 0.01, 10 ** rng.uniform(-3, -0.5, n))
    wheels = rng.uniform(-8.5, 8.5, (n, 2))
    kind = rng.random(n)
    wheels[kind < 0.03] = 0.0                                    # standing still
    spin = (kind >= 0.03) & (kind < 0.06)
    wheels[spin, 1] = -wheels[spin, 0]                           # turning on the spot
    v = 0.3 / 2 * wheels.sum(axis=1) * rng.uniform(0.6, 1.2, n)
    head = r[:, 9] + rng.normal(0, 0.01, n)
    lateral = rng.uniform(-0.3, 0.3, n) * v
    r[:, 11] = r[:, 7] + dt * (v * np.cos(head) + lateral * np.sin(head)) + rng.normal(0, 0.002, n)
    r[:, 12] = r[:, 8] + dt * (v * np.sin(head) - lateral * np.cos(head)) + rng.normal(0, 0.002, n)
    r[:, 13] = r[:, 9] + dt * 0.3 / 1.0 * (wheels[:, 1] - wheels[:, 0]) + rng.normal(0, 0.003, n)
    jump = rng.random(n) < 0.03                                  # GNSS jumps: the outlier gate
    r[jump, 11] += rng.choice([-1, 1], jump.sum()) * rng.uniform(0.05, 2.0, jump.sum())
    r[:, 14:16] = wheels
    r[:, 16] = dt
    bad = rng.random(n) < 0.01                                   # NaN/Inf in one field, or dt <= 0
    cols = rng.choice([11, 12, 13, 14, 15, 16], bad.sum())
    vals = rng.choice([np.nan, np.inf, -np.inf, 0.0, -0.01], bad.sum())
    r[np.flatnonzero(bad), cols] = vals
    return r


def reference_rows(rows, params=DEFAULT_ESTIMATOR, vehicle=VEHICLE):
    """The Python reference on the same rows: `ESTIMATOR_OUT` columns like the C, and the flags."""
    state = np.concatenate([rows[:, :11]], axis=1)
    code, new, est, flags = estimator_update(state, rows[:, 11:14], rows[:, 14:16], rows[:, 16], params, vehicle)
    out = np.column_stack([code, *est, new])
    return out, flags


def compare_rows(lib, precision, n, seed=0, params=DEFAULT_ESTIMATOR):
    """Compare N drawn rows; returns a dict of counts and the worst error (raises nothing)."""
    rows = draw_rows(n, seed)
    rounded = rows.astype(DTYPE[precision]).astype(np.float64)
    ref, flags = reference_rows(rounded, params)
    init_code, out = lib.estimator_rows(np.array(params.as_tuple()), np.array(VEHICLE), rows)
    codes_equal = np.array_equal(out[:, 0], ref[:, 0])
    # Branch decisions of the C build, recovered from what it did to the state.
    ok = ref[:, 0] == 0
    err = np.abs(out[:, 1:] - ref[:, 1:]) / np.maximum(1.0, np.abs(ref[:, 1:]))
    err[~np.isfinite(err)] = np.inf
    row_err = np.where(ok, err.max(axis=1), 0.0)
    tol = TOLERANCE[precision]
    flipped = row_err > tol
    if precision == "single":
        near = _near_threshold(rounded, params, VEHICLE)
        flipped_allowed = flipped & near
    else:
        flipped_allowed = np.zeros(n, dtype=bool)
    compared = ok & ~flipped_allowed
    # On an error the C state must be the input state and the estimate the last good one.
    bad = ~ok
    last = np.column_stack([rounded[:, 0], 1 - rounded[:, 2], 1 - rounded[:, 3]])
    unchanged = bool(np.array_equal(out[bad, 4:], rounded[bad, :11].astype(DTYPE[precision]).astype(np.float64))
                     and np.allclose(out[bad, 1:4], last[bad], rtol=0, atol=4 * np.finfo(DTYPE[precision]).eps))
    return {"unchanged_on_error": unchanged, "precision": precision, "rows": n, "init_code": int(init_code),
            "codes_equal": bool(codes_equal),
            "compared": int(compared.sum()), "code_only": int(flipped_allowed.sum()),
            "worst": float(row_err[compared].max(initial=0.0)), "tolerance": tol,
            "errors": int((ref[:, 0] != 0).sum()), "outliers": int(flags["outlier"].sum()),
            "passed": bool(codes_equal and unchanged and row_err[compared].max(initial=0.0) <= tol)}


def _near_threshold(rows, params, vehicle, rel=1e-4):
    """Rows where a gate or clamp input lies within ``rel`` of its threshold (float may flip it)."""
    out = np.zeros(len(rows), dtype=bool)
    for scale in (1 - rel, 1 + rel):
        p = params.__class__(**{**params.as_dict(), "v_min": params.v_min * scale,
                                "gate_position": params.gate_position * scale,
                                "gate_heading": params.gate_heading * scale})
        a = reference_rows(rows, params, vehicle)[1]
        b = reference_rows(rows, p, vehicle)[1]
        out |= np.any([a[k] != b[k] for k in a], axis=0)
    return out


def closed_loop_runs(quick=True):
    """(name, rows (n, `codegen.binding.ESTIMATOR_SEQUENCE_IN`), Python estimates (n, 3)) of online scenarios."""
    names = ["online_circle_sigma5deg", "online_circle_longitudinal"] + \
        ([] if quick else ["online_figure_eight_sinusoid", "online_circle_sigma_step", "online_circle_outlier",
                           "online_circle_sigma5deg_noisy", "online_slope_circle_skid"])
    runs = []
    for name in names:
        s = load_scenario(SCENARIO_DIR / f"{name}.toml")
        if quick:
            s = s.with_(duration=5.0)
        b = simulate_batch([s])
        meas = np.stack([b.x[0], b.y[0], b.theta[0]], axis=1)
        noise = StepSampler([s]).noise  # what the simulated controller measured: the same draw
        if noise is not None:
            meas = meas + noise[:, :, 0]
        applied = np.vstack([[0.0, 0.0], np.stack([b.wl[0], b.wr[0]], axis=1)[:-1]])
        dt = np.full(len(meas), 1.0 / s.controller.rate_hz)
        rows = np.column_stack([meas, applied, dt])
        est = np.stack([b.sigma_est[0], b.i_L_est[0], b.i_R_est[0]], axis=1)
        runs.append((name, rows, est, s))
    return runs


def compare_closed_loop(lib, precision, runs):
    """Worst error of the C estimates along each run against the simulator's Python estimates."""
    out = []
    for name, rows, est, s in runs:
        params = s.estimate.online
        code, c = lib.estimator_sequence(np.array(params.as_tuple()), np.array(
            [s.vehicle.wheel_radius, s.vehicle.track_width]), rows.astype(DTYPE[precision]).astype(np.float64))
        # Python sequence at the same (rounded) inputs: what the C build received.
        _, state = estimator_init(params, (s.vehicle.wheel_radius, s.vehicle.track_width))
        ref = np.empty((len(rows), 3))
        r = rows.astype(DTYPE[precision]).astype(np.float64)
        for k in range(len(r)):
            _, state, e, _ = estimator_update(state, r[k:k + 1, :3], r[k:k + 1, 3:5], r[k, 5], params,
                                              (s.vehicle.wheel_radius, s.vehicle.track_width))
            ref[k] = [x[0] for x in e]
        err = np.abs(c[:, 1:4] - ref) / np.maximum(1.0, np.abs(ref))
        sim_err = float(np.max(np.abs(ref - est))) if precision == "double" else float("nan")
        out.append({"run": name, "precision": precision, "steps": len(rows), "codes_ok": bool(np.all(c[:, 0] == 0)),
                    "worst": float(err.max()), "vs_simulator": sim_err, "tolerance": TOLERANCE[precision],
                    "passed": bool(np.all(c[:, 0] == 0) and err.max() <= TOLERANCE[precision])})
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m verify.c.estimator_sil", description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=20000, help="independent update rows per precision (default 20000)")
    parser.add_argument("--full", action="store_true", help="100000 rows and five whole closed-loop runs")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--build", type=Path, default=DEFAULT_BUILD)
    args = parser.parse_args(argv)
    n = 100_000 if args.full else args.n
    if n < 1:
        raise UserError(f"--n: must be >= 1, got {n}")
    print("simulating closed-loop runs ...", file=sys.stderr, flush=True)
    runs = closed_loop_runs(quick=not args.full)
    failed = False
    for precision in ("double", "single"):
        lib = Library(build(args.build, precision))
        if lib.null_checks("estimator") != 0:
            print(f"{precision}: NULL-argument checks failed")
            failed = True
        r = compare_rows(lib, precision, n, args.seed)
        print(f"{precision}: {r['rows']} rows, {r['compared']} compared, {r['code_only']} code-only "
              f"(gate within rounding), {r['errors']} error codes, {r['outliers']} outliers; codes equal "
              f"{r['codes_equal']}, state unchanged on errors {r['unchanged_on_error']}; "
              f"worst {r['worst']:.2e} (tol {r['tolerance']:g}) "
              f"{'PASS' if r['passed'] else 'FAIL'}")
        failed |= not r["passed"]
        for c in compare_closed_loop(lib, precision, runs):
            print(f"{precision}: closed loop {c['run']} ({c['steps']} steps): worst {c['worst']:.2e} "
                  f"{'PASS' if c['passed'] else 'FAIL'}")
            failed |= not c["passed"]
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(run(main))
