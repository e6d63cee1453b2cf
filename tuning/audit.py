"""The honesty checks of a tuning result: gains at a bound, and a dominance audit by random gain sets.

`bound_flags` names every decision within 1 % of its bound (a bound that may be what stops the
search). `audit` runs N random decisions (gains, and the online estimator's tuned parameters) on the
same scenarios with the exact, unsmoothed law and counts those that beat the result on every
requirement; `tuning.search.tune` adopts the best such set when there is one.
"""
import math
import time

import numpy as np

from derivations.symbols import GAIN_NAMES

from . import requirements as R
from .decisions import LOG_GAINS, decisions, evaluate_decisions, random_decisions
from .objective import estimator_from_z, gains_from_z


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
