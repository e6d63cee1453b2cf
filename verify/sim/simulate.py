"""Vectorised closed-loop simulation: N runs advance together, one Python loop over time steps.

Each controller period T = 1 / rate (see `verify.sim.plant` for the contract; the stages are those of
`derivations.period_loop`, in its order):

1. measure the pose (plus optional Gaussian noise, seeded per run);
2. evaluate the reference at t_k; the controller's slip estimate from the true slip at t_k
   (heading and speed terms of sigma, `derivations.slip_model`, at the measured heading and the
   reference speed v_d: what the controller knows before it commands);
3. (v, omega) from the law: `derivations.numeric` (lambdified from SymPy) for the paper's
   variants, `verify.sim.kanayama` for the baseline; runs are grouped by law, one call per group;
   with ``controller.recovery.mode = "blend"`` the law of `derivations.recovery` instead
   (sliding mode inside its domain, Kanayama's law outside, blended in a band of 1 + c X_e;
   steps with blend weight < 1 are counted as recovering); with a finite ``controller.turn_limit``
   the turn correction omega - omega_d limited by the speed of the last applied command
   (`plant.turn_limit`);
4. wheel speeds by Eq. 8 solved with the *estimated* i_L, i_R and believed ICR expansion chi,
   non-finite or outside the domain (hard stop) -> zero (counted as singular), saturation
   (counted), then the optional ramp ``controller.accel_limit`` on the change of the wheel
   commands (counted);
5. with an ``[actuator]`` table, the wheel drive between those commands and the wheels: an
   optional one-period delay, then a rate-limited lag per side (`verify.sim.actuator`, exact at
   every RK4 node; the recorded wl, wr stay the commands);
6. RK4 over the period with the true slip and the vehicle's true chi; with a finite
   ``vehicle.traction_accel`` the ground under each side follows the wheel surface speed only
   that fast (`plant.traction_period`), the difference is wheelspin (signal ``spin``: 1 - ground
   speed / wheel surface speed).

The recorded ``sigma`` is the true sigma at t_k: the time profile plus the heading and speed terms
at the true heading and the body speed the applied wheels give.

``python -m verify.sim.simulate FILE.toml ...`` prints a table of each scenario's metrics with
units; ``--json OUT`` writes every metric, ``--plot OUT.png`` draws the runs, ``--log OUT.csv``
writes the log a robot would record (input for ``tuning/identify.py``), ``--gains FILE`` runs
them with a gains file's gains (`derivations.gains.load_gains`).
"""
import argparse
import sys
from dataclasses import dataclass

import numpy as np

from common.cli import parse_args, run
from common.errors import UserError
from derivations import numeric
from derivations.estimator_numeric import estimator_init, estimator_update
from derivations.numeric import SINGULAR_EPS, outside_domain
from verify.sim.scenario import load_scenario

from . import kanayama, run_outputs
from .actuator import Drive
from .plant import body_speed, integrate_period, ramp, saturate, traction_period, turn_limit, wheel_commands
from .sampler import StepSampler, node_offsets
from .summary import COLUMNS_HELP

SINGULAR_TOL = SINGULAR_EPS
"""omega's denominator below this (signed) counts as a singular command (held at zero)."""

SIGNALS = ("x", "y", "theta", "xd", "yd", "thetad", "vd", "wd", "v", "w", "wl", "wr", "sigma", "sigma_est",
           "blend", "spin", "i_L", "i_R", "i_L_est", "i_R_est", "peak_command")


