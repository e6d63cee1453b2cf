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
