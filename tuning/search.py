"""Global-then-local gain search on requirements, and the honesty checks of its result.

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
import sys
import time

import numpy as np

from derivations.symbols import GAIN_NAMES

from . import requirements as R
from .objective import estimator_from_z, gains_from_z

HESSIAN = "limited-memory"
LOG_GAINS = (0, 1, 2, 3, 6)
"""Decision-vector entries that are logs of gains (xi1, xi2, k1, k2, c); alpha, beta are plain."""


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


def decisions(zs, names=()):
    """(gains (N, 7), estimator parameters: N dicts, or None without ``names``) of decision rows.

    Examples
    --------
    >>> g, e = decisions(np.array([[0.0] * 4 + [2.0, 0.5, 0.0, np.log(0.05)]]), ("lambda_sigma",))
    >>> g[0].tolist(), round(e[0]["lambda_sigma"], 6)
    ([1.0, 1.0, 1.0, 1.0, 2.0, 0.5, 1.0], 0.95)
    """
    zs = np.atleast_2d(np.asarray(zs, dtype=float))
    gains = np.array([gains_from_z(z) for z in zs])
    if not names:
        return gains, None
    return gains, [dict(zip(names, map(float, estimator_from_z(z, names)))) for z in zs]


def evaluate_decisions(requirements, scenarios, zs, names=(), progress=None):
    """Exact requirement values (`tuning.requirements.evaluate`) of decision rows ``zs``."""
    gains, est = decisions(zs, names)
    return R.evaluate(requirements, scenarios, gains, progress=progress, estimator=est)


def _per_requirement(g, owner, count):
    from .surrogates import per_requirement

    return per_requirement(g, owner, count)


def roles(requirements, bounds=None, objective=None):
    """What each requirement is in a polish: "hard", "soft" (minimised) or "off".

    Without ``bounds`` and ``objective``, each requirement's own kind. ``bounds`` ({index: bound})
    makes those requirements hard with a new bound; with ``objective`` (indices), only those are
    minimised and the other soft requirements are off (an epsilon-constraint problem).

    Examples
    --------
    >>> reqs = [R.Requirement("settle_time", 1.0), R.Requirement("chattering", 10.0, "hard"),
    ...         R.Requirement("steady_peak", 0.01)]
    >>> roles(reqs, bounds={1: 5.0}, objective=[0])
    ['soft', 'hard', 'off']
    """
    bounds = bounds or {}
    out = []
    for i, r in enumerate(requirements):
        if i in bounds:
            out.append("hard")
        elif objective is not None:
            out.append("soft" if i in objective else ("hard" if r.kind == "hard" else "off"))
        else:
            out.append(r.kind)
    return out


def polish(goals_fn, owner, requirements, starts, lower, upper, den_min=0.1, max_iter=60, tol=1e-6,
           max_seconds=None, log=None, hard_limit=1.0, bounds=None, objective=None):
    """IPOPT on the minimax problem (module docstring) from each start; list of dicts.

    ``hard_limit``: upper bound of the normalised hard goals (1, or a little less for a margin).
    ``bounds``, ``objective``: an epsilon-constraint problem instead (see `roles`)."""
    import casadi as ca

    from .surrogates import rebound

    role = roles(requirements, bounds, objective)
    hard = np.array([role[i] == "hard" for i in owner])
    soft = np.array([role[i] == "soft" for i in owner])
    z, t = ca.MX.sym("z", len(lower)), ca.MX.sym("t")
    goals, dens = goals_fn(z)
    if bounds:
        goals = ca.vertcat(*[rebound(requirements[i], goals[j], bounds[i]) if i in bounds else goals[j]
                             for j, i in enumerate(owner)])
    goals_of = ca.Function("goals_of", [z], [goals])
    soft_g = goals[np.flatnonzero(soft).tolist()] if soft.any() else ca.MX.zeros(0)
    hard_g = goals[np.flatnonzero(hard).tolist()] if hard.any() else ca.MX.zeros(0)
    n_soft = soft_g.shape[0]
    f = t + (1e-3 * ca.sum1(soft_g) / n_soft if n_soft else 0)
    g = ca.vertcat(soft_g - t, hard_g, dens)
    lbg = np.concatenate([np.full(n_soft, -np.inf), np.full(hard_g.shape[0], -np.inf), np.full(dens.shape[0], den_min)])
    ubg = np.concatenate([np.zeros(n_soft), np.full(hard_g.shape[0], hard_limit), np.full(dens.shape[0], np.inf)])
    opts = {"ipopt.hessian_approximation": HESSIAN, "ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes", "ipopt.max_iter": max_iter,
            "ipopt.tol": tol, "error_on_fail": False}
    if max_seconds:
        opts["ipopt.max_wall_time"] = float(max_seconds)
    solver = ca.nlpsol("minimax", "ipopt", {"x": ca.vertcat(z, t), "f": f, "g": g}, opts)
    out = []
    for n, z0 in enumerate(starts):
        g0 = np.array(goals_of(z0), dtype=float).ravel()
        t0 = float(np.max(g0[soft])) if n_soft else 0.0
        tic = time.perf_counter()
        try:
            sol = solver(x0=np.append(z0, t0), lbx=np.append(lower, -np.inf), ubx=np.append(upper, np.inf),
                         lbg=lbg, ubg=ubg)
            stats = solver.stats()
            status = stats["return_status"]
            zs = np.array(sol["x"], dtype=float).ravel()[:len(lower)]
            iters = int(stats["iter_count"])
            it = stats.get("iterations", {})
            # (iteration, objective t, primal and dual infeasibility): the convergence figure
            history = [(k, float(obj), float(pr), float(du)) for k, (obj, pr, du) in
                       enumerate(zip(it.get("obj", []), it.get("inf_pr", []), it.get("inf_du", [])))]
        except RuntimeError as err:
            status, zs, iters, history = f"error: {str(err).splitlines()[0]}", np.asarray(z0), 0, []
        out.append({"start": np.asarray(z0), "z": zs, "status": status, "iterations": iters,
                    "seconds": time.perf_counter() - tic, "history": history})
        if log:
            log(f"  IPOPT polish {n + 1}/{len(starts)}: {status}, {iters} iterations, "
                f"{time.perf_counter() - tic:.1f} s")
    return out


def bound_flags(z, lower, upper, rel=0.01, names=()):
    """Gains at or within ``rel`` of a bound: list of {gain, value, bound, side}.

    For the log-scaled gains (xi1, xi2, k1, k2, c) "within 1 %" is relative to the bound's value;
    for alpha and beta it is 1 % of their range; for the tuned estimator parameters ``names``
    (forgetting factors, z = log(1 - lambda)) it is relative to 1 - lambda at the bound.

    Examples
    --------
    >>> lo, hi = np.log([1e-2] * 7), np.log([1e2] * 7)
    >>> lo[4], hi[4], lo[5], hi[5] = 1.001, 3.0, 0.001, 0.999
    >>> z = np.array([np.log(99.5), 0, 0, 0, 2.0, 0.5, 0])
    >>> [f["gain"] for f in bound_flags(z, lo, hi)]
    ['xi1']
    """
    flags = []
    g, glo, ghi = gains_from_z(z), gains_from_z(lower), gains_from_z(upper)
    for i, name in enumerate(GAIN_NAMES):
        if i in LOG_GAINS:
            near_lo, near_hi = g[i] <= glo[i] * (1 + rel), g[i] >= ghi[i] * (1 - rel)
        else:
            width = ghi[i] - glo[i]
            near_lo, near_hi = g[i] <= glo[i] + rel * width, g[i] >= ghi[i] - rel * width
        if near_lo or near_hi:
            flags.append({"gain": name, "value": float(g[i]), "bound": float(glo[i] if near_lo else ghi[i]),
                          "side": "lower" if near_lo else "upper"})
    for i, name in enumerate(names):
        j = 7 + i
        value, at_lo, at_hi = (float(estimator_from_z(np.r_[np.zeros(7), x], (name,))[0])
                               for x in (z[j], lower[j], upper[j]))
        # z = log(1 - lambda): the lower end of z is the upper end of lambda
        near_hi_lambda = z[j] - lower[j] <= math.log(1 + rel)
        near_lo_lambda = upper[j] - z[j] <= -math.log(1 - rel)
        if near_lo_lambda or near_hi_lambda:
            flags.append({"gain": name, "value": value, "bound": at_hi if near_lo_lambda else at_lo,
                          "side": "lower" if near_lo_lambda else "upper"})
    return flags


def random_gains(n, lower, upper, rng):
    """``n`` gain sets uniform in the decision box (log-uniform for the log-scaled gains), (n, 7)."""
    return decisions(random_decisions(n, lower, upper, rng))[0]


def random_decisions(n, lower, upper, rng):
    """``n`` decision rows uniform in the box [lower, upper], (n, len(lower))."""
    return lower + rng.random((n, len(lower))) * (upper - lower)


def audit(requirements, scenarios, tuned_values, lower, upper, n=2000, seed=1, chunk=500, log=None, names=()):
    """Dominance audit: ``n`` random decisions (gains, and the estimator's ``names``) on the same
    scenarios with the exact law.

    Returns (dict, decision rows, values); the dict: samples, seed, dominating (count of sets no
    worse on every requirement and better on one), best_dominating (its gains and values, if any),
    best_random_score and its gains (and estimator parameters).
    """
    rng = np.random.default_rng(seed)
    zs = random_decisions(n, lower, upper, rng)
    gains, est = decisions(zs, names)
    values = np.empty((n, len(requirements)))
    t0 = time.perf_counter()
    for start in range(0, n, chunk):
        values[start:start + chunk] = evaluate_decisions(requirements, scenarios, zs[start:start + chunk], names)
        if log:
            log(f"  audit {min(start + chunk, n)}/{n} random gain sets (exact law), "
                f"{time.perf_counter() - t0:5.1f} s")
    dom = R.dominated_by(tuned_values, values)
    scores = R.score(requirements, values)
    best = int(np.argmin(scores))
    out = {"samples": n, "seed": seed, "dominating": int(np.sum(dom)), "dominated": bool(dom.any()),
           "best_random_score": float(scores[best]),
           "best_random_gains": dict(zip(GAIN_NAMES, map(float, gains[best])))}
    if est is not None:
        out["best_random_estimator"] = est[best]
    if dom.any():
        j = int(np.flatnonzero(dom)[np.argmin(scores[dom])])
        out["best_dominating"] = {"gains": dict(zip(GAIN_NAMES, map(float, gains[j]))),
                                  "values": [float(v) for v in values[j]]}
        if est is not None:
            out["best_dominating"]["estimator"] = est[j]
    return out, zs, values


def stderr_log(quiet):
    return (lambda *a: None) if quiet else (lambda *a: print(*a, file=sys.stderr, flush=True))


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
         threads=2, jit=True, hard_margin=0.97, max_seconds=None, log=None, sweep=None, estimator_names=()):
    """The whole search of the module docstring on ``scenarios`` (the tuning set, full length).

    Returns a dict: z (best decision vector), gains, estimator (the tuned estimator parameters
    ``estimator_names`` as a dict, or None without them), values_before / values_after (exact
    requirement values of the start and of the result), candidates (each re-evaluated
    candidate: origin, gains, exact score), polish (IPOPT runs), audit, bound_flags, seconds,
    pool (gains, values) and pool_estimator of every exactly evaluated set.

    ``hard_margin``: the surrogate hard goals are bounded by this (< 1) in the polish, since the
    smoothed single-substep model differs slightly from the exact law.
    ``sweep``: (objective index, constrained index, bounds) adds ``epsilon_front`` (`epsilon_front`).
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
                  max_seconds=max_seconds, log=log, hard_limit=hard_margin) if polish_count else []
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
            den_min, max_iter, max_seconds, hard_margin, log, names=names)
        result["seconds"]["epsilon_front"] = time.perf_counter() - t0 - sum(result["seconds"].values())
    return result