@dataclass
class BatchResult:
    """Signals of N runs sampled at the controller times ``t`` (shape (n_t,)).

    Every signal in `SIGNALS` is an attribute of shape (N, n_t): true pose (x, y, theta),
    reference (xd, yd, thetad, vd, wd), the law's command (v, w; zero where singular), the
    applied wheel angular speeds (wl, wr, after saturation and ramp), the true and estimated
    sigma, the recovery blend weight (1: the sliding-mode law alone), the wheelspin ratio
    over the period that starts at the sample (largest of both sides; 0 without a traction
    limit) and ``peak_command``, the larger wheel surface speed the law asked for before
    saturation and ramp (m/s; 0 where singular). ``singular``, ``saturated``, ``recovering`` and
    ``ramped`` are boolean (N, n_t); ``wheel_radius`` is (N,).
    """

    scenarios: list
    t: np.ndarray
    signals: dict
    singular: np.ndarray
    saturated: np.ndarray
    wheel_radius: np.ndarray
    recovering: np.ndarray = None
    ramped: np.ndarray = None
    gains: np.ndarray = None
    """The gains (N, 7) each run ran with (`verify.sim.metrics.run_gains`)."""

    def __getattr__(self, name):
        signals = self.__dict__.get("signals", {})
        if name in signals:
            return signals[name]
        raise AttributeError(name)

    def __len__(self):
        return len(self.scenarios)


def _law_groups(scenarios):
    groups = {}
    for j, s in enumerate(scenarios):
        kan = s.controller.variant == "kanayama"
        key = (s.controller.variant, "" if kan else s.controller.reaching,
               "" if kan else s.controller.recovery.mode)
        groups.setdefault(key, []).append(j)
    n = len(scenarios)
    return [(key, slice(None) if len(ix) == n else np.array(ix)) for key, ix in groups.items()]


