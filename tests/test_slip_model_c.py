"""The fixed slip model in C (``asmc_slip_model_evaluate``): SIL against the NumPy form, error codes, the
gains header's ``ASMC_TUNED_SLIP_MODEL``, and the C closed loop with a heading-dependent sigma and chi."""
import json

import numpy as np
import pytest

from codegen import slip_model_sil
from codegen.gains_header import gains_header, load_gains_file, slip_model_macro
from codegen.slip_model import coefficient_macros
from common.errors import UserError
from derivations.gains import DEFAULT_GAINS, load_gains
from derivations.slope_model import COEFFICIENT_NAMES
from derivations.slope_model_coefficients import PAPER_MODEL, SLOPE_MODEL_NAMES, SlopeModelCoefficients


@pytest.fixture(scope="module")
def libraries(binding_library):
    return {p: binding_library(p) for p in ("double", "single")}


@pytest.mark.parametrize("precision", ["double", "single"])
def test_evaluate_agrees_with_numpy(libraries, precision):
    r = slip_model_sil.compare(libraries[precision], precision, slip_model_sil.random_rows(5000, seed=1))
    assert r["codes_ok"], r
    assert max(r["worst"].values()) <= r["tolerance"], r


def test_random_rows_reach_the_clamps_and_the_speed_floor():
    rows = slip_model_sil.random_rows(5000, seed=1)
    ref = slip_model_sil.reference(rows)
    assert np.any(np.abs(ref[:, 0]) >= 0.577) and np.any(ref[:, 3] >= 5.0)  # sigma and chi at their bounds
    assert np.any(np.abs(rows[:, 3]) < 0.2)  # below the speed floor v_f


@pytest.mark.parametrize("precision", ["double", "single"])
def test_error_codes_leave_the_output_untouched(libraries, precision):
    lib = libraries[precision]
    for what, row, code in slip_model_sil.error_rows():
        out, codes = lib.slip_model([row])
        assert codes[0] == code, what
        assert np.all(out == 42.0), what  # the harness's value of *out before the call
    assert lib.slip_model_null_checks() == 0


def test_paper_model_is_eqs_8_to_11(libraries):
    """The default model: sigma = sigma_0 on any slope and at any speed, chi = 1, i = 0."""
    rows = slip_model_sil.random_rows(200, seed=4)
    rows[:, 5:] = PAPER_MODEL.as_tuple()
    rows[:, 5] = 0.07
    out, codes = libraries["double"].slip_model(rows)
    assert np.all(codes == 0)
    assert np.array_equal(out, np.tile([0.07, 0.0, 0.0, 1.0, 0.0], (len(rows), 1)))


def test_one_coefficient_order():
    assert SLOPE_MODEL_NAMES == COEFFICIENT_NAMES
    assert "#define ASMC_SLIP_MODEL_COEFFICIENTS 13" in coefficient_macros()
    assert "#define ASMC_SLIP_K_0 7" in coefficient_macros()


def test_gains_header_writes_the_model(tmp_path):
    default = gains_header(*load_gains_file(tmp_path / "absent.json"))
    assert slip_model_macro(PAPER_MODEL, "x") .split("#define")[1] in default
    model = SlopeModelCoefficients.from_chi(1.5, sigma_0=0.02, a_s=0.4)
    path = tmp_path / "g.json"
    path.write_text(json.dumps({"law": "exact", "reaching": "tanh", "gains": DEFAULT_GAINS.as_dict(),
                                "slip_model": {"sigma_0": 0.02, "a_s": 0.4, "k_0": 1 / 1.5}}))
    assert load_gains(path).slip_model == model
    text = gains_header(*load_gains_file(path))
    assert "ASMC_LITERAL(0.4) /* a_s */" in text and 'g.json "slip_model"' in text
    path.write_text(json.dumps({"law": "exact", "reaching": "tanh", "gains": DEFAULT_GAINS.as_dict(),
                                "slip_model": {"k_0": 0.0}}))
    with pytest.raises(UserError, match=r"g.json: slip_model.k_0: must be > 0"):
        load_gains(path)
