"""The tuner's CasADi loop runs the same slip model as the simulator (heading terms, chi, signed i)."""
import numpy as np
import pytest

from derivations.gains import Gains
from tuning.objective import Weights, build_objective, exact_costs, scenario_data, z_from_gains
from tuning.smoothing import Smoothing
from verify.sim.scenario import SCENARIO_DIR, load_scenario
from verify.sim.slip_profiles import Profile


@pytest.mark.parametrize("estimate", [{"mode": "exact"}, {"mode": "scaled", "scale": 0.7, "icr_expansion": 1.5},
                                      {"mode": "exact", "heading_terms": False}])
def test_casadi_loop_matches_the_simulation_with_the_slip_model(estimate):
    from verify.sim.simulate import simulate

    s = load_scenario(SCENARIO_DIR / "field_slope_circle_skid.toml").with_(
        duration=6.0, estimate=estimate,
        slip={"i_L": Profile("constant", {"value": 0.06}), "i_R": Profile("constant", {"value": -0.1})})
    data = scenario_data(s, s.simulation.substeps)
    sm = Smoothing(abs_eps=1e-9, den_eps=1e-9, sat_eps=1e-9)
    f = build_objective([data], Weights(), substeps=s.simulation.substeps, smoothing=sm, parallel=False, jit=False)
    gains = Gains(1.5, 1.5, 3.0, 3.0, 1.5, 0.5, 2.0)
    _, _, comps = f(z_from_gains(gains.as_tuple()))
    model = np.array(comps).ravel()
    [(batch, j)] = simulate([s], gains=np.array([gains.as_tuple()]))
    exact = exact_costs(batch, j, s)
    for idx, name in enumerate(("position", "heading", "effort", "chattering", "excess", "steady")):
        assert model[idx] == pytest.approx(exact[name], rel=1e-6, abs=1e-12), name
