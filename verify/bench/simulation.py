"""Benchmark: 1,000 closed-loop runs (30 s, 100 Hz) vectorised vs a plain solve_ivp loop.

The baseline is what one would write without batching: for each run, for each controller
period, evaluate the same lambdified law on scalars and integrate the same plant (Eq. 8, 11)
over the period with ``scipy.integrate.solve_ivp`` (RK45, rtol 1e-8, atol 1e-10). It is timed
on a subset of the runs (default 20) and extrapolated linearly to all of them (each run costs
the same), which the output says. Both sides use the same scenarios: the paper's circle with
seeded random gains, start poses and constant slip.
"""
import argparse
import math
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

from common.cli import run
from common.errors import UserError
from derivations import numeric
from derivations.gains import DEFAULT_GAINS
from derivations.numeric import outside_domain
from verify.sim.plant import _global_velocity, body_speed, saturate, wheel_commands
from verify.sim.scenario import Controller, Estimate, Scenario
from verify.sim.simulate import SINGULAR_TOL, simulate_batch
from verify.sim.slip_profiles import Profile


def make_runs(n, seed=0):
    """n scenarios on the paper's circle: random start, sigma up to tan 8 deg, i up to 15 %."""
    rng = np.random.default_rng(seed)
    runs = []
    for j in range(n):
        slip = {"sigma": Profile("constant", {"value": float(rng.uniform(0, 0.14))}),
                "i_L": Profile("constant", {"value": float(rng.uniform(0.05, 0.15))}),
                "i_R": Profile("constant", {"value": float(rng.uniform(0.05, 0.15))})}
        pose = (float(rng.uniform(-0.5, 0.5)), float(rng.uniform(0.5, 1.5)), float(rng.uniform(-0.8, 0.8)))
        runs.append(Scenario(f"bench{j}", 30.0, initial_pose=pose,
                             controller=Controller("exact", "tanh", 100.0, DEFAULT_GAINS),
                             slip=slip, estimate=Estimate("exact")))
    return runs


def solve_ivp_run(s):
    """One run, one period at a time, with solve_ivp: the unbatched baseline. Returns the final pose."""
    law = numeric.control_function(s.controller.variant, s.controller.reaching)
    g = s.controller.gains.as_tuple()
    R, B, lim = s.vehicle.wheel_radius, s.vehicle.track_width, s.vehicle.wheel_speed_limit
    sig, il, ir = (s.slip[c].params["value"] for c in ("sigma", "i_L", "i_R"))
    T = 1.0 / s.controller.rate_hz
    n_steps = int(math.floor(s.duration * s.controller.rate_hz + 1e-9))
    state = np.array(s.initial_pose, dtype=float)
    for k in range(n_steps):
        t = k * T
        ref = s.trajectory.reference(np.array(t))
        v, w, den = law(*state, *ref, sig, *g)
        wl, wr = wheel_commands(v, w, il, ir, R, B)
        if not (np.isfinite(v) and np.isfinite(w)) or outside_domain(den, SINGULAR_TOL):
            wl = wr = 0.0
        wl, wr, _ = saturate(np.float64(wl), np.float64(wr), R, lim)
        vp, wp = body_speed(wl, wr, il, ir, R, B)

        def rhs(_t, q, vp=vp, wp=wp):
            return _global_velocity(q[2], vp, wp, sig)
        state = solve_ivp(rhs, (t, t + T), state, rtol=1e-8, atol=1e-10).y[:, -1]
    return state


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m verify.bench.simulation", description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=1000)
    parser.add_argument("--baseline-runs", type=int, default=20)
    args = parser.parse_args(argv)
    if args.runs < 1 or not 1 <= args.baseline_runs <= args.runs:
        raise UserError("--runs must be >= 1 and --baseline-runs in 1..runs")
    runs = make_runs(args.runs)
    steps = int(round(30.0 * 100.0))
    numeric.control_function("exact", "tanh")  # build the law once, outside both timings

    t0 = time.perf_counter()
    res = simulate_batch(runs)
    t_vec = time.perf_counter() - t0

    sub = runs[:args.baseline_runs]
    t0 = time.perf_counter()
    finals = [solve_ivp_run(s) for s in sub]
    t_base = time.perf_counter() - t0
    t_base_all = t_base / len(sub) * len(runs)

    diff = max(float(np.max(np.abs(np.array([res.x[j, -1], res.y[j, -1]]) - finals[j][:2]))) for j in range(len(sub)))
    print(f"{len(runs)} runs x 30 s x 100 Hz ({steps} controller steps each, RK4 10 substeps)")
    print(f"  vectorised (verify.sim.simulate): {t_vec:8.2f} s  {len(runs) / t_vec:10.1f} runs/s  "
          f"{len(runs) * steps / t_vec:12.0f} controller steps/s")
    print(f"  solve_ivp loop, timed on {len(sub)} runs: {t_base:.2f} s -> extrapolated to {len(runs)} runs: "
          f"{t_base_all:8.1f} s  {len(runs) / t_base_all:10.2f} runs/s  {len(runs) * steps / t_base_all:12.0f} "
          "controller steps/s")
    print(f"  ratio: {t_base_all / t_vec:.0f}x faster (aim >= 50x; 1,000 runs < 30 s: "
          f"{'yes' if t_vec < 30 and len(runs) >= 1000 else 'no'})")
    print(f"  final-position agreement on the timed subset: max |diff| = {diff:.2e} m")
    return 0


if __name__ == "__main__":
    sys.exit(run(main))
