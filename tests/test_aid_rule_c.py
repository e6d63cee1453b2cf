"""The generated start-up aid rule (C, ``asmc_aid_rule_update``) against its NumPy reference
(`derivations.field_loop.aid_update`): drawn periods around every switching condition, error codes
with the state unchanged, parameter checks, NULL arguments and the header's defaults."""
from dataclasses import replace

import numpy as np
import pytest

from derivations import field_loop as fl

R, B_EFF, DT = 0.3, 2.0, 0.01


@pytest.fixture(scope="module")
def libraries(binding_library):
    return {p: binding_library(p) for p in ("double", "single")}


def draw_rows(n, params=fl.DEFAULT_AIDS, seed=0):
    """(n, len(AID_ARGS)) periods: started or not, engaged or not, held around t_hold, position errors
    around e_track and far beyond it, wheels at and off rest, binding 0/1; about 6 % errors."""
    rng = np.random.default_rng(seed)
    r = np.zeros((n, len(fl.AID_ARGS)))
    r[:, 0] = rng.random(n) < 0.8
    r[:, 1] = rng.random(n) < 0.5
    r[:, 2] = rng.uniform(0, 1.2 * params.t_hold, n)
    r[:, 3:5] = rng.uniform(-1.5, 1.5, (n, 2))
    err = np.where(rng.random(n) < 0.5, rng.uniform(0, 2 * params.e_track, n), rng.uniform(0, 0.6, n))
    angle = rng.uniform(-np.pi, np.pi, n)
    r[:, 5:7] = rng.uniform(-20, 20, (n, 2))
    r[:, 7], r[:, 8] = r[:, 5] + err * np.cos(angle), r[:, 6] + err * np.sin(angle)
    r[:, 9:11] = r[:, 3:5] + rng.normal(0, 0.01, (n, 2))
    rest = rng.random(n) < 0.3
    r[:, 11:13] = np.where(rest[:, None], rng.uniform(-0.3, 0.3, (n, 2)), rng.uniform(-8, 8, (n, 2)))
    r[:, 13], r[:, 14] = R, B_EFF
    r[:, 15] = rng.random(n) < 0.3
    r[:, 16] = DT
    r[:, 17:] = params.as_tuple()
    bad = np.flatnonzero(rng.random(n) < 0.06)
    cols = rng.choice([5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 16], len(bad))
    r[bad, cols] = rng.choice([np.nan, np.inf, 0.0, -0.01], len(bad))
    return r


def reference(rows, params=fl.DEFAULT_AIDS):
    """codes, out (n, 9) of `aid_update` on the rows, in the layout of `codegen.binding.Library.aid`."""
    ref = np.column_stack([rows[:, 7:9], np.zeros(len(rows)), rows[:, 9:11]])
    code, state, out = fl.aid_update(rows[:, :5], rows[:, 5:7], ref, rows[:, 11:13], rows[:, 13:14], rows[:, 14:15],
                                     rows[:, 15:16], rows[:, 16:17], params)
    return code, np.column_stack([out[k] for k in fl.AID_OUTPUT_NAMES] + [state])


@pytest.mark.parametrize("precision", ["double", "single"])
def test_rows_agree_and_errors_leave_state_unchanged(libraries, precision):
    rows = draw_rows(4000, seed=1)
    if precision == "single":
        rows = rows.astype(np.float32).astype(np.float64)
    out, codes = libraries[precision].aid(rows)
    want_codes, want = reference(rows)
    assert np.array_equal(codes, want_codes) and {0, -1, -4} <= set(codes.tolist())
    assert np.array_equal(out[codes != 0, 4:], rows[codes != 0, :5].astype(np.float32 if precision == "single"
                                                                           else np.float64))
    ok = codes == 0
    flipped = ok & (out[:, 0] != want[:, 0])  # an engage decision within rounding of its threshold (float)
    err = np.abs(out - want) / np.maximum(1.0, np.abs(want))
    assert set(want[ok, 0]) == {0.0, 1.0}  # both decisions reached
    if precision == "double":
        assert not flipped.any() and err[ok].max() <= 1e-12
    else:
        assert flipped.sum() <= 0.002 * ok.sum() and err[ok & ~flipped][:, [1, 2, 3]].max() <= 1e-5


def test_invalid_parameters_are_refused(libraries):
    for bad in (replace(fl.DEFAULT_AIDS, e_track=0.0), replace(fl.DEFAULT_AIDS, accel=0.0),
                replace(fl.DEFAULT_AIDS, turn_rate=-0.1)):
        rows = draw_rows(50, seed=2)
        rows[:, 17:] = bad.as_tuple()
        _, codes = libraries["double"].aid(rows)
        assert np.array_equal(codes, reference(rows, bad)[0]) and set(codes.tolist()) <= {-1, -4}


@pytest.mark.parametrize("precision", ["double", "single"])
def test_null_arguments_and_the_header_defaults(libraries, precision):
    assert libraries[precision].null_checks("aid") == 0
    assert libraries[precision].default_params("aid").tolist() == pytest.approx(fl.DEFAULT_AIDS.as_tuple(), rel=1e-7)