def simulate_batch(scenarios, gains=None, progress=None):
    """Simulate scenarios that share rate, duration and substeps, all in one vectorised loop.

    Parameters
    ----------
    scenarios : sequence of Scenario
    gains : array_like, shape (N, 7), optional
        Per-run gains (GAIN_NAMES order) replacing the scenarios' (for tuning sweeps).
    progress : callable, optional
        ``progress(fraction)`` called about every 10 % of the run.

    Returns
    -------
    BatchResult
    """
    scenarios = list(scenarios)
    if not scenarios:
        raise UserError("simulate: no scenarios given")
    if len({(s.controller.rate_hz, s.duration, s.simulation.substeps) for s in scenarios}) != 1:
        raise UserError("simulate_batch: scenarios differ in rate, duration or substeps; use simulate()")
    physics = [s.name for s in scenarios if s.plant != "kinematic"]
    if physics:
        raise UserError(f"{physics[0]}: plant = \"physics\": the kinematic simulator cannot run it; "
                        "use python -m verify.physics run FILE.toml (or verify.physics.run)")
    imu = [s.name for s in scenarios if s.estimate.mode == "imu"]
    if imu:
        raise UserError(f'{imu[0]}: estimate.mode = "imu" runs on the physics plant only (plant = "physics")')
    sampler = StepSampler(scenarios)
    n, t, n_steps, period, substeps = sampler.n, sampler.t, sampler.n_steps, sampler.period, sampler.substeps

    g = np.array([s.controller.gains.as_tuple() for s in scenarios]) if gains is None else \
        np.broadcast_to(np.asarray(gains, dtype=float), (n, 7))
    kan = np.array([[s.controller.kanayama.kx, s.controller.kanayama.ky, s.controller.kanayama.ktheta]
                    for s in scenarios])
    groups = _law_groups(scenarios)
    laws = {key: (numeric.recovery_function if key[2] == "blend" else numeric.control_function)(*key[:2])
            for key, _ in groups if key[0] != "kanayama"}
    recovery = np.array([[*kan[j], *s.controller.recovery.params()] for j, s in enumerate(scenarios)])
    hard_stop = np.array([s.controller.recovery.mode == "stop" and s.controller.variant != "kanayama"
                          for s in scenarios])
    accel = np.array([s.controller.accel_limit for s in scenarios])
    any_ramp = bool(np.isfinite(accel).any())
    turn_rate = np.array([s.controller.turn_limit for s in scenarios])
    turn_per_speed = np.array([s.controller.turn_limit_per_speed for s in scenarios])
    any_turn = bool(np.isfinite(turn_rate).any())
    traction = np.array([s.vehicle.traction_accel for s in scenarios])
    any_traction = bool(np.isfinite(traction).any())
    drive = Drive(scenarios, period, substeps)
    both = [s.name for s in scenarios if s.actuator.active and np.isfinite(s.vehicle.traction_accel)]
    if both:
        raise UserError(f"{both[0]}: [actuator] with vehicle.traction_accel: the kinematic plant models one of them; "
                        "give the rate limit as actuator.accel (the same limit on each side's speed)")
    ground = np.zeros((2, n))  # ground speed under each side: the robot starts at rest
    prev_wl, prev_wr = np.zeros(n), np.zeros(n)
    offsets = node_offsets(period, substeps)

    radius = np.array([s.vehicle.wheel_radius for s in scenarios])
    track = np.array([s.vehicle.track_width for s in scenarios])
    limit = np.array([s.vehicle.wheel_speed_limit for s in scenarios])
    noise = sampler.noise
    heading = sampler.heading  # heading/speed terms of sigma, or None (the paper's model)
    chi_true, chi_est = sampler.icr_expansion, sampler.icr_expansion_est
    if np.all(chi_true == 1.0) and np.all(chi_est == 1.0):
        chi_true = chi_est = 1.0  # the paper's Eq. 8: scalar, as before

    # Online slip estimation (derivations.estimator_numeric): one estimator per online run, fed
    # each period with the measured pose and the wheel speeds applied during the period before.
    online = np.flatnonzero([s.estimate.mode == "online" for s in scenarios])
    if online.size:
        est_params = [scenarios[j].estimate.online for j in online]
        est_vehicle = (radius[online], (track * chi_est)[online] if np.ndim(chi_est) else track[online])
        est_state = estimator_init(est_params, est_vehicle, online.size)[1]
        applied = np.zeros((online.size, 2))

    rec = {name: np.empty((n_steps + 1, n)) for name in SIGNALS}
    singular = np.zeros((n_steps + 1, n), dtype=bool)
    saturated = np.zeros((n_steps + 1, n), dtype=bool)
    recovering = np.zeros((n_steps + 1, n), dtype=bool)
    ramped = np.zeros((n_steps + 1, n), dtype=bool)
    lam = np.ones(n)
    pose = tuple(np.array([s.initial_pose[i] for s in scenarios], dtype=float) for i in range(3))
    v = np.empty(n)
    w = np.empty(n)
    den = np.empty(n)
    next_report = 0.1
    for k in range(n_steps + 1):
        tk = t[k]
        meas = pose if noise is None else tuple(pose[i] + noise[k, i] for i in range(3))
        ref = sampler.reference(k)
        s_true, il_true, ir_true = sampler.true_slip(tk)
        s_est, il_est, ir_est = sampler.estimate(k)
        if heading is not None:
            s_est = s_est + sampler.heading_belief(k, meas[2])
        if online.size:
            s_est, il_est, ir_est = (np.array(e, dtype=float) for e in (s_est, il_est, ir_est))
            est_state, online_est = estimator_update(est_state, np.stack([m[online] for m in meas], axis=1),
                                                     applied, period, est_params, est_vehicle)[1:3]
            s_est[online], il_est[online], ir_est[online] = online_est
        with np.errstate(all="ignore"):
            for key, ix in groups:
                args = (*(m[ix] for m in meas), *(r[ix] for r in ref))
                if key[0] == "kanayama":
                    out = kanayama.control(*args, *kan[ix].T)
                elif key[2] == "blend":
                    out = laws[key](*args, s_est[ix], *g[ix].T, *recovery[ix].T)
                    lam[ix] = out[3]
                    out = out[:3]
                else:
                    out = laws[key](*args, s_est[ix], *g[ix].T)
                v[ix], w[ix], den[ix] = out
            if any_turn:  # the speed the wheels were commanded over the last period
                w = turn_limit(w, ref[4], radius * (prev_wl + prev_wr) / 2, turn_rate, turn_per_speed)[0]
            wl, wr = wheel_commands(v, w, il_est, ir_est, radius, track, chi_est)
            bad = ~(np.isfinite(v) & np.isfinite(w) & np.isfinite(wl) & np.isfinite(wr)) | \
                (outside_domain(den, SINGULAR_TOL) & hard_stop)
        if bad.any():
            v, w, wl, wr = (np.where(bad, 0.0, a) for a in (v, w, wl, wr))
        peak_command = radius * np.maximum(np.abs(wl), np.abs(wr))
        wl, wr, sat = saturate(wl, wr, radius, limit)
        if any_ramp:
            wl, wr, ramped[k] = ramp(wl, wr, prev_wl, prev_wr, radius, accel, period)
        prev_wl, prev_wr = wl, wr
        if online.size:
            applied = np.stack([wl[online], wr[online]], axis=1)
        node_wheels = drive.period_nodes(wl, wr, radius) if drive.active else None
        if heading is not None:  # the true sigma during the coming period's first stage
            turning = (wl, wr) if node_wheels is None else node_wheels(0)
            v_body = body_speed(*turning, il_true, ir_true, radius, track, chi_true)[0]
            s_true = s_true + heading(pose[2], v_body)
        spin = np.zeros(n)
        node_slip = sampler.node_slip(tk)
        if any_traction:
            node_slip, spin, ground_next = traction_period(ground, wl, wr, offsets, node_slip, radius, traction)
        for name, value in (("x", pose[0]), ("y", pose[1]), ("theta", pose[2]), ("xd", ref[0]), ("yd", ref[1]),
                            ("thetad", ref[2]), ("vd", ref[3]), ("wd", ref[4]), ("v", v), ("w", w),
                            ("wl", wl), ("wr", wr), ("sigma", s_true), ("sigma_est", s_est),
                            ("blend", np.where(bad, np.nan, lam)), ("spin", spin),
                            ("i_L", il_true), ("i_R", ir_true), ("i_L_est", il_est), ("i_R_est", ir_est),
                            ("peak_command", peak_command)):
            rec[name][k] = value
        singular[k], saturated[k], recovering[k] = bad, sat, lam < 1
        if k < n_steps:
            pose = integrate_period(pose, wl, wr, period, substeps, node_slip, radius, track, chi_true, heading,
                                    node_wheels)
            if any_traction:
                ground = ground_next
        if progress is not None and k >= next_report * n_steps:
            progress(k / max(n_steps, 1))
            next_report += 0.1
    return BatchResult(scenarios, t, {name: a.T for name, a in rec.items()}, singular.T, saturated.T, radius,
                       recovering.T, ramped.T, np.array(g, dtype=float))


