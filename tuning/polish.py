"""IPOPT polish of the requirement search: from a few good points, the systune-like minimax

    minimise t + 1e-3 mean(soft) s.t. soft_i(z) <= t, hard_j(z) <= hard_limit, softmin(1 + c X_e) >= den_min

on the smooth requirement goals (`tuning.surrogates`), or an epsilon-constraint variant of it
(`roles`). Limited-memory Hessian; options and return statuses as in `tuning.ipopt`.
"""
import time

import numpy as np

from .ipopt import options

HESSIAN = "limited-memory"


def roles(requirements, bounds=None, objective=None):
    """What each requirement is in a polish: "hard", "soft" (minimised) or "off".

    Without ``bounds`` and ``objective``, each requirement's own kind. ``bounds`` ({index: bound})
    makes those requirements hard with a new bound; with ``objective`` (indices), only those are
    minimised and the other soft requirements are off (an epsilon-constraint problem).

    Examples
    --------
    >>> from tuning import requirements as R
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
           max_seconds=None, log=None, hard_limit=1.0, bounds=None, objective=None, statuses=None):
    """IPOPT on the minimax problem (module docstring) from each start; list of dicts.

    ``hard_limit``: upper bound of the normalised hard goals (1, or a little less for a margin).
    ``bounds``, ``objective``: an epsilon-constraint problem instead (see `roles`).
    ``statuses``: a list each run's IPOPT return status is appended to (`tuning.ipopt.status_line`)."""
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
    opts = options(max_iter, tol, HESSIAN, max_seconds)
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
        if statuses is not None:
            statuses.append(status)
        if log:  # how the polishes ended is said once, by the summary (`tuning.ipopt.status_line`)
            log(f"  IPOPT polish {n + 1}/{len(starts)}: {iters} iterations, {time.perf_counter() - tic:.1f} s")
    return out
