"""The requirement-based tuning of a `tuning.problem.TuningProblem` (``--objective requirements``):
the search of `tuning.search` with the run's settings, and what gains.json records of it.

`requirement_search` adds to the search the ``--sweep`` epsilon-constraint front, the Pareto front
(``--pick K`` writes one of its rows) and the physical limit of each settle-time requirement;
`compare_reaching` (``--reaching all``) tunes every reaching law the same way and reports their
requirement values side by side.
"""
import math

import numpy as np

from common.errors import UserError
from derivations.reaching_law import REACHING_LAWS
from derivations.symbols import GAIN_NAMES
from tuning import requirements as R
from tuning import search
from tuning.audit import bound_flags
from tuning.decisions import decisions
from tuning.front import pareto_front
from tuning.objective import z_from_estimator, z_from_gains
from tuning.settings import rel


def problem_requirements(problem, scenarios, log=None):
    """(requirements, file) of a run on ``scenarios``: `tuning.requirements.requirements_for`, each relative
    bound made absolute on the start gains (the search's first point, `tuning.requirements.resolve_relative`)."""
    s = problem.settings
    reqs, used = R.requirements_for(s.requirements, [x.name for x in scenarios])
    relative = [r.relative for r in reqs]
    if any(relative):
        lower, upper = problem.full_box()
        gains, est = decisions(np.clip(problem.start_z(), lower, upper), problem.est_names)
        reqs = R.resolve_relative(reqs, scenarios, gains[0], est[0] if est else None)
        if log:
            log("  bounds relative to the start gains: " + "; ".join(
                f"{r.label} = {r.bound:.4g} {r.unit}" for r, was in zip(reqs, relative) if was))
    return reqs, used


def compare_reaching(problem, log, statuses=None):
    """Tune every reaching law (no audit) on ``problem`` (whose scenarios keep their files' laws).

    Returns (requirements, {law: {score, gains, estimator (if tuned), values {label: value}}})."""
    s = problem.settings
    reqs, _ = problem_requirements(problem, problem.tune_full)
    lower, upper = problem.full_box()
    out = {}
    for fam in REACHING_LAWS:
        tune = problem.with_law(fam).tune
        log(f"reaching law {fam}:")
        r = search.tune(tune, reqs, lower, upper, problem.start_z(), s.variant, fam, s.substeps, s.den_min,
                        s.population, s.polish, max_iter=s.max_iter, audit_samples=0, seed=s.seed, threads=s.threads,
                        jit=not s.no_jit, log=log, estimator_names=problem.est_names, statuses=statuses)
        out[fam] = {"score": float(R.score(reqs, r["values_after"])[0]),
                    "gains": dict(zip(GAIN_NAMES, map(float, r["gains"]))),
                    **({"estimator": r["estimator"]} if r["estimator"] else {}),
                    "values": {q.label: float(v) for q, v in zip(reqs, r["values_after"])}}
    return reqs, out


def _sweep(settings, reqs, used):
    """``--sweep`` as `tuning.search.tune` takes it: (settle-time index, constrained index, bounds)."""
    if settings.sweep is None:
        return None
    metric, eps = settings.sweep
    settle = next((i for i, q in enumerate(reqs) if q.metric == "settle_time"), None)
    constrained = next((i for i, q in enumerate(reqs) if q.metric == metric), None)
    if settle is None or constrained is None or settle == constrained:
        raise UserError(f"--sweep {metric}: the requirements ({rel(used)}) need a settle_time requirement "
                        f"and a {metric} requirement")
    return settle, constrained, list(eps)


