"""tuning/closed_loop.py with the online slip estimator: the CasADi loop runs the estimator the generated
C is made from, reproduces verify.sim.simulate step by step, and its forgetting factors reach the loop
and the exact evaluation (the search of them with the gains: test_optimize.py)."""
from pathlib import Path

import numpy as np
import pytest

from derivations.gains import Gains
from tuning import requirements as R
from tuning.closed_loop import ONLINE_STAGE_NAMES, STAGE_NAMES, signals_function
from tuning.objective import (
    ESTIMATOR_TUNABLE,
    estimator_vector,
    gains_from_z,
    scenario_data,
    z_from_estimator,
    z_from_gains,
)
from tuning.smoothing import Smoothing
from verify.sim.scenario import SCENARIO_DIR, load_scenario

ROOT = Path(__file__).resolve().parents[1]
TUNE = ROOT / "tuning" / "scenarios" / "tune"
GAINS = Gains(1.5, 1.5, 3.0, 3.0, 1.5, 0.5, 2.0)
EXACT = Smoothing(abs_eps=0.0, den_eps=0.0, sat_eps=0.0)  # smoothing off: the exact law's expressions


def _noisy():
    return load_scenario(TUNE / "circle_sigma5deg_noisy_online.toml").with_(duration=3.0)


def _outlier():
    s = load_scenario(SCENARIO_DIR / "online_circle_outlier.toml").with_(duration=3.0)
    return s.with_(simulation={"outlier": {"time": 1.5}})


def _loop(s, estimator):
    """Per-step stage of the CasADi loop (scenario's substeps) with the estimator's tuned parameters."""
    d = scenario_data(s, s.simulation.substeps)
    f = signals_function(d.steps, "exact", "tanh", s.simulation.substeps, EXACT, False, True)
    z = np.r_[z_from_gains(GAINS.as_tuple()), z_from_estimator(estimator)]
    return d, np.array(f(gains_from_z(z), d.x0, d.data, d.vehicle, d.period, estimator_vector(d, z)))


@pytest.mark.parametrize("make, lam", [(_noisy, (0.95, 0.998)), (_outlier, (0.9, 0.99))])
def test_casadi_loop_with_the_online_estimator_is_the_simulation(make, lam):
    """Same run step by step (pose noise, a 0.5 m outlier, non-default forgetting): position error,
    applied wheel speeds and the estimate agree to 1e-9."""
    from verify.sim.simulate import simulate

    estimator = dict(zip(ESTIMATOR_TUNABLE, lam))
    s = R.with_estimator(make(), estimator)
    assert s.estimate.online.lambda_sigma == lam[0]
    d, stage = _loop(s, estimator)
    [(b, j)] = simulate([s], gains=np.array([GAINS.as_tuple()]))
    n = d.steps
    rows = {name: stage[i] for i, name in enumerate(STAGE_NAMES + ONLINE_STAGE_NAMES[:1])}
    e = np.hypot(b.xd[j] - b.x[j], b.yd[j] - b.y[j])[:n]
    np.testing.assert_allclose(np.sqrt(rows["position"] / d.period), e, rtol=0, atol=1e-9)
    r = s.vehicle.wheel_radius
    np.testing.assert_allclose(rows["u_left"], r * b.wl[j][:n], rtol=0, atol=1e-9)
    np.testing.assert_allclose(rows["u_right"], r * b.wr[j][:n], rtol=0, atol=1e-9)
    for row, signal in zip(stage[len(STAGE_NAMES):], ("sigma_est", "i_L_est", "i_R_est")):
        np.testing.assert_allclose(row, getattr(b, signal)[j][:n], rtol=0, atol=1e-9)
    assert abs(b.sigma_est[j][n - 1]) > 0.05  # the estimate really moved off zero (true tan 5 deg = 0.087)


def test_forgetting_factors_change_the_loop_and_only_the_online_runs():
    """lambda_sigma reaches the CasADi loop and the exact evaluation; a known-slip run ignores it."""
    s = _noisy()
    _, short = _loop(s, {"lambda_sigma": 0.8, "lambda_p": 0.998})
    _, long = _loop(s, {"lambda_sigma": 0.999, "lambda_p": 0.998})
    k = len(STAGE_NAMES)
    assert np.std(np.diff(short[k, 150:])) > 2 * np.std(np.diff(long[k, 150:]))  # short memory: noisier sigma-hat
    known = load_scenario(TUNE / "circle_sigma5deg_noisy.toml").with_(duration=3.0)
    reqs = [R.Requirement("chattering", 13.8, scenario=n) for n in (s.name, known.name)]
    g = np.tile(GAINS.as_tuple(), (2, 1))
    v = R.evaluate(reqs, [s, known], g, estimator=[{"lambda_sigma": 0.8}, {"lambda_sigma": 0.999}])
    assert v[0, 0] != v[1, 0] and v[0, 1] == v[1, 1]
