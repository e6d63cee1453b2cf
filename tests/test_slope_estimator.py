"""The slope-model estimator (`derivations.slope_estimator`, NumPy reference): proofs, convergence on the
model's own data (noise-free, noisy, closed loop with the bias the instruments remove), the monitor's
fallback to the prior, freezing, error codes, parameters, and the two evaluation paths."""
import math
from dataclasses import replace

import numpy as np
import pytest

from common.errors import UserError
from derivations import slope_estimator as se
from derivations import slope_estimator_numeric as sn
from derivations.slope_estimator_checks import estimator_checks
from derivations.slope_model import evaluate_numeric
from tests.slope_synthetic import simulate

NAMES = sn.COEFFICIENT_NAMES
PRIOR = np.array(sn.DEFAULT_PARAMS.prior)
STD = np.array(sn.NAIVE_PARAMS.with_prior(prior_std=sn.NAIVE_PRIOR_STD | {"sigma_0": 0.01}).prior_std)  # all free
SIGNS = np.array([1, -1, 1, -1, 1, -1, 1, -1, 1, -1, 1, -1, 1])
TRUTH = PRIOR + 1.5 * STD * SIGNS
BASE = replace(sn.DEFAULT_PARAMS.with_prior(dict(zip(NAMES, PRIOR)), dict(zip(NAMES, STD))), tau_body=0.0)


def _err(state, truth=TRUTH):
    """Final error as a share of the initial one, per coefficient."""
    return (sn.coefficients_of(state) - truth) / (PRIOR - truth)


def test_derivation_proves_the_window_the_jacobian_and_the_bounds():
    checks = estimator_checks()
    for key in ("window_exact", "lateral_jacobian", "reversion_bounded", "blend_monotone"):
        assert checks[key]["status"] == "proved", (key, checks[key]["residual"])
    assert {v["status"] for k, v in checks.items() if k not in ("window_exact", "lateral_jacobian",
                                                               "reversion_bounded", "blend_monotone")} == {"stated"}


def test_converges_to_the_true_coefficients_noise_free_and_noisy():
    noisy = replace(BASE, pos_std=0.002, head_std=math.radians(0.2))
    state, log = simulate(TRUTH, [BASE, noisy], 45.0, pose_noise=np.array([0.0, 0.002]),
                          heading_noise=np.array([0.0, math.radians(0.2)]), n=2)
    clean, rough = np.abs(_err(state))
    assert np.all(clean < 0.3), dict(zip(NAMES, clean.round(3)))
    for k in ("sigma_0", "a_x", "a_w", "k_0", "i_0", "i_x"):  # the well-excited ones to a few per cent
        assert clean[NAMES.index(k)] < 0.1, (k, clean[NAMES.index(k)])
    for k in ("sigma_0", "a_c", "a_x", "a_w", "k_0", "i_0", "i_x"):
        assert rough[NAMES.index(k)] < 0.1, (k, rough[NAMES.index(k)])
    rejected = np.sum([f["rejected"] for f in log["flags"]], axis=0)
    assert np.all(rejected <= 10)  # a few while the estimate is far from the truth


def test_reference_instruments_remove_the_closed_loop_bias():
    # truth = prior; heading and speed feedback on a noisy pose; short windows make the bias large
    params = [replace(BASE, pos_std=0.002, head_std=math.radians(1.0), window=5.0, nis_gate=1e9, spin_gate=1e9,
                      instrumental=float(mode)) for mode in (0, 1, 2) for _ in range(3)]
    state, _ = simulate(PRIOR, params, 25.0, pose_noise=0.002, heading_noise=math.radians(1.0), heading_gain=10.0,
                        speed_gain=10.0, seed=2, n=9)
    bias = ((sn.coefficients_of(state) - PRIOR) / STD).reshape(3, 3, -1).mean(axis=1)
    k0, kw = NAMES.index("k_0"), NAMES.index("k_w")
    none, previous, reference = bias
    assert none[k0] > 0.2 and none[kw] < -0.2  # a plain Kalman step: the track is biased
    assert previous[k0] > 0.15  # the previous period's wheels as instruments do not remove it in a window
    assert abs(reference[k0]) < 0.08 and abs(reference[kw]) < 0.08
    for row in state[6:]:  # the reference instruments' runs: every block covariance stays positive semi-definite
        for b, n in (("lat", 7), ("trk", 4), ("lon", 2)):
            P = [[row[sn.IDX[f"P_{b}_{min(i, j)}{max(i, j)}"]] for j in range(n)] for i in range(n)]
            assert np.linalg.eigvalsh(P).min() > 0


