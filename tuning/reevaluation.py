"""The exact re-evaluation of a tuning result: the start and the tuned gains on the exact, unsmoothed
law (`verify.sim.simulate`), on the tuning set, the held-out set and the target runs.

Every run gets the weighted cost's components (`tuning.objective.exact_costs`), its total and every
metric of `verify.sim.metrics`; the target runs are also scored against the paper's goals (`TARGETS`).
"""
from dataclasses import dataclass

import numpy as np

from tuning.objective import exact_costs, total_cost
from tuning.requirements import with_estimator
from verify.sim.metrics import batch_metrics
from verify.sim.simulate import simulate

TARGETS = {
    "paper_circle_noslip": ("pos_err_0.6", 0.002, "position error at 0.6 s without slip"),
    "paper_circle_sigma5deg": ("ss_peak", 0.001, "steady-state peak error, known 5 deg slip"),
    "paper_circle_sigma5deg_est70": ("ss_peak", 0.010, "steady-state peak error, estimate 30 % low"),
}
"""Target run -> (metric of `verify.sim.metrics`, the paper's goal in its unit (m), what it is)."""


def evaluate(scenarios, gains, weights, estimator=None):
    """Exact (unsmoothed) re-evaluation: cost, components and `verify.sim.metrics` per scenario
    (online scenarios with the estimator parameters ``estimator``, a dict, when given)."""
    return evaluate_many([(scenarios, gains, estimator)], weights)[0]


def evaluate_many(jobs, weights):
    """`evaluate` of several (scenarios, gains, estimator) jobs in one simulation call (runs that
    share rate and duration share one vectorised loop): a list of (metrics, runs), one per job."""
    flat, owner, rows = [], [], []
    for n, (scenarios, gains, estimator) in enumerate(jobs):
        for s in scenarios:
            flat.append(with_estimator(s, estimator))
            owner.append(n)
            rows.append(np.asarray(gains, dtype=float))
    outs = [({}, {}) for _ in jobs]
    if not flat:
        return outs
    results = simulate(flat, gains=np.array(rows))
    cache = {}
    for s, n, (batch, j) in zip(flat, owner, results):
        if id(batch) not in cache:
            cache[id(batch)] = batch_metrics(batch)
        m = cache[id(batch)]
        comps = exact_costs(batch, j, s)
        entry = {name: float(m[name][j]) for name in m}
        entry.update({f"cost_{k}": v for k, v in comps.items()})
        entry["cost"] = total_cost(comps, weights)
        outs[n][0][s.name] = entry
        outs[n][1][s.name] = (batch, j)
    return outs


def targets(before, after):
    """The paper's goals on the target runs present in ``after``: metric, goal, values before and
    after, met, and the tuned run's peak wheel speed and saturated steps."""
    out = {}
    for name, (metric, goal, what) in TARGETS.items():
        if name in after:
            out[name] = {"metric": metric, "goal": goal, "what": what, "before": before[name][metric],
                         "after": after[name][metric], "met": bool(after[name][metric] <= goal),
                         "peak_wheel_speed_after": after[name]["peak_wheel_speed"],
                         "saturated_steps_after": after[name]["saturated_steps"]}
    return out


@dataclass(frozen=True)
class ReEvaluation:
    """Metrics ({scenario: entry}) of the start (``before``) and of the tuned gains (``after``) on each
    set, and the simulated runs ({scenario: (batch, index)}) of the tuning set and of the targets."""

    before: dict
    after: dict
    heldout_before: dict
    heldout_after: dict
    targets_before: dict
    targets_after: dict
    runs_before: dict
    runs_after: dict
    target_runs_before: dict
    target_runs_after: dict


def reevaluate(problem, tuned, est_after, model_costs=None):
    """The start of ``problem`` and the ``tuned`` gains (with the tuned estimator parameters
    ``est_after``) on its three sets at full length, in one simulation call.

    ``model_costs`` ({scenario: cost}): the tuned gains' cost on the tuner's smoothed model, kept
    beside the exact one in each tuning scenario's ``after`` entry."""
    jobs = [(sc, g.as_tuple(), est) for sc in (problem.tune_full, problem.heldout, problem.targets)
            for g, est in ((problem.first, problem.est_before), (tuned, est_after))]
    ((before, runs_before), (after, runs_after), (h_before, _), (h_after, _), (t_before, tr_before),
     (t_after, tr_after)) = evaluate_many(jobs, problem.weights)
    for name, cost in (model_costs or {}).items():
        after[name]["model_cost"] = cost
    return ReEvaluation(before, after, h_before, h_after, t_before, t_after, runs_before, runs_after, tr_before,
                        tr_after)
