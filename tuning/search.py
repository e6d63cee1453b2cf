"""Global-then-local gain search on requirements, and the honesty checks of its result.

`tune` runs the four stages below; the polish is `tuning.polish`, the checks `tuning.audit`, the
trade-offs (Pareto and epsilon-constraint fronts) `tuning.front`, the decision vector `tuning.decisions`.

1. Population: a seeded Latin hypercube over the whole bounded decision space (`latin_hypercube`;
   half of it over a central sub-box),
   every point's smooth requirement goals (`tuning.surrogates`) evaluated by the compiled CasADi
   function mapped over the batch (``Function.map``, threads).
2. Polish: IPOPT from the best few points on the systune-like problem
   minimise t + 1e-3 mean(soft) s.t. soft_i(z) <= t, hard_j(z) <= 1, softmin(1 + c X_e) >= den_min.
3. Choice: the polished points and the best population points are re-evaluated on the exact,
   unsmoothed law (`tuning.requirements.evaluate`); the best exact score wins.
4. Checks: `bound_flags` (a gain within 1 % of a bound) and `audit` (N random gain sets run on
   the same scenarios with the exact law: does any beat the result on every requirement?).

With online scenarios in the set the decision vector is the 7 gains followed by the online
estimator's tuned parameters (``estimator_names``, `tuning.objective.ESTIMATOR_TUNABLE`): every
stage -- population, polish, exact choice, audit, Pareto pool -- searches and records both.
"""
import math
import time

import numpy as np

from derivations.symbols import GAIN_NAMES

from . import requirements as R
from .audit import audit, bound_flags
from .decisions import decisions, evaluate_decisions
from .front import epsilon_front
from .polish import polish


def latin_hypercube(n, lower, upper, rng):
    """``n`` points of a Latin hypercube in the box [lower, upper] (one point per stratum per axis).

    Examples
    --------
    >>> p = latin_hypercube(4, np.zeros(2), np.ones(2), np.random.default_rng(0))
    >>> sorted((p[:, 0] * 4).astype(int).tolist())
    [0, 1, 2, 3]
    """
    d = len(lower)
    u = (np.stack([rng.permutation(n) for _ in range(d)], axis=1) + rng.random((n, d))) / n
    return lower + u * (upper - lower)


def population(goals_fn, owner, requirements, points, threads=2, den_min=0.1, log=None, batch=256):
    """Surrogate score of every point (rows of ``points`` in z space), in mapped batches.

    Returns (scores (N,), normalised per-requirement values (N, R)); a point whose goals are not
    finite scores inf. (The singular set is a requirement here, ``singular_time``; IPOPT's
    polish also keeps softmin(1 + c X_e) >= den_min.)
    """
    n = len(points)
    scores, values = np.empty(n), np.empty((n, len(requirements)))
    size = min(batch, n)
    mapped = goals_fn.map(size, "thread", threads) if threads > 1 else goals_fn.map(size)
    t0 = time.perf_counter()
    for start in range(0, n, size):
        chunk = points[start:start + size]
        pad = size - len(chunk)
        zs = np.vstack([chunk, np.repeat(chunk[-1:], pad, axis=0)]) if pad else chunk
        g, dm = mapped(zs.T)
        g = np.array(g, dtype=float).T[:len(chunk)]
        dm = np.array(dm, dtype=float).T[:len(chunk)]
        v = per_req = _per_requirement(g, owner, len(requirements))
        s = R.score_normalised(requirements, v)
        s = np.where(np.all(np.isfinite(per_req), axis=1), s, np.inf)
        scores[start:start + len(chunk)] = s
        values[start:start + len(chunk)] = v
        if log:
            log(f"  population {start + len(chunk)}/{n}: best surrogate score {np.min(scores[:start + len(chunk)]):.4g}"
                f"  elapsed {time.perf_counter() - t0:5.1f} s")
    return scores, values


def _per_requirement(g, owner, count):
    from .surrogates import per_requirement

    return per_requirement(g, owner, count)


def requirement_table(requirements, before, after):
    """Rows (label, kind, unit, bound, before, after, margin %, pass) for the summary; margin is
    (bound - after) / bound in %, positive when met."""
    rows = []
    for r, b, a in zip(requirements, before, after):
        margin = (r.bound - a) / r.bound * 100 if math.isfinite(a) else -math.inf
        rows.append({"requirement": r.label, "metric": r.metric, "scenario": r.scenario or "all", "kind": r.kind,
                     "unit": r.unit, "bound": r.bound, "before": float(b), "after": float(a),
                     "margin_percent": float(margin), "met": bool(a <= r.bound)})
    return rows