def test_monitor_falls_back_to_the_prior_on_wheelspin_and_returns():
    spin = lambda t: 0.4 if 14.0 <= t < 19.0 else 0.0  # the body loses 40 % of the wheel speed
    state, log = simulate(TRUTH, BASE, 30.0, spin=spin)
    k = lambda t: int(round(t / 0.01))
    unfit = np.array([f["unfit"][0] for f in log["flags"]])
    assert unfit[k(13.0):k(14.0)].max() == 0 and unfit[k(14.5):k(19.0)].min() == 1
    assert np.sum([f["wheelspin"][0] for f in log["flags"][k(14.0):k(19.0)]]) > 5
    assert unfit[k(26.0):].max() == 0  # fit again after the spin

    def prior_model(j):  # the prior's model at period j's inputs: the output the fallback must reach
        (gx, gy, _), (v, w) = log["gravity"][j][0], log["reference"][j][0]
        p = BASE
        return np.array(evaluate_numeric()(gx, gy, v, w, *PRIOR, p.sigma_max, p.chi_min, p.chi_max, p.i_max,
                                           p.creep_v0, p.v_floor), dtype=float)

    before, late = (np.abs(log["estimate"][j][[0, 1, 3], 0] - prior_model(j)[:3]) for j in (k(13.9), k(18.9)))
    assert before[2] > 0.2  # chi (sigma, i, chi compared) had moved well away from the prior's ...
    assert np.all(late < 1e-3 * (1 + before))  # ... and the output is the prior's again (blend ~ 0)
    k0 = NAMES.index("k_0")
    assert abs(_err(state)[0, k0]) < 0.1  # the estimate itself was kept, not reset


def test_freezes_standing_still_and_keeps_the_prior():
    code, state = sn.estimator_init()
    for _ in range(300):
        code, state, est, flags = sn.estimator_update(state, [[0.0, 0.0, 0.0]], [[0.0, -0.17, -0.985]], [[0.0, 0.0]],
                                                      [[0.0, 0.0]], 0.01)
        assert code[0] == sn.OK
    assert np.array_equal(sn.coefficients_of(state)[0], PRIOR)
    assert state[0, sn.IDX["flag"]] == 2 and float(est[0][0]) == 0.0  # frozen; no creep at rest


def _step(state, pose=(0.0, 0.0, 0.0), g=(0.0, 0.0, -1.0), wheels=(3.3, 3.3), ref=(1.0, 0.0), dt=0.01,
          params=sn.DEFAULT_PARAMS, vehicle=(0.3, 1.0)):
    return sn.estimator_update(state, None if pose is None else [pose], None if g is None else [g],
                               [wheels], [ref], dt, params, vehicle)


def test_bad_inputs_give_codes_leave_the_state_and_return_the_last_good_estimate():
    _, state = sn.estimator_init()
    for k in range(30):
        _, state, good, _ = _step(state, pose=(0.01 * k, 0.0, 0.0), g=(0.05, -0.17, -0.984))
    cases = {"pose": (dict(pose=(math.nan, 0, 0)), sn.ERR_NONFINITE), "gravity": (dict(g=(0, math.inf, -1)),
                                                                              sn.ERR_NONFINITE),
             "wheels": (dict(wheels=(math.nan, 1)), sn.ERR_NONFINITE), "dt": (dict(dt=0.0), sn.ERR_ARGUMENT),
             "negative dt": (dict(dt=-0.01), sn.ERR_ARGUMENT), "null pose": (dict(pose=None), sn.ERR_ARGUMENT),
             "null gravity": (dict(g=None), sn.ERR_ARGUMENT), "long gravity": (dict(g=(0, 0, -1.2)), sn.ERR_GRAVITY),
             "short gravity": (dict(g=(0, 0.1, -0.5)), sn.ERR_GRAVITY),
             "vehicle": (dict(vehicle=(0.0, 1.0)), sn.ERR_ARGUMENT),
             "params": (dict(params=replace(sn.DEFAULT_PARAMS, window=1.5)), sn.ERR_ARGUMENT),
             "overflow": (dict(wheels=(1e300, -1e300)), sn.ERR_NONFINITE)}
    for name, (kw, expected) in cases.items():
        code, new, est, flags = _step(state, **kw)
        assert int(code[0]) == expected, name
        assert np.array_equal(new, state), name
        assert all(float(a[0]) == float(b[0]) for a, b in zip(est, good)), name
        assert all(f[0] == 0 for f in flags.values()), name
    code, bad = sn.estimator_init(replace(sn.DEFAULT_PARAMS, v_min=-1.0))
    assert code[0] == sn.ERR_ARGUMENT and int(_step(bad)[0][0]) == sn.ERR_ARGUMENT  # not ready
    code, two = sn.estimator_init(n=2)
    code, new, _, _ = sn.estimator_update(two, [[0, 0, 0], [0, 0, 0]], [[0, 0, -1], [0, 0, -3]], [[1, 1]] * 2,
                                          [[1, 0]] * 2, 0.01)
    assert code.tolist() == [sn.OK, sn.ERR_GRAVITY] and np.array_equal(new[1], two[1])  # per run


