"""Online slip estimator: proofs, convergence, freezing, gating, clamps, error codes, closed loop."""
import math

import numpy as np
import pytest

from common.errors import UserError
from derivations.estimator_numeric import (
    DEFAULT_ESTIMATOR,
    ERR_ARGUMENT,
    ERR_NONFINITE,
    OK,
    EstimatorParams,
    estimate_of,
    estimator_init,
    estimator_update,
)
from derivations.slip_estimator import estimator_checks
from verify.sim.plant import integrate_period

R, B, T = 0.3, 1.0, 0.01


def _drive(slip, wheels, steps, state=None, params=DEFAULT_ESTIMATOR, noise=None, pose0=(0.0, 0.0, 0.3)):
    """Open loop: the plant (RK4, ZOH wheels) drives, the estimator watches. Returns state, flags log."""
    if state is None:
        state = estimator_init(params, (R, B))[1]
    node = (np.array([slip[0]]), np.array([slip[1]]), np.array([slip[2]]))
    pose = tuple(np.array([v]) for v in pose0)
    prev = np.zeros((1, 2))
    log = []
    for k in range(steps):
        meas = np.stack(pose, axis=1) + (0 if noise is None else noise(k))
        code, state, est, flags = estimator_update(state, meas, prev, T, params, (R, B))
        assert code[0] == OK
        log.append(flags)
        wl, wr = wheels(k * T)
        pose = integrate_period(pose, np.array([wl]), np.array([wr]), T, 10, lambda j: node, R, B)
        prev = np.array([[wl, wr]])
    return state, log


def _turning(t):
    return 5.0 + 2.0 * math.sin(0.5 * t), 6.0 + math.cos(0.3 * t)


def test_derivation_proves_the_exact_discretisation_and_unbiased_regressor():
    checks = estimator_checks()
    for key in ("exact_discretisation", "body_frame_displacement", "regressor_unbiased",
                "chord_bias_of_start_heading"):
        assert checks[key]["status"] == "proved", key
    assert {checks[k]["status"] for k in ("excitation_longitudinal", "excitation_lateral")} == {"stated"}


def test_converges_on_noise_free_data_to_1e_6():
    sigma, il, ir = 0.087, 0.1, -0.05
    state, _ = _drive((sigma, il, ir), _turning, 1500)
    s, l, r = (float(x[0]) for x in estimate_of(state))
    assert abs(s - sigma) < 1e-6
    assert abs(l - il) < 1e-6 and abs(r - ir) < 1e-6


def test_no_slip_on_a_tight_arc_gives_no_chord_bias():
    state, _ = _drive((0.0, 0.0, 0.0), lambda t: (2.0, 8.0), 500)  # 1 rad/s-class turn
    assert abs(float(estimate_of(state)[0][0])) < 1e-9


@pytest.mark.parametrize("wheels", [lambda t: (0.0, 0.0), lambda t: (-6.0, 6.0)], ids=["standing", "spinning"])
def test_freezes_when_unobservable(wheels):
    rng = np.random.default_rng(3)
    state, _ = _drive((0.087, 0.0, 0.0), _turning, 300)
    frozen, log = _drive((0.087, 0.0, 0.0), wheels, 200, state=state.copy(),
                         noise=lambda k: rng.normal(0, 0.002, (1, 3)))
    # The first period of the second drive sees the jump from the first run's last pose: an outlier or
    # an unobservable period either way; afterwards nothing may change the estimate or its covariance.
    assert np.array_equal(frozen[0, :7], state[0, :7])
    assert not any(f["accepted_sigma"][0] or f["accepted_p"][0] for f in log)


def test_pose_outlier_is_rejected_and_does_not_move_the_estimate():
    state, _ = _drive((0.087, 0.05, 0.05), _turning, 600)
    before = state.copy()
    pose = state[:, 7:10] + np.array([[0.5, 0.0, 0.0]])
    code, after, est, flags = estimator_update(state, pose, [[5.0, 6.0]], T, DEFAULT_ESTIMATOR, (R, B))
    assert code[0] == OK and flags["outlier"][0] == 1
    assert np.array_equal(after[0, :7], before[0, :7])


