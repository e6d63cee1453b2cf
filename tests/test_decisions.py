"""tuning/decisions.py and tuning/audit.py with the online estimator: the decision vector's estimator
tail and its bound flags."""
import numpy as np
import pytest

from tuning.audit import bound_flags
from tuning.decisions import decisions
from tuning.objective import ESTIMATOR_TUNABLE, z_from_estimator, z_from_gains
from tuning.problem import bounds, estimator_bounds
from tuning.settings import TuningSettings


def test_estimator_bound_flags_and_decisions():
    settings = TuningSettings()
    lo, hi = (np.r_[a, b] for a, b in zip(bounds(settings), estimator_bounds(settings)))
    z = np.r_[z_from_gains([2, 2, 2, 2, 2.0, 0.5, 2]), z_from_estimator({"lambda_sigma": 0.9995, "lambda_p": 0.99})]
    flags = bound_flags(z, lo, hi, names=ESTIMATOR_TUNABLE)
    assert [(f["gain"], f["side"]) for f in flags] == [("lambda_sigma", "upper")]
    gains, est = decisions(z, ESTIMATOR_TUNABLE)
    assert est[0]["lambda_p"] == pytest.approx(0.99, abs=1e-12) and gains[0][4] == 2.0
