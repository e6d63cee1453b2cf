"""Benchmark: the requirement tuner (Latin hypercube + IPOPT minimax, `tuning.search`) against
scipy's differential evolution on the same objective, scenarios and bounds.

``python -m verify.bench.requirement_tuning [--population 2048] [--de-maxiter 60] [--popsize 10]``;
registered in `make bench`. The objective is the systune-like score of the compiled CasADi
requirement surrogates (max normalised soft goal when every hard goal is met, else 1e3 (1 + the
largest hard goal)); DE evaluates its whole population in one threaded mapped call. Both results
are then scored on the exact, unsmoothed law. Prints surrogate score, exact score, wall time and
evaluations of each.
"""
import argparse
import sys
import time

import numpy as np

from common.cli import description, run
from derivations.gains import DEFAULT_GAINS


def main(argv=None):
    from scipy.optimize import differential_evolution

    from tuning import requirements as R
    from tuning import search
    from tuning.objective import gains_from_z, scenario_data, z_from_gains
    from tuning.problem import bounds, default_scenario_files, load_set
    from tuning.settings import TuningSettings
    from tuning.surrogates import build_goals

    p = argparse.ArgumentParser(prog="python -m verify.bench.requirement_tuning", description=description(__doc__))
    p.add_argument("--population", type=int, default=2048, help="the tuner's Latin-hypercube size")
    p.add_argument("--polish", type=int, default=2, help="the tuner's IPOPT polishes")
    p.add_argument("--de-maxiter", type=int, default=60, help="DE generations at most")
    p.add_argument("--popsize", type=int, default=10, help="DE population per dimension")
    args = p.parse_args(argv)

    lower, upper = bounds(TuningSettings())
    law = {"variant": "exact", "reaching": "tanh"}
    scenarios = [s.with_(controller=law) for s in load_set(default_scenario_files()["tune"])]
    reqs = R.load_requirements()
    print(f"problem: {len(scenarios)} scenarios, {len(reqs)} requirements, 7 gains; exact/tanh law", flush=True)
    t0 = time.perf_counter()
    fn, owner = build_goals([scenario_data(s, 1) for s in scenarios], reqs)
    t_build = time.perf_counter() - t0

    t0 = time.perf_counter()
    tuned = search.tune(scenarios, reqs, lower, upper, z_from_gains(DEFAULT_GAINS.as_tuple()),
                        population_size=args.population, polish_count=args.polish, audit_samples=0)
    t_tuner = time.perf_counter() - t0
    tuner_evals = args.population + sum(r["iterations"] for r in tuned["polish"])

    width = len(lower) * args.popsize
    mapped = fn.map(width, "thread", 2)
    count = [0]

    def surrogate_score(zs):
        zs = zs.reshape(len(lower), -1)
        count[0] += zs.shape[1]
        out = []
        for k in range(0, zs.shape[1], width):
            chunk = zs[:, k:k + width]
            n = chunk.shape[1]
            g, _ = mapped(np.hstack([chunk, np.repeat(chunk[:, :1], width - n, axis=1)]))
            v = search._per_requirement(np.array(g, dtype=float).T[:n], owner, len(reqs))
            out.append(np.minimum(R.score_normalised(reqs, v), 1e9))
        return np.concatenate(out)

    t0 = time.perf_counter()
    de = differential_evolution(surrogate_score, list(zip(lower, upper)), maxiter=args.de_maxiter,
                                popsize=args.popsize, seed=0, polish=False, tol=1e-8, vectorized=True,
                                updating="deferred")
    t_de = time.perf_counter() - t0
    exact = R.score(reqs, R.evaluate(reqs, scenarios, np.array([tuned["gains"], gains_from_z(de.x)])))
    s_tuner = float(surrogate_score(np.asarray(tuned["z"]).reshape(-1, 1))[0])
    print(f"one-off build of the surrogates (JIT): {t_build:.1f} s")
    print(f"{'method':40s} {'surrogate':>10s} {'exact':>9s} {'wall s':>8s}  evaluations")
    print(f"{'tuner (LHS ' + str(args.population) + ' + IPOPT x' + str(args.polish) + ')':40s} {s_tuner:10.4g} "
          f"{exact[0]:9.4g} {t_tuner:8.1f}  {tuner_evals} (+ exact choice)")
    print(f"{'differential_evolution (vectorised)':40s} {de.fun:10.4g} {exact[1]:9.4g} {t_de:8.1f}  {count[0]}")
    return 0


if __name__ == "__main__":
    sys.exit(run(main))