def simulate(scenarios, gains=None, progress=None):
    """Simulate any scenarios: grouped by (rate, duration, substeps), one batch per group.

    Returns
    -------
    list of (BatchResult, int)
        For each scenario, its batch and its index in that batch (input order).
    """
    scenarios = list(scenarios)
    groups = {}
    for j, s in enumerate(scenarios):
        groups.setdefault((s.controller.rate_hz, s.duration, s.simulation.substeps), []).append(j)
    out = [None] * len(scenarios)
    for ix in groups.values():
        batch = simulate_batch([scenarios[j] for j in ix], None if gains is None else np.asarray(gains)[ix],
                               progress)
        for pos, j in enumerate(ix):
            out[j] = (batch, pos)
    return out


def main(argv=None):
    """CLI: simulate scenario files, print a table of their metrics; optionally JSON, PNG, CSV log."""
    parser = argparse.ArgumentParser(
        prog="python -m verify.sim.simulate", description=__doc__.splitlines()[0], epilog=COLUMNS_HELP)
    parser.add_argument("scenarios", nargs="+", metavar="FILE.toml", help="scenario TOML files")
    run_outputs.add_options(parser)
    args = parse_args(parser, argv)
    run_outputs.check_outputs(args, len(args.scenarios))  # before the run, not after it
    scenarios = [load_scenario(p) for p in args.scenarios]  # all validated before anything runs
    scenarios = run_outputs.with_gains(scenarios, args.gains)
    results = simulate(scenarios, progress=lambda f: print(f"[simulate] {100 * f:3.0f} %", file=sys.stderr))
    run_outputs.write_outputs(args, scenarios, results, run_outputs.metric_table(scenarios, results))
    return 0


if __name__ == "__main__":
    sys.exit(run(main))