def epsilon_front(goals_fn, owner, requirements, scenarios, points, point_values, objective, constrained, eps,
                  lower, upper, den_min=0.1, max_iter=80, max_seconds=None, hard_margin=0.97, log=None, starts=2,
                  names=()):
    """Epsilon-constraint trade-off: for each bound ``e`` in ``eps`` on requirement ``constrained``,
    the best value of requirement ``objective`` subject to it and to every other hard requirement
    (the other soft ones ignored).

    Each problem is polished by IPOPT from the ``starts`` best population points (``points``,
    their normalised surrogate values ``point_values``, re-normalised by ``e``); the polished and
    starting points are then re-evaluated on the exact law and the best one that meets the
    constraints is kept. The bounds are taken in increasing order and each problem also starts
    from the previous bound's solution (feasible for a looser bound too), so the front is
    monotone unless IPOPT finds better from a population point. Returns a list of dicts (one per
    ``e``, increasing): bound, objective and constrained exact values, feasible, gains, origin
    (and the online estimator's tuned ``names`` as ``estimator``).
    """
    from dataclasses import replace

    from .surrogates import rebound

    log = log or (lambda *a: None)
    rq_c = requirements[constrained]
    out = []
    previous = None  # z of the last feasible solution
    for e in sorted(eps):
        role = roles(requirements, {constrained: e}, [objective])
        keep = [i for i, r in enumerate(role) if r != "off"]
        sub = [replace(requirements[i], kind=role[i], bound=(e if i == constrained else requirements[i].bound))
               for i in keep]
        v = point_values[:, keep].copy()
        v[:, keep.index(constrained)] = rebound(rq_c, point_values[:, constrained], e)
        first = np.argsort(R.score_normalised(sub, v), kind="stable")[:starts]
        starts_z = points[first] if previous is None else np.vstack([previous, points[first]])
        runs = polish(goals_fn, owner, requirements, starts_z, lower, upper, den_min, max_iter,
                      max_seconds=max_seconds, hard_limit=hard_margin, bounds={constrained: e}, objective=[objective])
        cands = [(f"polish {n + 1}", r["z"]) for n, r in enumerate(runs)] + \
            [(f"population #{n + 1}", points[i]) for n, i in enumerate(first)] + \
            ([("previous bound", previous)] if previous is not None else [])
        gains, est = decisions(np.array([z for _, z in cands]), names)
        exact = evaluate_decisions(requirements, scenarios, np.array([z for _, z in cands]), names)[:, keep]
        scores = R.score(sub, exact)
        j = int(np.argmin(scores))
        row = {"bound": float(e), "objective": float(exact[j, keep.index(objective)]),
               "constrained": float(exact[j, keep.index(constrained)]),
               "feasible": bool(scores[j] < 1e3), "origin": cands[j][0],
               "gains": dict(zip(GAIN_NAMES, map(float, gains[j]))), **({"estimator": est[j]} if est else {})}
        if row["feasible"]:
            previous = np.asarray(cands[j][1], dtype=float)
        out.append(row)
        log(f"  epsilon front: {rq_c.label} <= {e:g}: {requirements[objective].label} = {row['objective']:.4g}"
            f"{'' if row['feasible'] else ' (infeasible: a hard requirement missed)'}")
    return out


