"""The generated look-ahead schedule (C, ``asmc_lookahead_gain``) against its SymPy expression
(`derivations.field_loop.lookahead_gain`, lambdified): a grid across the switch of the max, in double and
float; the typed error codes with the output unchanged; a NULL output."""
import numpy as np
import pytest

from codegen.binding import CODES
from derivations import field_loop as fl

UNTOUCHED = 42.0
"""What the harness puts in *c before each call (`codegen/harness/lookahead_harness.c`)."""


@pytest.fixture(scope="module")
def libraries(binding_library):
    return {p: binding_library(p) for p in ("double", "single")}


def grid():
    """(c0, x_eff) rows: tuned-size and extreme c0, x_eff across 0 (the max switches branch there) down to
    one subnormal step either side, and far beyond 1/c0."""
    c0 = np.array([1e-3, 0.05, 0.7, 1.0, 5.433, 40.0, 1e4])
    near = np.array([0.0, 5e-324, 1e-300, 1e-12, 1e-6])
    x = np.concatenate([-near, near, np.linspace(-2.0, 2.0, 401), [-1e3, -1e30, 1e30]])
    return np.array([(c, v) for c in c0 for v in x])


@pytest.mark.parametrize("precision", ["double", "single"])
def test_the_generated_gain_is_the_derivations_on_both_sides_of_the_switch(libraries, precision):
    rows = grid()
    if precision == "single":
        rows = rows.astype(np.float32).astype(np.float64)  # the inputs the float build receives
    c, codes = libraries[precision].lookahead(rows)
    want = fl.lookahead_gain_numeric()(rows[:, 0], rows[:, 1])
    assert np.all(codes == CODES["ASMC_OK"])
    lowered, kept = rows[:, 1] < -1e-6 * (1 / rows[:, 0]), rows[:, 1] >= 0
    assert lowered.sum() > 100 and kept.sum() > 100  # both branches of the max reached
    rel = np.abs(c - want) / want
    assert rel.max() <= (1e-15 if precision == "double" else 3e-7)
    assert np.all(c[lowered] < rows[lowered, 0]) and np.allclose(c[kept], rows[kept, 0], rtol=3e-7, atol=0)
    ahead, slack = 1 / c + rows[:, 1], 1e-6 * (np.abs(rows[:, 1]) + 1 / rows[:, 0])  # rounding of 1/c_k + x_eff
    sized = np.abs(rows[:, 1]) <= 2  # beyond, 1/c_k + x_eff cancels to nothing in floating point
    assert np.all(ahead[sized] >= 1 / rows[sized, 0] - slack[sized])  # the look-ahead kept (the claim proved)


@pytest.mark.parametrize("precision", ["double", "single"])
def test_bad_inputs_return_the_typed_codes_and_leave_the_output(libraries, precision):
    nan, inf = float("nan"), float("inf")
    cases = [((nan, -0.2), "ASMC_ERR_NONFINITE"), ((5.0, nan), "ASMC_ERR_NONFINITE"),
             ((inf, -0.2), "ASMC_ERR_NONFINITE"), ((5.0, -inf), "ASMC_ERR_NONFINITE"),
             ((-inf, 0.1), "ASMC_ERR_NONFINITE"), ((0.0, -0.2), "ASMC_ERR_GAINS"), ((-0.0, 0.3), "ASMC_ERR_GAINS"),
             ((-5.0, -0.2), "ASMC_ERR_GAINS"), ((-1e-30, 0.0), "ASMC_ERR_GAINS")]
    rows = np.array([r for r, _ in cases])
    c, codes = libraries[precision].lookahead(rows)
    assert codes.tolist() == [CODES[name] for _, name in cases]
    assert np.all(c == UNTOUCHED)
    assert libraries[precision].null_checks("lookahead") == 0


def test_a_c0_whose_inverse_overflows_is_refused_not_turned_into_zero(libraries):
    c, codes = libraries["double"].lookahead([[1e-310, 0.0], [1e-308, -1e308]])
    assert codes.tolist() == [CODES["ASMC_ERR_NONFINITE"]] * 2 and np.all(c == UNTOUCHED)
