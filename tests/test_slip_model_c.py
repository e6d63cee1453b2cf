"""The fixed slip model in C (``asmc_slip_model_evaluate``): SIL against the NumPy form, error codes, the
gains header's ``ASMC_TUNED_SLIP_MODEL``, and the C closed loop with a heading-dependent sigma and chi."""
import json
import subprocess

import numpy as np
import pytest

from codegen import slip_model_sil
from codegen.cbuild import compile_c, generated_sources
from codegen.gains_header import gains_header, load_gains_file, slip_model_macro
from codegen.slip_model import coefficient_macros
from common.errors import UserError
from derivations.gains import DEFAULT_GAINS, load_gains
from derivations.slope_model import COEFFICIENT_NAMES
from derivations.slope_model_coefficients import PAPER_MODEL, SLOPE_MODEL_NAMES, SlopeModelCoefficients
from tests.conftest import require_tool
from verify.c import closed_loop
from verify.sim.scenario import load_scenario
from verify.sim.slip_profiles import SideSlope

ROBOT = "tests/user_robot/circle_slope.toml"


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
    assert lib.null_checks("slip_model") == 0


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
    with pytest.raises(UserError, match=r"g.json: slip_model.k_0: must be >= 0.2"):
        load_gains(path)



TUNED_MAIN = """#include <stdio.h>
#include "antislip_smc_gains.h"
int main(void)
{
    static const asmc_slip_model m = ASMC_TUNED_SLIP_MODEL;
    const asmc_real g[3] = {ASMC_LITERAL(0), ASMC_LITERAL(-0.2079), ASMC_LITERAL(-0.9781)};
    asmc_slip_estimate s;
    int code = asmc_slip_model_evaluate(&m, g, ASMC_LITERAL(1), ASMC_LITERAL(0.25), &s);
    printf("%d %.17g %.17g %.17g\\n", code, (double)s.sigma, (double)s.track_scale, (double)s.i_left);
    return 0;
}
"""


@pytest.mark.parametrize("precision", ["double", "single"])
def test_tuned_slip_model_initialises_the_struct(tmp_path, precision):
    """A gains file's slip_model reaches the firmware: ASMC_TUNED_SLIP_MODEL compiles (strict flags) and evaluates."""
    require_tool("gcc")
    gains = tmp_path / "g.json"
    gains.write_text(json.dumps({"law": "exact", "reaching": "tanh", "gains": DEFAULT_GAINS.as_dict(),
                                 "slip_model": {"sigma_0": 0.02, "a_s": 0.4, "k_0": 0.5, "i_0": 0.03}}))
    # main.c's own folder comes first for a quoted include: this header, with the committed C
    (tmp_path / "antislip_smc_gains.h").write_text(gains_header(*load_gains_file(gains)))
    (tmp_path / "main.c").write_text(TUNED_MAIN)
    exe = compile_c([*generated_sources(), tmp_path / "main.c"], tmp_path / "main", precision)
    code, sigma, chi, i = subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.split()
    assert int(code) == 0 and float(chi) == pytest.approx(2.0) and float(i) == pytest.approx(0.03)
    assert float(sigma) == pytest.approx(0.02 + 0.4 * 0.2079, rel=1e-6)  # sigma_0 - a_s g_y


def slope_scenario(rate_hz):
    """The user's robot on a 4 m circle on a 12 deg slope: sigma swings 0.05 sin(theta - psi), creep 0.035 m/s,
    chi = 1.5 (true and believed)."""
    heading = SideSlope(downhill_deg=-90.0, sigma_amplitude=0.05, creep_speed=0.035).heading()
    return load_scenario(ROBOT).with_(name=f"circle_slope12_chi15_{rate_hz:g}hz", duration=30.0,
                                      ground={"slope_deg": 12.0, "downhill_deg": -90.0}, slip_heading=heading,
                                      vehicle={"icr_expansion": 1.5}, estimate={"icr_expansion": 1.5},
                                      controller={"rate_hz": rate_hz})


@pytest.fixture(scope="module")
def closed_loop_program(tmp_path_factory):
    require_tool("gcc")
    return closed_loop.build(tmp_path_factory.mktemp("closed_loop"))


@pytest.mark.parametrize("rate_hz", [20.0, pytest.param(100.0, marks=pytest.mark.slow)])  # make verify: 100 Hz
def test_closed_loop_on_a_slope_agrees_with_python(closed_loop_program, rate_hz):
    scenario = slope_scenario(rate_hz)
    fit = closed_loop.checked_scenario(scenario)[1]
    assert scenario.vehicle.icr_expansion == 1.5 and scenario.vehicle.wheel_radius == 0.15
    assert fit.dropped == 0.0 and fit.model.a_s > 0 and fit.model.a_g > 0 and fit.model.k_0 == 1 / 1.5
    r = closed_loop.compare(closed_loop_program, scenario)
    assert r["steps"] == int(30 * rate_hz) and r["c_errors"] == r["slip_errors"] == r["py_singular"] == 0
    assert r["belief"] <= closed_loop.BELIEF_TOLERANCE  # the slope model (NumPy) is the simulator's belief
    assert r["pose"] <= closed_loop.TOLERANCE, r
    c_out = closed_loop.run_c(closed_loop_program, scenario)
    assert np.ptp(c_out[:, 8]) > 0.05 and np.all(c_out[:, 9] == pytest.approx(1.5))  # sigma swings; chi 1.5