def test_parameters_are_validated():
    assert sn.DEFAULT_PARAMS.problems() == [] and sn.NAIVE_PARAMS.problems() == []
    bad = replace(sn.DEFAULT_PARAMS, window=0.0, unfit_memory=9.0, chi_min=6.0, instrumental=3.0, tau_body=-1.0,
                  prior_std=(-1.0,) + sn.DEFAULT_PARAMS.prior_std[1:])
    text = "; ".join(bad.problems())
    for word in ("window", "unfit_memory", "chi_min", "instrumental", "tau_body", "std_sigma_0"):
        assert word in text, word
    with pytest.raises(UserError, match="unknown coefficient"):
        sn.DEFAULT_PARAMS.with_prior({**sn.PHYSICS_PRIOR, "a_q": 1.0})
    with pytest.raises(UserError, match="window"):
        bad.check()
    assert len(se.PARAM_NAMES) == len(sn.DEFAULT_PARAMS.as_tuple())


def test_vectorised_and_run_by_run_evaluation_agree():
    n = 40  # above SCALAR_RUNS_MAX: NumPy over the runs; the first run alone goes run by run
    rng = np.random.default_rng(5)
    _, many = sn.estimator_init(n=n)
    _, one = sn.estimator_init(n=1)
    pose = np.zeros((n, 3))
    for _ in range(120):
        wheels = np.array([3.0, 3.4]) + rng.normal(0, 0.2, (n, 2))
        g = np.array([0.1, -0.16, -0.982]) + rng.normal(0, 0.01, (n, 3))
        ref = np.array([1.0, 0.2]) + rng.normal(0, 0.05, (n, 2))
        _, many, est_many, _ = sn.estimator_update(many, pose, g, wheels, ref, 0.01)
        _, one, est_one, _ = sn.estimator_update(one, pose[:1], g[:1], wheels[:1], ref[:1], 0.01)
        pose = pose + 0.01 * np.stack([np.cos(pose[:, 2]), np.sin(pose[:, 2]), 0.2 + 0 * pose[:, 2]], axis=1)
    assert np.allclose(many[0], one[0], rtol=1e-11, atol=1e-13)
    assert all(abs(float(a[0]) - float(b[0])) < 1e-12 for a, b in zip(est_many, est_one))


def test_state_layout_is_complete():
    stages, outputs = se.estimator_update()
    names = [str(s) for s, _ in stages]
    assert len(set(names)) == len(names)
    assert [str(o) for o in outputs[:len(se.STATE_NAMES)]] == [k + "_new" for k in se.STATE_NAMES]
    free = set().union(*(e.free_symbols for _, e in stages)) - {s for s, _ in stages}
    assert free <= set(se.UPDATE_ARGS)


def test_casadi_evaluates_the_same_stages():
    from derivations.to_casadi import slope_estimator_casadi

    f = slope_estimator_casadi()
    rng = np.random.default_rng(9)
    _, state = sn.estimator_init(sn.NAIVE_PARAMS)
    q = np.array(sn.NAIVE_PARAMS.as_tuple())
    pose = np.zeros(3)
    for k in range(70):  # beyond three windows: records, window ends, updates
        meas = pose + rng.normal(0, 1e-3, 3)
        g = np.array([0.1, -0.16, -0.982])
        wheels, ref = np.array([3.0, 3.5]) + rng.normal(0, 0.1, 2), np.array([1.0, 0.25])
        x = np.concatenate([state[0], meas, g, wheels, [0.01], ref, [0.3, 1.0], q])
        out = np.asarray(f(x)).ravel()
        _, state, est, flags = sn.estimator_update(state, [meas], [g], [wheels], [ref], 0.01, sn.NAIVE_PARAMS)
        assert np.allclose(out[:len(se.STATE_NAMES)], state[0], rtol=1e-12, atol=1e-14), k
        pose = pose + 0.01 * np.array([math.cos(pose[2]), math.sin(pose[2]), 0.25])
    assert state[0, sn.IDX["n_win"]] == 9  # 69 records: three windows ended on the way
