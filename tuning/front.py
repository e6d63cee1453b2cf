"""Trade-offs of the requirement search: the Pareto front of the evaluated gain sets, and the
epsilon-constraint front of ``--sweep``.

`pareto_front` keeps the exactly evaluated sets that meet every hard requirement and that no other
set beats on the chosen axes (settle time, chattering, error under a wrong slip estimate).
`epsilon_front` solves one IPOPT polish per bound on a constrained requirement and keeps, per
bound, the best exactly evaluated candidate that meets it.
"""
import numpy as np

from derivations.symbols import GAIN_NAMES

from . import requirements as R
from .decisions import decisions, evaluate_decisions
from .polish import polish, roles


def epsilon_front(goals_fn, owner, requirements, scenarios, points, point_values, objective, constrained, eps,
                  lower, upper, den_min=0.1, max_iter=80, max_seconds=None, hard_margin=0.97, log=None, starts=2,
                  names=(), statuses=None):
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
    (and the online estimator's tuned ``names`` as ``estimator``). Each polish's IPOPT return status
    is appended to ``statuses`` when given.
    """
    from .surrogates import rebound

    log = log or (lambda *a: None)
    rq_c = requirements[constrained]
    out = []
    previous = None  # z of the last feasible solution
    for e in sorted(eps):
        role = roles(requirements, {constrained: e}, [objective])
        keep = [i for i, r in enumerate(role) if r != "off"]
        # the sub-problem's requirements: each kept one in its role, the constrained one at bound e (the
        # values are valid by construction; `Schema.replaced` would re-parse every field, unset ones too)
        sub = [requirements[i].model_copy(update={"kind": role[i],
                                                  "bound": e if i == constrained else requirements[i].bound})
               for i in keep]
        v = point_values[:, keep].copy()
        v[:, keep.index(constrained)] = rebound(rq_c, point_values[:, constrained], e)
        first = np.argsort(R.score_normalised(sub, v), kind="stable")[:starts]
        starts_z = points[first] if previous is None else np.vstack([previous, points[first]])
        runs = polish(goals_fn, owner, requirements, starts_z, lower, upper, den_min, max_iter,
                      max_seconds=max_seconds, hard_limit=hard_margin, bounds={constrained: e}, objective=[objective],
                      statuses=statuses)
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