def pareto_front(requirements, values, axes):
    """Indices of the rows of ``values`` that meet every hard requirement and are not dominated
    on the columns ``axes`` (all minimised), sorted by the first axis.

    Examples
    --------
    >>> reqs = [R.Requirement("settle_time", 1.0), R.Requirement("chattering", 10.0)]
    >>> pareto_front(reqs, np.array([[1.0, 5.0], [2.0, 1.0], [2.0, 6.0]]), [0, 1]).tolist()
    [0, 1]
    """
    v = np.asarray(values, dtype=float)
    hard = [i for i, r in enumerate(requirements) if r.kind == "hard"]
    ok = np.all(np.isfinite(v[:, axes]), axis=1)
    if hard:
        ok &= np.all(v[:, hard] <= np.array([requirements[i].bound for i in hard]), axis=1)
    idx = np.flatnonzero(ok)
    pts = v[idx][:, axes]
    keep = [j for j in range(len(idx)) if not R.dominated_by(pts[j], np.delete(pts, j, axis=0)).any()]
    front = idx[keep]
    # one row per distinct point (duplicates, e.g. the adopted audit sample, appear once)
    _, first = np.unique(np.round(v[front][:, axes], 12), axis=0, return_index=True)
    front = front[np.sort(first)]
    return front[np.argsort(v[front, axes[0]], kind="stable")]
