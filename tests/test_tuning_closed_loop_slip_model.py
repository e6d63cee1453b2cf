"""tuning/closed_loop.py with the slip model: the tuner's CasADi loop runs the same slip model as the simulator
(heading terms, chi, signed i)."""
import pytest
from test_tuning_closed_loop import assert_loop_matches_simulation

from verify.sim.scenario import SCENARIO_DIR, load_scenario
from verify.sim.slip_profiles import Profile


@pytest.mark.parametrize("estimate", [{"mode": "exact"}, {"mode": "scaled", "scale": 0.7, "icr_expansion": 1.5},
                                      {"mode": "exact", "heading_terms": False}])
def test_casadi_loop_matches_the_simulation_with_the_slip_model(estimate):
    assert_loop_matches_simulation(load_scenario(SCENARIO_DIR / "field_slope_circle_skid.toml").with_(
        duration=6.0, estimate=estimate,
        slip={"i_L": Profile("constant", {"value": 0.06}), "i_R": Profile("constant", {"value": -0.1})}))


@pytest.mark.parametrize("estimate", [{"mode": "exact"}, {"mode": "scaled", "scale": 0.7}, {"mode": "none"}])
def test_a_sloped_ground_reaches_the_casadi_loop_as_it_reaches_the_simulation(estimate):
    """[ground] slope_deg with a [slip.model] (chi, sigma_0, i_0 and the creep of the slope) on the line_arc
    racetrack at 20 Hz: the tuner's loop and the simulator step the same plant and belief."""
    scenario = load_scenario(SCENARIO_DIR / "line_arc_racetrack.toml").with_(
        duration=6.0, estimate=estimate, controller={"rate_hz": 20.0},
        ground={"slope_deg": 12.0, "downhill_deg": -60.0},
        slip={"sigma": Profile("constant", {"value": 0.0}), "i_R": Profile("constant", {"value": 0.0}),
              "model": {"sigma_0": 0.02, "a_s": 0.05, "a_g": 0.12, "a_c": 0.0, "a_x": 0.0, "a_w": 0.0, "a_cc": 0.0,
                        "k_0": 0.6, "k_y": 0.0, "k_w": 0.0, "k_yw": 0.0, "i_0": 0.03, "i_x": 0.0}})
    g = scenario.ground_slip
    assert g.chi == pytest.approx(1 / 0.6) and scenario.slip_offsets == (0.02, 0.03, 0.03)
    assert not scenario.slip_heading.is_zero
    assert_loop_matches_simulation(scenario)