def requirement_search(problem, log, pareto_png=None, statuses=None):
    """The requirement-based search on ``problem`` (its law set) and what gains.json records of it.

    Returns {results: the IPOPT polishes, best: the chosen point, record: gains.json's requirement
    entries, estimator: the tuned estimator parameters or None}. Figures of the fronts are drawn
    beside ``pareto_png`` when given; ``statuses`` collects IPOPT's return statuses.
    """
    s = problem.settings
    tune = problem.tune
    reqs, used = problem_requirements(problem, tune)
    log(f"requirements: {rel(used)}")
    names = problem.est_names
    lower, upper = problem.full_box()
    if names:
        log(f"  tuning the online estimator's {', '.join(names)} with the gains")
    log(f"requirements search: {len(reqs)} requirements, Latin hypercube of {s.population}, {s.polish} IPOPT polishes, "
        f"audit of {s.audit}")
    sweep = _sweep(s, reqs, used)
    r = search.tune(tune, reqs, lower, upper, problem.start_z(), s.variant, s.reaching, s.substeps, s.den_min,
                    s.population, s.polish, max_iter=s.max_iter, audit_samples=s.audit, seed=s.seed,
                    threads=s.threads, jit=not s.no_jit, max_seconds=s.max_seconds, log=log, sweep=sweep,
                    estimator_names=names, statuses=statuses)
    eps_front = None
    if sweep is not None:
        eps_front = {"objective": reqs[sweep[0]].label, "objective_unit": reqs[sweep[0]].unit,
                     "constrained": reqs[sweep[1]].label, "constrained_unit": reqs[sweep[1]].unit,
                     "rows": r["epsilon_front"]}
        if pareto_png is not None:
            from tuning.plots import plot_epsilon_front

            plot_epsilon_front(eps_front, pareto_png.with_name("epsilon_front.png"))
    front = _pareto(reqs, tune, r)
    if s.pick is not None:
        if front is None or not 0 <= s.pick < len(front["rows"]):
            size = 0 if front is None else len(front["rows"])
            raise UserError(f"--pick {s.pick}: the Pareto front has {size} rows (0..{size - 1})")
        row = front["rows"][s.pick]
        est = row.get("estimator")
        r.update(gains=np.array(row["gains_vector"]), estimator=est,
                 z=np.r_[z_from_gains(row["gains_vector"]), z_from_estimator(est or {}, names)],
                 values_after=np.array(row["values"]), origin=f"Pareto front row {s.pick}")
        r["bound_flags"] = bound_flags(r["z"], lower, upper, names=names)
    if front is not None:
        front["picked"] = s.pick
        written = [n for n, q in enumerate(front["rows"]) if np.allclose(q["gains_vector"], r["gains"], rtol=1e-12)
                   and q.get("estimator") == r["estimator"]]
        front["written_row"] = written[0] if written else None
        if pareto_png is not None and front["rows"]:  # empty when no evaluated set meets every hard requirement
            from tuning.plots import plot_pareto

            plot_pareto(np.array([[q[a] for a in ("transient", "chattering", "robustness")] for q in front["rows"]]),
                        front["labels"], front["written_row"], pareto_png)
        for q in front["rows"]:
            q.pop("gains_vector")
    score = float(R.score(reqs, r["values_after"])[0])
    results = [{"status": p["status"], "z": p["z"], "iterations": p["iterations"],
                "cost": p["history"][-1][1] if p["history"] else math.nan,  # the surrogate minimax value
                "history": p["history"],
                "start": p["start"], "seconds": p["seconds"]} for p in r["polish"]]
    best = {"status": f"chosen: {r['origin']}", "z": r["z"], "cost": score, "iterations":
            sum(p["iterations"] for p in r["polish"]), "start": z_from_gains(problem.first.as_tuple())}
    record = {
        "requirements_file": rel(used),
        "requirements": search.requirement_table(reqs, r["values_before"], r["values_after"]),
        "requirement_score": {"before": float(R.score(reqs, r["values_before"])[0]), "after": score},
        "audit": r.get("audit", {"samples": 0}),
        "bound_flags": r["bound_flags"],
        "search": {"population": r["population"], "candidates": r["candidates"], "seconds": r["seconds"]},
        "pareto": front,
    }
    if eps_front is not None:
        record["epsilon_front"] = eps_front
    if not s.no_physical_limit:
        record["physical_limit"] = _physical_limits(reqs, tune, r["values_after"], log)
    return {"results": results, "best": best, "record": record, "estimator": r["estimator"]}


def _pareto(reqs, tune, r):
    """Pareto front over (first settle-time, first chattering, first wrong-estimate steady-peak
    requirement) of every exactly evaluated gain set; None if the file lacks one of the three."""
    by_name = {s.name: s for s in tune}
    settle = next((i for i, q in enumerate(reqs) if q.metric == "settle_time"), None)
    chatter = next((i for i, q in enumerate(reqs) if q.metric == "chattering"), None)
    robust = next((i for i, q in enumerate(reqs) if q.metric == "steady_peak" and q.scenario in by_name
                   and by_name[q.scenario].estimate.mode != "exact"), None)
    if None in (settle, chatter, robust):
        return None
    gains, values = r["pool"]
    est = r.get("pool_estimator")
    axes = [settle, chatter, robust]
    idx = pareto_front(reqs, values, axes)
    rows = [{"transient": float(values[j, settle]), "chattering": float(values[j, chatter]),
             "robustness": float(values[j, robust]), "gains": dict(zip(GAIN_NAMES, map(float, gains[j]))),
             "gains_vector": [float(x) for x in gains[j]], "values": [float(x) for x in values[j]],
             **({"estimator": est[j]} if est else {})} for j in idx]
    labels = [f"{reqs[settle].label} [{reqs[settle].unit}]", f"{reqs[chatter].label} [{reqs[chatter].unit}]",
              reqs[robust].label]  # the third's unit (m) is shown in mm by the summary
    return {"labels": labels, "rows": rows, "pool_size": int(len(values))}


def _physical_limits(reqs, tune, values, log):
    """Minimum-time intercept (pose and position) of each settle-time requirement's scenario."""
    from tuning.physical_limit import scenario_minimum_time

    by_name = {s.name: s for s in tune}
    out = {}
    for r, v in zip(reqs, values):
        if r.metric != "settle_time" or r.scenario is None or r.scenario in out:
            continue
        s = by_name[r.scenario]
        try:
            pose = scenario_minimum_time(s, "pose", with_slip=True).time
            position = scenario_minimum_time(s, "position", with_slip=True).time
        except UserError as err:
            log(f"  physical limit of {s.name}: {err}")
            continue
        out[r.scenario] = {"min_time_pose": pose, "min_time_position": position, "settle_time": float(v),
                           "band": r.band, "settle_over_min_time_pose": float(v) / pose}
        log(f"  physical limit of {s.name}: {pose:.3f} s to the pose, {position:.3f} s to the position")
    return out
