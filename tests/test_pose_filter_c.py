"""The generated pose filter (C, ``asmc_pose_filter_update``) against its NumPy reference
(`derivations.pose_filter.pose_filter_step`): drawn periods (first calls, turning and straight, heading errors
across +-pi), error codes with the state unchanged, the gains' checks, NULL arguments and the header's defaults;
and the derivation's claims."""
import numpy as np
import pytest

from derivations import pose_filter as pf


@pytest.fixture(scope="module")
def libraries(binding_library):
    return {p: binding_library(p) for p in ("double", "single")}


def draw_rows(n, seed=0):
    """(n, len(POSE_FILTER_ARGS)) periods; about 6 % of them with one bad input."""
    rng = np.random.default_rng(seed)
    r = np.zeros((n, len(pf.POSE_FILTER_ARGS)))
    r[:, 0:2] = rng.uniform(-20, 20, (n, 2))
    r[:, 2] = rng.uniform(-10, 10, n)
    r[:, 3] = rng.random(n) < 0.9
    r[:, 4:6] = r[:, 0:2] + rng.normal(0, 0.05, (n, 2))
    r[:, 6] = r[:, 2] + rng.uniform(-4, 4, n)  # heading errors beyond +-pi: the wrap is taken
    r[:, 7:9] = np.where(rng.random((n, 1)) < 0.2, rng.uniform(-1e-4, 1e-4, (n, 2)), rng.uniform(-8, 8, (n, 2)))
    r[:, 9] = rng.uniform(-0.3, 0.3, n)
    r[:, 10:12] = rng.uniform(-0.2, 0.3, (n, 2))
    r[:, 12], r[:, 13], r[:, 14] = rng.uniform(0.1, 0.4, n), rng.uniform(0.4, 3.0, n), rng.choice([0.01, 0.05], n)
    r[:, 15:17] = rng.uniform(0.01, 1.0, (n, 2))
    bad = np.flatnonzero(rng.random(n) < 0.06)
    cols = rng.choice(list(range(4, 17)), len(bad))
    r[bad, cols] = rng.choice([np.nan, np.inf, 0.0, -0.01, 1.5], len(bad))
    return r


def reference(rows):
    """codes, out (n, 7) of `pose_filter_step` row by row (each row its own gains)."""
    codes, outs = [], []
    for r in rows:
        code, state, pose = pf.pose_filter_step(r[None, :4], r[None, 4:7], r[None, 7:9], r[None, 9:12], r[12], r[13],
                                                r[14], pf.PoseFilterParams(*r[15:17]))
        codes.append(int(code[0]))
        outs.append(np.concatenate([pose[0], state[0]]))
    return np.array(codes), np.array(outs)


@pytest.mark.parametrize("precision", ["double", "single"])
def test_rows_agree_and_errors_leave_state_unchanged(libraries, precision):
    rows = draw_rows(1500, seed=1)
    if precision == "single":
        rows = rows.astype(np.float32).astype(np.float64)
    out, codes = libraries[precision].pose_filter(rows)
    want_codes, want = reference(rows)
    assert np.array_equal(codes, want_codes) and {0, -1, -4} <= set(codes.tolist())
    bad = codes != 0
    assert np.array_equal(out[bad, 3:], rows[bad, :4]) and np.array_equal(out[bad, :3], rows[bad, :3])
    ok = codes == 0
    err = np.abs(out[ok] - want[ok])
    # double: 1e-12 of the scale (positions up to 20 m, headings up to 14 rad); single: float rounding of that
    assert err.max() <= (1e-12 if precision == "double" else 1e-5) * 20
    first = ok & (rows[:, 3] == 0)
    assert first.any() and np.array_equal(out[first, :3], rows[first, 4:7])


def test_gains_outside_the_unit_interval_are_refused(libraries):
    rows = draw_rows(40, seed=2)
    rows[:, 15] = np.where(np.arange(40) % 2 == 0, 0.0, 1.0 + 1e-9)
    _, codes = libraries["double"].pose_filter(rows)
    assert set(codes.tolist()) <= {-1, -4} and (codes == -4).any()
    assert pf.PoseFilterParams(0.0, 1.0).problems() == ["position_gain=0 must be in (0, 1]"]


@pytest.mark.parametrize("precision", ["double", "single"])
def test_null_arguments_and_header_defaults(libraries, precision):
    assert libraries[precision].null_checks("pose_filter") == 0
    assert libraries[precision].default_params("pose_filter").tolist() == list(pf.NO_FILTER.as_tuple())


def test_derivation_claims_hold():
    assert all(v == 0 for v in pf.check_pose_filter().values())


def test_gain_one_is_the_measured_pose_and_a_small_gain_averages_white_noise():
    rng = np.random.default_rng(3)
    n, dt, R, b = 4000, 0.01, 0.3, 1.0
    wheels = np.array([[3.0, 3.4]])
    v, w = R * 3.2, R * 0.4 / b
    t = np.arange(n) * dt
    true = np.column_stack([np.sin(w * t) * v / w, (1 - np.cos(w * t)) * v / w, w * t])  # no slip: a circle
    noisy = true + rng.normal(0, [0.002, 0.002, 0.0035], (n, 3))
    for gain, bound in ((1.0, None), (0.2, np.sqrt(0.2 / 1.8))):
        state, errors = pf.pose_filter_init(), []
        for k in range(n):
            _, state, pose = pf.pose_filter_step(state, noisy[None, k], wheels, [[0, 0, 0]], R, b, dt,
                                                 pf.PoseFilterParams(gain, gain))
            errors.append(pose[0] - true[k])
        ratio = np.std(np.array(errors)[100:], axis=0) / [0.002, 0.002, 0.0035]
        if bound is None:
            assert np.allclose(np.array(errors), noisy - true, atol=1e-12)
        else:  # heading noise also moves the predicted position, so x, y sit a little above the scalar bound
            assert abs(ratio[2] - bound) < 0.05 and np.all(ratio[:2] < 1.5 * bound)


def test_a_scenarios_gains_reach_the_header():
    from codegen.gains_header import pose_filter_macros
    from codegen.slip_model_scenario import pose_filter

    tuned, where = pose_filter("tuning/scenarios/physics/circle10_noisy.toml")
    assert tuned.as_tuple() == (0.2, 0.5) and where == "circle10_noisy.toml"
    text = pose_filter_macros((tuned, where))
    assert "ASMC_TUNED_POSE_FILTER { .position_gain = ASMC_LITERAL(0.2), .heading_gain = ASMC_LITERAL(0.5) }" in text
    assert "ASMC_TUNED_POSE_FILTER { .position_gain = ASMC_LITERAL(1.0)" in pose_filter_macros()


def test_a_scenario_without_a_slip_model_still_gives_the_firmware_its_pose_noise_and_settings():
    from codegen.slip_model_scenario import estimator_prior

    params, where = estimator_prior("tuning/scenarios/physics/circle10_noisy.toml")
    assert (params.pos_std, params.lat_floor) == (0.002, 1e-3) and "calibrated prior" in where
    assert estimator_prior("tuning/scenarios/physics/circle10.toml") is None  # nothing beyond the calibrated prior