def test_estimates_are_clamped_to_physical_bounds():
    params = DEFAULT_ESTIMATOR
    state, _ = _drive((1.5, 0.0, 0.0), lambda t: (4.0, 4.0), 300, params=params.replaced(gate_position=1.0))
    s, l, r = (float(x[0]) for x in estimate_of(state))
    assert abs(s) <= params.sigma_max + 1e-15
    assert params.i_min <= l <= params.i_max and params.i_min <= r <= params.i_max


def test_bad_inputs_give_codes_and_leave_state_unchanged():
    state, _ = _drive((0.05, 0.0, 0.0), _turning, 200)
    last = estimate_of(state)
    cases = [([[np.nan, 0, 0]], [[5.0, 5.0]], T, ERR_NONFINITE), ([[0, 0, 0]], [[np.inf, 5.0]], T, ERR_NONFINITE),
             ([[0, 0, 0]], [[5.0, 5.0]], np.nan, ERR_NONFINITE), ([[0, 0, 0]], [[5.0, 5.0]], 0.0, ERR_ARGUMENT),
             ([[0, 0, 0]], [[5.0, 5.0]], -T, ERR_ARGUMENT)]
    for pose, wheels, dt, expected in cases:
        code, new, est, _ = estimator_update(state, pose, wheels, dt, DEFAULT_ESTIMATOR, (R, B))
        assert code[0] == expected
        assert np.array_equal(new, state)
        assert all(np.array_equal(a, b) for a, b in zip(est, last))
    code, new, _, _ = estimator_update(state, [[0, 0, 0]], [[5.0, 5.0]], T, DEFAULT_ESTIMATOR, (0.0, B))
    assert code[0] == ERR_ARGUMENT and np.array_equal(new, state)


def test_never_nan_on_extreme_finite_inputs():
    rng = np.random.default_rng(0)
    n = 2000
    _, state = estimator_init(DEFAULT_ESTIMATOR, (R, B), n)
    for _ in range(3):
        pose = rng.choice([-1e300, -1e3, 0.0, 1e-300, 1.0, 1e3, 1e300], size=(n, 3)) * rng.random((n, 3))
        wheels = rng.choice([-1e300, -10.0, 0.0, 1e-300, 10.0, 1e300], size=(n, 2))
        code, state, est, _ = estimator_update(state, pose, wheels, 10 ** rng.uniform(-6, 2, n), DEFAULT_ESTIMATOR,
                                               (R, B))
        assert np.all(np.isfinite(state)) and all(np.all(np.isfinite(e)) for e in est)
        assert set(np.unique(code)) <= {OK, ERR_NONFINITE}


def test_invalid_parameters():
    code, state = estimator_init(DEFAULT_ESTIMATOR.model_copy(update={"lambda_sigma": 1.5}), (R, B))
    assert code[0] == ERR_ARGUMENT and estimate_of(state)[0][0] == 0.0
    with pytest.raises(UserError, match=r"estimate.online.lambda_p"):
        EstimatorParams.from_mapping({"lambda_p": "x"}, "estimate.online")
    with pytest.raises(UserError, match=r"i_min < i_max"):
        EstimatorParams.from_mapping({"i_min": 0.5, "i_max": 0.2})


def test_online_mode_closed_loop_removes_the_slip_offset():
    """Paper's circle, unknown 5 deg slip, 8 s: the online estimate holds the steady error near zero."""
    from verify.sim.metrics import batch_metrics
    from verify.sim.scenario import SCENARIO_DIR, load_scenario
    from verify.sim.simulate import simulate_batch

    known = load_scenario(SCENARIO_DIR / "online_circle_sigma5deg.toml").with_(duration=8.0)
    none = known.with_(name="none", estimate={"mode": "none"})
    batch = simulate_batch([known, none])
    m = batch_metrics(batch)
    assert m["ss_peak"][0] < 0.002 < m["ss_peak"][1]
    assert abs(batch.sigma_est[0, -1] - math.tan(math.radians(5))) < 1e-6


@pytest.mark.slow
def test_every_online_target_is_met(tmp_path):
    """The shipped online scenarios against their targets (the reproduction's table)."""
    from verify.paper import online_estimation

    rows = online_estimation.generate(tmp_path)
    assert [r["scenario"] for r in rows if not r["met"]] == []
