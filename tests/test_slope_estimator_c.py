"""The generated IMU estimator (C, ``asmc_estimator_update_imu``) against its NumPy reference
(`derivations.slope_estimator_numeric`): start state, a closed-loop run on the slope model, independent
periods with every error code, parameter checks, NULL arguments (`verify.c.slope_estimator_sil`)."""
import math
from dataclasses import replace

import numpy as np
import pytest

from derivations import slope_estimator as se
from derivations import slope_estimator_numeric as sn
from tests.slope_synthetic import B, R, simulate
from verify.c import slope_estimator_sil as sil

NAMES = sn.COEFFICIENT_NAMES
PRIOR = np.array(sn.DEFAULT_PARAMS.prior)
STD = np.array(sn.NAIVE_PARAMS.with_prior(prior_std=sn.NAIVE_PRIOR_STD | {"sigma_0": 0.01}).prior_std)  # all free
TRUTH = PRIOR + 1.5 * STD * np.array([1, -1, 1, -1, 1, -1, 1, -1, 1, -1, 1, -1, 1])
PARAMS = replace(sn.DEFAULT_PARAMS.with_prior(dict(zip(NAMES, PRIOR)), dict(zip(NAMES, STD))), pos_std=0.002,
                 head_std=math.radians(0.2), window=10.0)
VEHICLE = (R, B)
BOUND = {"double": sil.TOLERANCE["double"], "single": sil.FLOAT_BOUND}


@pytest.fixture(scope="module")
def libraries(binding_library):
    return {p: binding_library(p) for p in ("double", "single")}


@pytest.fixture(scope="module")
def run_rows():
    """A 25 s closed loop on a 10 deg slope (heading feedback on a noisy pose, wheelspin at 14-16 s):
    the sequence rows the estimator was given."""
    _, log = simulate(TRUTH, PARAMS, 25.0, pose_noise=0.002, heading_noise=math.radians(0.2), heading_gain=10.0,
                      seed=3, spin=lambda t: 0.4 if 14.0 < t < 16.0 else 0.0)
    col = lambda k: np.stack(log[k])[:, 0]
    n = len(log["pose"])
    return np.column_stack([col("pose"), col("gravity"), col("wheels"), np.full(n, 0.01), col("reference")])


@pytest.mark.parametrize("precision", ["double", "single"])
def test_start_state_is_the_references(libraries, precision):
    for params in (sn.DEFAULT_PARAMS, sn.NAIVE_PARAMS, PARAMS):
        r = sil.compare_start(libraries[precision], precision, params, VEHICLE)
        assert r["code"] == 0 and r["worst"] <= (1e-12 if precision == "double" else 1e-6), r


@pytest.mark.parametrize("precision", ["double", "single"])
def test_closed_loop_run_agrees(libraries, run_rows, precision):
    r = sil.compare_sequence(libraries[precision], precision, run_rows, PARAMS, VEHICLE)
    assert r["init_code"] == 0 and r["codes_equal"], r
    assert min(r["windows"].values()) > 0, r  # accepted, rejected, unfit and frozen windows all reached
    assert r["worst"] <= BOUND[precision], r


@pytest.mark.parametrize("precision", ["double", "single"])
def test_periods_agree_and_errors_leave_state_unchanged(libraries, run_rows, precision):
    _, _, states, _ = sil.reference_sequence(run_rows[:800], PARAMS, VEHICLE)
    r = sil.compare_rows(libraries[precision], precision, sil.perturbed_rows(states, run_rows[:800], 2000, seed=1),
                         PARAMS, VEHICLE)
    assert r["codes_equal"] and r["unchanged_on_error"], r
    assert {sn.OK, sn.ERR_NONFINITE, sn.ERR_ARGUMENT, sn.ERR_GRAVITY} <= set(r["codes"]), r
    assert r["worst"] <= BOUND[precision], r


def _variants():
    """Parameter arrays one change away from the defaults, each valid or not."""
    base = list(sn.DEFAULT_PARAMS.as_tuple())
    at = {k: j for j, k in enumerate(se.PARAM_NAMES)}
    changes = [("window", 1.0), ("window", 2.5), ("window", 3.0), ("unfit_memory", se.HISTORY + 1.0),
               ("unfit_memory", 2.0), ("instrumental", 3.0), ("instrumental", 0.0), ("std_a_g", -0.1),
               ("std_a_g", 0.0), ("chi_max", 0.3), ("i_max", 1.0), ("tau_body", -0.01), ("tau_body", 0.0),
               ("v_min", 0.0), ("gravity_tolerance", 0.0), ("prior_k_0", math.nan), ("tau_revert", math.inf),
               ("unfit_windows", 6.0)]
    for name, value in changes:
        q = list(base)
        q[at[name]] = value
        yield name, value, q


def test_init_refuses_what_the_reference_refuses(libraries):
    lib = libraries["double"]
    for name, value, q in _variants():
        valid = not sn.SlopeEstimatorParams(prior=tuple(q[:13]), prior_std=tuple(q[13:26]), **dict(
            zip(se.SCALAR_PARAMS, q[26:]))).problems()
        code, _ = lib.slope_init(np.array(q), np.array(VEHICLE))
        assert code == (sn.OK if valid else sn.ERR_ARGUMENT), (name, value)
    for vehicle in ((0.0, 1.0), (0.3, -1.0), (math.nan, 1.0)):
        assert lib.slope_init(np.array(sn.DEFAULT_PARAMS.as_tuple()), np.array(vehicle))[0] == sn.ERR_ARGUMENT


@pytest.mark.parametrize("precision", ["double", "single"])
def test_null_arguments_and_call_order(libraries, precision):
    assert libraries[precision].null_checks("slope") == 0


def test_gains_header_carries_the_derivations_defaults(libraries):
    tuned, naive = libraries["double"].slope_header_params()
    assert tuned.tolist() == list(sn.DEFAULT_PARAMS.as_tuple())
    assert naive.tolist() == list(sn.NAIVE_PARAMS.as_tuple())
