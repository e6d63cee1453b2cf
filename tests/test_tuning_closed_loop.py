"""tuning/closed_loop.py: the smoothed CasADi loop is the symbolic law and reproduces the exact NumPy
simulation, and a scenario with the one limit the loop does not model (traction) is refused."""
from pathlib import Path

import numpy as np
import pytest

from common.errors import UserError
from derivations import numeric
from derivations.gains import Gains
from tuning.closed_loop import law_function
from tuning.objective import Weights, build_objective, exact_costs, scenario_data, z_from_gains
from tuning.problem import load_set
from tuning.smoothing import Smoothing

ROOT = Path(__file__).resolve().parents[1]
TUNE = ROOT / "tuning" / "scenarios" / "tune"


def test_smoothed_law_is_the_symbolic_law_away_from_its_kinks():
    """The tuning copy is the SymPy law with |.|, sgn and 1/D smoothed: with tiny widths it
    equals derivations.numeric at random states (the law is never retyped)."""
    rng = np.random.default_rng(0)
    n = 60
    pose = rng.normal(size=(n, 3)) * [0.5, 0.5, 1.0]
    ref = np.column_stack([rng.normal(size=(n, 3)) * [0.5, 0.5, 1.0], rng.uniform(0.2, 2, n), rng.normal(size=n)])
    sigma = rng.uniform(-0.2, 0.2, n)
    gains = Gains(1.3, 0.7, 2.1, 1.7, 1.6, 0.4, 0.8)
    for reaching in ("tanh", "sgn"):
        f = law_function("exact", reaching, Smoothing(abs_eps=1e-12, den_eps=1e-12, sat_eps=1e-12))
        v_ref, w_ref, d_ref = numeric.control(pose, ref, sigma, gains, "exact", reaching)
        ok = np.abs(d_ref) > 0.05
        out = [np.array(f(pose[i], ref[i], sigma[i], gains.as_tuple())).astype(float).ravel() for i in range(n)]
        out = np.array(out)
        np.testing.assert_allclose(out[ok, 0], v_ref[ok], rtol=1e-8, atol=1e-9)
        np.testing.assert_allclose(out[ok, 1], w_ref[ok], rtol=1e-8, atol=1e-9)


def test_tuning_scenario_with_the_traction_limit_is_a_one_line_error_and_the_other_limits_are_tuned():
    """The tuner's CasADi loop has the ramp, the turn limit and the drive (tests/test_actuator.py) but no
    traction limit: such a scenario is refused, naming the field and the stand-in (actuator.accel), instead
    of being tuned as another loop than the one it would be checked on."""
    base = load_set([TUNE / "circle_longitudinal.toml"], horizon=1.0)[0]
    with pytest.raises(UserError, match="vehicle.traction_accel = 2.8: the tuner's loop does not model it; give "
                                        "the limit as actuator.accel"):
        scenario_data(base.with_(vehicle={"traction_accel": 2.8}), 1)
    assert not scenario_data(base, 1).actuated
    for change in ({"controller": {"accel_limit": 2.0}}, {"controller": {"turn_limit": 0.0}},
                   {"actuator": {"delay": 1}}):
        assert scenario_data(base.with_(**change), 1).actuated


@pytest.mark.parametrize("path", [TUNE / "circle_longitudinal.toml", TUNE / "figure8_sigma_step.toml",
                                  ROOT / "tuning" / "scenarios" / "heldout" / "circle_large_noisy.toml"])
def test_casadi_loop_matches_the_exact_simulation(path):
    """The CasADi closed loop (same substeps, tiny smoothing) reproduces verify.sim.simulate's run,
    with longitudinal slip, a slip step with saturation, and pose noise: every objective term
    agrees to 1e-6 relative, so the tuner optimises the plant it reports on."""
    assert_loop_matches_simulation(load_set([path], horizon=5.0)[0])


def assert_loop_matches_simulation(s):
    """Every objective term of the CasADi loop (tiny smoothing) within 1e-6 of verify.sim.simulate's run of ``s``."""
    from verify.sim.simulate import simulate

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