def tune(scenarios, requirements, lower, upper, start_z, variant="exact", reaching="tanh", substeps=1,
         den_min=0.1, population_size=2048, polish_count=2, keep=8, max_iter=80, audit_samples=2000, seed=0,
         threads=2, jit=True, hard_margin=0.97, max_seconds=None, log=None, sweep=None, estimator_names=(),
         statuses=None):
    """The whole search of the module docstring on ``scenarios`` (the tuning set, full length).

    Returns a dict: z (best decision vector), gains, estimator (the tuned estimator parameters
    ``estimator_names`` as a dict, or None without them), values_before / values_after (exact
    requirement values of the start and of the result), candidates (each re-evaluated
    candidate: origin, gains, exact score), polish (IPOPT runs), audit, bound_flags, seconds,
    pool (gains, values) and pool_estimator of every exactly evaluated set.

    ``hard_margin``: the surrogate hard goals are bounded by this (< 1) in the polish, since the
    smoothed single-substep model differs slightly from the exact law.
    ``sweep``: (objective index, constrained index, bounds) adds ``epsilon_front`` (`epsilon_front`).
    ``statuses``: a list every IPOPT run's return status is appended to (`tuning.ipopt.status_line`).
    """
    from .objective import scenario_data
    from .surrogates import build_goals

    names = tuple(estimator_names)
    log = log or (lambda *a: None)
    t0 = time.perf_counter()
    rng = np.random.default_rng(seed)
    datas = [scenario_data(s, substeps) for s in scenarios]
    goals_fn, owner = build_goals(datas, requirements, variant, reaching, substeps, jit=jit, estimator_names=names)
    t_build = time.perf_counter() - t0
    log(f"  built the requirement surrogates ({len(owner)} goals on {len(datas)} scenarios) in {t_build:.1f} s")
    # Half the population over the whole box, half over a central box (gains 0.05..50, c 0.1..20,
    # alpha 1.001..3, beta 0.001..0.999, clipped to the bounds; the estimator's whole range),
    # where the useful sets are denser.
    c_lo = np.clip(np.r_[[math.log(0.05)] * 4 + [1.001, 0.001, math.log(0.1)], lower[7:]], lower, upper)
    c_hi = np.clip(np.r_[[math.log(50.0)] * 4 + [3.0, 0.999, math.log(20.0)], upper[7:]], lower, upper)
    wide = population_size - 1 - population_size // 2  # the start is the first member
    points = np.vstack([np.clip(start_z, lower, upper), latin_hypercube(max(wide, 0), lower, upper, rng),
                        latin_hypercube(population_size // 2, np.minimum(c_lo, c_hi), np.maximum(c_lo, c_hi), rng)])
    scores, pop_values = population(goals_fn, owner, requirements, points, threads, den_min, log)
    order = np.argsort(scores, kind="stable")
    t_pop = time.perf_counter() - t0 - t_build
    runs = polish(goals_fn, owner, requirements, points[order[:polish_count]], lower, upper, den_min, max_iter,
                  max_seconds=max_seconds, log=log, hard_limit=hard_margin, statuses=statuses) if polish_count else []
    t_polish = time.perf_counter() - t0 - t_build - t_pop
    cands = [("start", points[0])] + [(f"polish {n + 1}", r["z"]) for n, r in enumerate(runs)] + \
        [(f"population #{n + 1}", points[i]) for n, i in enumerate(order[:keep])]
    zs = np.array([z for _, z in cands])
    gains, est = decisions(zs, names)
    log(f"  re-evaluating {len(cands)} candidates on the exact law")
    values = evaluate_decisions(requirements, scenarios, zs, names)
    exact = R.score(requirements, values)
    best = int(np.argmin(exact))
    result = {"z": np.asarray(cands[best][1]), "gains": gains[best], "estimator": est[best] if est else None,
              "origin": cands[best][0], "values_before": values[0], "values_after": values[best],
              "candidates": [{"origin": o, "gains": dict(zip(GAIN_NAMES, map(float, g))), "exact_score": float(s),
                              **({"estimator": est[n]} if est else {})}
                             for n, ((o, _), g, s) in enumerate(zip(cands, gains, exact))],
              "polish": runs, "population": {"size": int(population_size), "seed": int(seed),
                                             "best_surrogate_score": float(scores[order[0]])}}
    t_eval = time.perf_counter() - t0 - t_build - t_pop - t_polish
    pool_z, pool_values = zs, values
    if audit_samples:
        aud, a_zs, a_values = audit(requirements, scenarios, values[best], lower, upper, audit_samples,
                                    seed + 1, log=log, names=names)
        if aud["dominated"]:  # adopt the audit's best dominating set: it is better on every requirement
            j = int(np.flatnonzero(R.dominated_by(values[best], a_values))[
                np.argmin(R.score(requirements, a_values[R.dominated_by(values[best], a_values)]))])
            a_gains, a_est = decisions(a_zs[j:j + 1], names)
            result.update(z=np.array(a_zs[j]), gains=a_gains[0], estimator=a_est[0] if a_est else None,
                          origin="audit sample", values_after=a_values[j])
            still = R.dominated_by(a_values[j], a_values)
            aud.update(adopted_dominating_sample=True, dominating_after_adoption=int(np.sum(still)),
                       dominated=bool(still.any()))
        result["audit"] = aud
        pool_z, pool_values = np.vstack([zs, a_zs]), np.vstack([values, a_values])
    result["pool"] = (decisions(pool_z)[0], pool_values)
    result["pool_estimator"] = decisions(pool_z, names)[1]
    result["bound_flags"] = bound_flags(result["z"], lower, upper, names=names)
    t_audit = time.perf_counter() - t0 - t_build - t_pop - t_polish - t_eval
    result["seconds"] = {"build": t_build, "population": t_pop, "polish": t_polish, "exact_choice": t_eval,
                         "audit": t_audit}
    if sweep is not None:
        objective, constrained, eps = sweep
        result["epsilon_front"] = epsilon_front(
            goals_fn, owner, requirements, scenarios, points, pop_values, objective, constrained, eps, lower, upper,
            den_min, max_iter, max_seconds, hard_margin, log, names=names, statuses=statuses)
        result["seconds"]["epsilon_front"] = time.perf_counter() - t0 - sum(result["seconds"].values())
    return result
