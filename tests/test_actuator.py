"""The wheel drive ([actuator]: delay, rate-limited lag) in the simulator and in the tuner's CasADi loop,
and the ramp and turn limit in that loop: one SymPy definition (derivations.actuator, command_limits),
the exact ODE solution, the defaults leaving every run as it was, and the CasADi loop agreeing with
verify.sim.simulate on a run with all of them."""
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from common.errors import UserError
from derivations.actuator import drive_parameters
from derivations.gains import Gains
from derivations.numeric import drive_function
from derivations.to_casadi import drive_casadi
from tuning.objective import COMPONENTS, Weights, build_objective, exact_costs, scenario_data, z_from_gains
from tuning.problem import load_set
from tuning.smoothing import Smoothing
from verify.sim.actuator import Drive
from verify.sim.scenario import Scenario, load_scenario
from verify.sim.simulate import simulate, simulate_batch

TUNE = Path(__file__).resolve().parents[1] / "tuning" / "scenarios" / "tune"


PAPER = Gains(1.5, 1.5, 3.0, 3.0, 1.5, 0.5, 2.0)
EXACT = Smoothing(abs_eps=1e-9, den_eps=1e-9, sat_eps=1e-9, drive_lag=0.0)
ALL_LIMITS = {"actuator": {"lag": 0.04, "accel": 3.0, "delay": 1},
              "controller": {"accel_limit": 4.0, "turn_limit": 0.3, "turn_limit_per_speed": 0.5}}


def _ode(u, s0, accel, lag, t):
    """ds/dt = clip((u - s) / lag, -accel, accel), integrated to 1e-12 (lag 0: the ramp to u at accel)."""
    if lag == 0:
        return s0 + np.sign(u - s0) * np.minimum(abs(u - s0), accel * t)

    def rhs(_, s):
        return np.clip((u - s) / lag, -accel, accel)

    return solve_ivp(rhs, (0, t[-1]), [s0], t_eval=t, rtol=1e-12, atol=1e-13, max_step=1e-3).y[0]


@pytest.mark.parametrize("u, s0, accel, lag", [(1.0, 0.0, 2.0, 0.1), (-0.3, 0.5, 20.0, 0.04), (0.05, 0.0, 2.0, 0.1),
                                               (2.0, 1.0, np.inf, 0.02), (1.0, -1.0, 5.0, 0.0)])
def test_drive_is_the_exact_solution_of_the_rate_limited_lag(u, s0, accel, lag):
    """The closed form (NumPy and CasADi, from one SymPy expression) is the ODE's solution, through the
    rate-limited phase and the lag's tail, and with no lag or no limit (their stand-ins)."""
    t = np.linspace(0.0, 0.6, 61)
    lag_e, accel_e = drive_parameters(lag, accel)
    numpy_form = drive_function()(u, s0, accel_e, lag_e, t)
    casadi_form = np.array([float(drive_casadi()(u, s0, accel_e, lag_e, tk)) for tk in t])
    np.testing.assert_allclose(numpy_form, _ode(u, s0, accel, lag, t), atol=1e-8)
    np.testing.assert_allclose(casadi_form, numpy_form, rtol=0, atol=1e-14)
    assert numpy_form[0] == s0  # the wheel speed is continuous


def test_drive_state_keeps_the_rate_limit_and_the_delay():
    """Over random commands the wheel speed never changes faster than accel, and with delay = 1 the drive
    receives each command one period late (here with no lag or limit: the node speeds are that command)."""
    radius, period, accel = 0.3, 0.01, 2.0
    s = Scenario("x", 1.0)
    limited = Drive([s.with_(actuator={"lag": 0.02, "accel": accel})], period, 4)
    late = Drive([s.with_(actuator={"delay": 1})], period, 4)
    rng = np.random.default_rng(3)
    previous = np.zeros(1)
    for command in rng.normal(scale=5.0, size=(50, 2, 1)):
        nodes = limited.period_nodes(command[0], command[1], np.array([radius]))
        speeds = radius * np.array([nodes(j) for j in range(9)])[:, :, 0]  # (node, side), m/s
        assert np.all(np.abs(np.diff(speeds, axis=0)) <= accel * period / 8 * (1 + 1e-9))
        delayed = late.period_nodes(command[0], command[1], np.array([radius]))
        assert all(delayed(j)[0] == previous for j in range(9))
        previous = command[0]


@pytest.mark.slow  # make verify; a cheaper test covers this hop in make test
def test_defaults_and_runs_without_a_drive_are_unchanged():
    """A default [actuator] table is no drive; a run without one gives the same arrays bit for bit when it
    shares a batch with a drive; a drive changes the run."""
    s = load_scenario(TUNE / "circle_noslip.toml").with_(duration=1.0)
    alone = simulate_batch([s])
    assert not s.actuator.active
    mixed = simulate_batch([s, s.with_(**ALL_LIMITS)])
    for name in ("x", "y", "theta", "wl", "wr", "v", "w"):
        assert np.array_equal(getattr(mixed, name)[0], getattr(alone, name)[0]), name
    assert np.max(np.abs(mixed.x[1] - alone.x[0])) > 1e-3


def test_a_drive_with_the_traction_limit_is_a_one_line_error():
    s = load_scenario(TUNE / "circle_noslip.toml").with_(duration=0.5, actuator={"lag": 0.04},
                                                         vehicle={"traction_accel": 2.8})
    with pytest.raises(UserError, match="circle_noslip: \\[actuator\\] with vehicle.traction_accel"):
        simulate_batch([s])


def test_casadi_loop_with_drive_ramp_and_turn_limit_is_the_simulation():
    """The tuner's actuated loop (lag 40 ms, 3 m/s^2 rate limit, one-period delay, a 4 m/s^2 ramp and a turn
    limit, under longitudinal slip) reproduces verify.sim.simulate: every objective term to 1e-9 relative.
    The ramp and the turn limit both act (the run differs without either)."""
    s = load_set([TUNE / "circle_longitudinal.toml"], horizon=3.0)[0].with_(**ALL_LIMITS)
    data = scenario_data(s, s.simulation.substeps)
    assert data.actuated
    f = build_objective([data], Weights(), substeps=s.simulation.substeps, smoothing=EXACT, parallel=False, jit=False)
    model = np.array(f(z_from_gains(PAPER.as_tuple()))[2]).ravel()
    runs = [s, s.with_(controller={"accel_limit": np.inf}), s.with_(controller={"turn_limit": np.inf})]
    results = simulate(runs, gains=np.tile(PAPER.as_tuple(), (3, 1)))
    exact = [exact_costs(batch, j, run) for (batch, j), run in zip(results, runs)]
    for idx, name in enumerate(COMPONENTS):
        assert model[idx] == pytest.approx(exact[0][name], rel=1e-9, abs=1e-14), name
    assert results[0][0].ramped[results[0][1]].any()
    for other in exact[1:]:
        assert abs(other["position"] / exact[0]["position"] - 1) > 1e-3