MODEL = {"sigma_0": 0.01, "a_g": 0.12, "k_0": 0.6, "i_0": 0.02}
"""A ``[slip.model]`` as the slope fitter writes it (the other nine keys: the prior)."""


def model_scenario():
    """The robot on a 12 deg slope whose slip is ``[slip.model]`` `MODEL`: true and believed chi 1 / 0.6."""
    robot = load_scenario(ROBOT)
    return robot.with_(name="circle_slope12_model", duration=10.0, controller={"rate_hz": 20.0},
                       ground={"slope_deg": 12.0, "downhill_deg": -90.0},
                       slip=type(robot.slip)(model=MODEL))  # the model's sigma_0 in place of the profile's


def test_closed_loop_runs_a_scenarios_slip_model(closed_loop_program):
    """The C believes the model's a_g and chi and its plant steps the true chi and sigma_0, i_0 (the sampler's)."""
    scenario = model_scenario()
    fit = closed_loop.checked_scenario(scenario)[1]
    assert fit.model.a_g == MODEL["a_g"] and fit.model.k_0 == pytest.approx(MODEL["k_0"], rel=1e-15)
    assert scenario.true_icr_expansion == scenario.believed_icr_expansion == pytest.approx(1 / 0.6)
    r = closed_loop.compare(closed_loop_program, scenario)
    assert r["c_errors"] == r["slip_errors"] == r["py_singular"] == 0 and r["belief"] <= closed_loop.BELIEF_TOLERANCE
    assert r["pose"] <= closed_loop.TOLERANCE and r["wheels"] <= closed_loop.TOLERANCE, r
    c_out = closed_loop.run_c(closed_loop_program, scenario)
    assert np.all(c_out[:, 9] == pytest.approx(1 / 0.6))  # the model's track scale, not the vehicle's 1


def test_a_scenarios_slip_model_becomes_the_tuned_model():
    from codegen.slip_model_scenario import fixed_model

    model, notes = fixed_model(model_scenario())
    assert notes == []
    for name, value in MODEL.items():
        assert getattr(model, name) == pytest.approx(value, rel=1e-15), name
    assert model.a_s == 0.0 and model.a_c == model.k_y == model.i_x == 0.0


def test_closed_loop_removes_heading_terms_the_model_cannot_carry():
    """Terms across the fall line (here sigma_sin on a slope falling towards -Y) are removed and reported."""
    scenario = slope_scenario(20.0)
    h = scenario.slip_heading
    tilted = scenario.with_(slip_heading=type(h)(h.sigma_cos, 0.01, h.creep_cos, h.creep_sin, h.creep_v0))
    checked, fit = closed_loop.checked_scenario(tilted)
    assert fit.dropped == pytest.approx(0.01) and abs(checked.slip_heading.sigma_sin) < 1e-15
    assert checked.slip_heading.sigma_cos == h.sigma_cos


def test_an_identified_scenario_becomes_the_tuned_model(tmp_path):
    """``python -m codegen --slip-model FILE.toml``: the scenario's slip as ASMC_TUNED_SLIP_MODEL, with notes."""
    import math

    from codegen.slip_model_scenario import with_scenario_model
    from verify.sim.scenario import dump_scenario

    scenario = slope_scenario(20.0).with_(slip={"sigma": 0.01, "i_L": 0.05, "i_R": 0.03})
    path = tmp_path / "my_slip.toml"
    path.write_text(dump_scenario(scenario))
    gains_file, source = load_gains_file(tmp_path / "absent.json")
    gains_file, slip_source, notes = with_scenario_model(gains_file, path)
    model = gains_file.slip_model
    assert model.sigma_0 == pytest.approx(0.01) and model.i_0 == pytest.approx(0.04) and model.k_0 == 1 / 1.5
    assert model.a_s == pytest.approx(0.05 / math.sin(math.radians(12.0)))
    assert model.a_g == pytest.approx(0.035 / math.sin(math.radians(12.0)))
    assert notes == ["i_L 0.05, i_R 0.03: the model has one i for both sides, their mean 0.04"]
    assert "my_slip.toml: its slip" in gains_header(gains_file, source, slip_source)


def test_codegen_refuses_a_missing_slip_scenario(tmp_path):
    from codegen.generate import main

    with pytest.raises(UserError, match="nonexistent.toml"):
        main(["--slip-model", str(tmp_path / "nonexistent.toml"), "--out", str(tmp_path / "c")])
    assert not (tmp_path / "c" / "antislip_smc.h").exists()
