"""The decision vector of the search: z = (log xi1, log xi2, log k1, log k2, alpha, beta, log c), then
z = log(1 - lambda) of each tuned estimator parameter; the gains and parameters of decision rows,
random rows in a box, and their exact requirement values.
"""
import numpy as np

from . import requirements as R
from .objective import estimator_from_z, gains_from_z

LOG_GAINS = (0, 1, 2, 3, 6)
"""Decision-vector entries that are logs of gains (xi1, xi2, k1, k2, c); alpha, beta are plain."""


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


def random_decisions(n, lower, upper, rng):
    """``n`` decision rows uniform in the box [lower, upper], (n, len(lower))."""
    return lower + rng.random((n, len(lower))) * (upper - lower)
