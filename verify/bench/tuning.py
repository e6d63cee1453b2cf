"""Benchmark: the tuning objective minimised by IPOPT (exact derivatives) and by scipy's
differential evolution (derivative-free baseline), same scenarios, bounds and objective.

``python -m verify.bench.tuning [--horizon 4] [--de-maxiter 300] [--popsize 10]``; registered in
`make bench`. Both minimise the smoothed CasADi model (JIT-compiled, the scenario map on two
threads) over the default tuning set truncated to ``--horizon`` seconds; DE handles the
singular-set constraint as a quadratic penalty (it has no interior-point machinery), IPOPT as a
constraint. DE (population evaluated in one threaded call) stops once it is within 0.1 % of
IPOPT's cost, so the times compare equal results. Prints cost, wall time, work and the ratios;
IPOPT's one-off derivative build (JIT compilation) is shown apart.
"""
import argparse
import sys
import time

import numpy as np
from scipy.optimize import differential_evolution

from common.cli import description, run
from derivations.gains import DEFAULT_GAINS
from tuning import ipopt
from tuning.objective import Weights, build_objective, scenario_data
from tuning.problem import bounds, default_scenario_files, load_set, start_points
from tuning.settings import TuningSettings
from tuning.smoothing import Smoothing


def main(argv=None):


    p = argparse.ArgumentParser(prog="python -m verify.bench.tuning", description=description(__doc__))
    p.add_argument("--horizon", type=float, default=4.0, help="seconds of each tuning scenario")
    p.add_argument("--starts", type=int, default=1, help="IPOPT starts (the first is the default gains)")
    p.add_argument("--de-maxiter", type=int, default=300,
                   help="DE generations at most (it stops on reaching IPOPT's cost)")
    p.add_argument("--popsize", type=int, default=10, help="DE population per dimension")
    args = p.parse_args(argv)

    defaults = TuningSettings()
    lower, upper = bounds(defaults)
    law = {"variant": "exact", "reaching": "tanh"}
    scenarios = [s.with_(controller=law) for s in load_set(default_scenario_files()["tune"], args.horizon)]
    datas = [scenario_data(s, 1) for s in scenarios]
    f = build_objective(datas, Weights(), "exact", "tanh", 1, Smoothing(), parallel=True, jit=True)
    den_min = defaults.den_min
    print(f"problem: {len(datas)} scenarios x {datas[0].steps} steps, 7 gains; exact/tanh law", flush=True)

    starts = start_points(DEFAULT_GAINS.as_tuple(), args.starts, 0, lower, upper)
    runs = {}
    t0 = time.perf_counter()
    results = ipopt.solve(f, starts, lower, upper, den_min, 500, 1e-6, True)
    total = time.perf_counter() - t0
    best = min(results, key=lambda r: r["cost"])
    runs["tol 1e-6 (the tuner's)"] = (best, total - results[0]["setup_seconds"], results[0]["setup_seconds"],
                                      sum(r["iterations"] for r in results))
    target = best["cost"]

    count = [0]
    width = len(lower) * args.popsize  # DE's population: one mapped call evaluates all of it
    fmap = f.map(width, "thread", 2)
    reached = [None]

    def penalised(zs):
        zs = zs.reshape(len(lower), -1)
        count[0] += zs.shape[1]
        out = []
        for k in range(0, zs.shape[1], width):
            chunk = zs[:, k:k + width]
            n = chunk.shape[1]
            J, g, _ = fmap(np.hstack([chunk, np.repeat(chunk[:, :1], width - n, axis=1)]))
            J, g = np.array(J).ravel()[:n], np.array(g)[:, :n]
            viol = np.sum(np.maximum(den_min - g, 0.0) ** 2, axis=0)
            out.append(np.where(np.isfinite(J), J + 1e3 * viol, 1e6))
        out = np.concatenate(out)
        if reached[0] is None and np.min(out) <= target * 1.001:
            reached[0] = time.perf_counter() - t0
        return out

    t0 = time.perf_counter()
    def reached_ipopt(intermediate_result):
        return reached[0] is not None  # True stops DE: the time to equal IPOPT is what is compared

    de = differential_evolution(penalised, list(zip(lower, upper)), maxiter=args.de_maxiter, popsize=args.popsize,
                                seed=0, polish=False, tol=1e-8, vectorized=True, updating="deferred",
                                callback=reached_ipopt)
    t_de = time.perf_counter() - t0
    J_de = float(f(de.x)[0])

    print(f"{'method':38s} {'cost':>12s} {'wall s':>8s}  work; status")
    for label, (best, secs, setup, iters) in runs.items():
        print(f"{'IPOPT exact Hessian, ' + label:38s} {best['cost']:12.7g} {secs:8.2f}  {iters} iterations "
              f"(+{setup:.1f} s one-off derivative build/JIT); {best['status']}")
    print(f"{'differential_evolution (vectorised)':38s} {J_de:12.7g} {t_de:8.2f}  {count[0]} evaluations; {de.message}")
    when = f"{reached[0]:.2f} s" if reached[0] is not None else "never"
    print(f"DE reached within 0.1 % of the IPOPT cost after: {when}")
    for label, (best, secs, _, _) in runs.items():
        print(f"IPOPT ({label}) vs DE: cost ratio DE/IPOPT {J_de / best['cost']:.4f}, "
              f"time ratio DE/IPOPT {t_de / secs:.1f}x (warm; {t_de / (secs + runs[label][2]):.1f}x with the build)")
    return 0


if __name__ == "__main__":
    sys.exit(run(main))
