"""Closed loop: trajectories, batch = individual runs, slip compensation, singular/saturated steps."""
import math

import numpy as np
import pytest

from derivations.gains import Gains
from verify.sim.metrics import batch_metrics, position_error
from verify.sim.plant import Vehicle
from verify.sim.scenario import Controller, Estimate, Scenario, Simulation
from verify.sim.simulate import simulate, simulate_batch
from verify.sim.slip_profiles import Profile, ProfileBatch
from verify.sim.trajectories import Circle, FigureEight, Waypoints

SIGMA = {"sigma": Profile("constant", {"value": 0.1})}


def test_paper_circle_reference():
    t = np.linspace(0, 10, 101)
    ref = Circle().reference(t)
    np.testing.assert_allclose(ref[:, 0], np.sin(t))
    np.testing.assert_allclose(ref[:, 1], np.cos(t))
    np.testing.assert_allclose(ref[:, 2], -t)
    np.testing.assert_allclose(ref[:, 3], 1.0)
    np.testing.assert_allclose(ref[:, 4], -1.0)


@pytest.mark.parametrize("traj", [FigureEight(2.0, 0.5), Circle(2.0, -0.3),
                                  Waypoints([[0, 0], [3, 1], [4, 4], [0, 3]], 1.0, True),
                                  Waypoints([[0, 0], [3, 1], [4, 4], [0, 3]], 0.5, False)],
                         ids=["eight", "circle_ccw", "closed_spline", "open_spline"])
def test_feedforward_consistent_with_the_curve(traj):
    """Eq. 13: (X', Y') = v_d (cos theta_d, sin theta_d) and theta_d' = omega_d (finite differences)."""
    t = np.linspace(0.0, 8.0, 8001)
    r = traj.reference(t)
    dt = t[1] - t[0]
    dx, dy = np.gradient(r[:, 0], dt), np.gradient(r[:, 1], dt)
    sl = slice(5, -5)
    np.testing.assert_allclose(dx[sl], (r[:, 3] * np.cos(r[:, 2]))[sl], atol=1e-4)
    np.testing.assert_allclose(dy[sl], (r[:, 3] * np.sin(r[:, 2]))[sl], atol=1e-4)
    np.testing.assert_allclose(np.gradient(r[:, 2], dt)[sl], r[sl, 4], atol=1e-3)
    assert np.all(np.abs(np.diff(r[:, 2])) < 0.1)  # continuous, unwrapped heading


def _base(**kw):
    return Scenario("t", 6.0, controller=Controller("exact", "tanh", 100.0), **kw)


def test_batch_equals_individual_runs():
    runs = [_base(), _base(slip=SIGMA).with_(controller={"variant": "paper_noslip"}, estimate=Estimate("none")),
            _base(trajectory=FigureEight()).with_(controller={"variant": "kanayama"}),
            _base(slip={"i_L": Profile("sinusoid", {"mean": 0.1, "amplitude": 0.05, "period": 2.0})},
                  simulation=Simulation(noise_std=0.003, seed=4))]
    together = simulate_batch(runs)
    for j, s in enumerate(runs):
        alone = simulate_batch([s])
        for name in ("x", "y", "theta", "v", "w"):
            np.testing.assert_allclose(getattr(together, name)[j], getattr(alone, name)[0], rtol=0, atol=1e-12)


GAINS = Gains(1, 1, 5, 5, 1.5, 0.5, 3)
# The printed reaching law (exponents alpha, 1 + beta > 1) converges slower than exponentially
# near s = 0, so "converged" here is the error at 20 s, not a steady-state peak.


def test_exact_law_removes_the_steady_slip_error_noslip_law_does_not():
    ex = _base(slip=SIGMA, estimate=Estimate("exact")).with_(duration=20.0, controller={"gains": GAINS})
    un = ex.with_(controller={"variant": "paper_noslip"}, estimate=Estimate("none"))
    res = simulate_batch([ex, un])
    e = position_error(res)
    assert e[0, -1] < 1e-3
    assert np.all(e[1, res.t > 10] > 0.05)  # a constant offset of about sigma / c
    assert not res.singular.any()


def test_longitudinal_slip_compensated_by_wheel_inversion():
    slip = {"i_L": Profile("constant", {"value": 0.12}), "i_R": Profile("constant", {"value": 0.08})}
    good = _base(slip=slip).with_(duration=20.0, controller={"gains": GAINS})
    blind = good.with_(estimate=Estimate("none"))
    e = position_error(simulate_batch([good, blind]))
    assert e[0, -1] < 1e-3 < 0.01 < e[1, -1]


def test_singular_commands_are_zeroed_and_counted():
    """i_L estimate = 1 makes Eq. 8's inverse divide by zero: every step is singular, the robot stays."""
    s = _base(slip={"i_L": Profile("constant", {"value": 0.5})}, estimate=Estimate("scaled", scale=2.0))
    s = s.with_(duration=0.5)
    res = simulate_batch([s])
    assert res.singular.all()
    assert np.all(res.wl == 0) and np.all(res.wr == 0)
    np.testing.assert_allclose(res.x[0], s.initial_pose[0])


def test_saturation_limits_wheel_speed():
    s = _base(vehicle=Vehicle(wheel_speed_limit=0.8)).with_(controller={"gains": Gains(3, 3, 8, 8, 1.5, 0.5, 2)})
    res = simulate_batch([s])
    m = batch_metrics(res)
    assert m["saturated_steps"][0] > 0
    assert m["peak_wheel_speed"][0] <= 0.8 + 1e-12


def test_gains_override_and_grouping():
    runs = [_base(), _base().with_(duration=3.0)]
    out = simulate(runs, gains=[[1, 1, 2, 2, 1.5, 0.5, 1], [2, 2, 4, 4, 1.5, 0.5, 2]])
    assert len(out[0][0].t) == 601 and len(out[1][0].t) == 301
    assert out[0][0] is not out[1][0]
    base = simulate_batch([_base().with_(duration=3.0)], gains=[[2, 2, 4, 4, 1.5, 0.5, 2]])
    np.testing.assert_allclose(out[1][0].x[0], base.x[0], atol=1e-12)


def test_noise_is_seeded():
    s = _base(simulation=Simulation(noise_std=0.01, seed=3)).with_(duration=2.0)
    a, b = simulate_batch([s]), simulate_batch([s])
    np.testing.assert_array_equal(a.x, b.x)
    c = simulate_batch([s.with_(simulation={"seed": 4})])
    assert not np.array_equal(a.x, c.x)


def test_profiles_batch():
    ps = [Profile("step", {"before": 1.0, "after": 2.0, "time": 1.0}),
          Profile("sinusoid", {"mean": 0.0, "amplitude": 1.0, "period": 4.0}),
          Profile("constant", {"value": 8.0}, unit="deg"),
          Profile("random_walk", {"start": 0.1, "std": 1.0, "seed": 1, "min": 0.0, "max": 0.2})]
    b = ProfileBatch(ps, 10.0)
    v0, v1 = b(0.5), b(1.0)
    assert v0[0] == 1.0 and v1[0] == 2.0
    assert v1[1] == pytest.approx(1.0)
    assert v0[2] == pytest.approx(math.tan(math.radians(8)))
    walk = np.array([b(t)[3] for t in np.linspace(0, 10, 500)])
    assert walk.min() >= 0.0 and walk.max() <= 0.2 and walk[0] == 0.1
    assert np.ptp(walk) > 0.05
    np.testing.assert_array_equal(walk, [ProfileBatch(ps, 10.0)(t)[3] for t in np.linspace(0, 10, 500)])


@pytest.mark.slow  # long: `make verify` runs it, `make test` keeps a faster sample of the same check
def test_position_error_decreases_on_the_field_path():
    """The exact law on the shipped random-walk field scenario keeps the error within 5 cm after 10 s."""
    from verify.sim.scenario import SCENARIO_DIR, load_scenario
    s = load_scenario(SCENARIO_DIR / "field_waypoints_random_walk.toml").with_(duration=20.0)
    res = simulate_batch([s])
    e = position_error(res)[0]
    assert np.max(e[res.t >= 10]) < 0.05


def test_cli_runs_the_scenarios_with_a_gains_files_gains(tmp_path):
    """``--gains FILE``: the scenarios run with that file's gains (read by derivations.gains.load_gains)."""
    import json

    from common.errors import UserError
    from verify.sim import simulate as sim
    from verify.sim.scenario import SCENARIO_DIR, dump_scenario, load_scenario

    path = tmp_path / "short.toml"
    path.write_text(dump_scenario(load_scenario(SCENARIO_DIR / "paper_slip_exact.toml").with_(duration=3.0)))
    mine = {"xi1": 3.0, "xi2": 3.0, "k1": 8.0, "k2": 8.0, "alpha": 1.5, "beta": 0.5, "c": 2.0}
    gains_file = tmp_path / "mine.json"
    gains_file.write_text(json.dumps({"law": "exact", "reaching": "tanh", "gains": mine}))
    out = {}
    for name, extra in (("file", []), ("mine", ["--gains", str(gains_file)])):
        out[name] = tmp_path / f"{name}.json"
        assert sim.main([str(path), "--json", str(out[name]), *extra]) == 0
    ran = load_scenario(path).with_(controller={"gains": Gains(**mine)})
    [(batch, j)] = simulate([ran])
    expected = float(batch_metrics(batch)["ss_peak"][j])
    scenario = load_scenario(path).name
    with_gains, without = (json.loads(out[k].read_text())[scenario]["ss_peak"] for k in ("mine", "file"))
    assert with_gains == pytest.approx(expected, rel=1e-12) and with_gains != without
    gains_file.write_text(json.dumps({"law": "exact", "reaching": "tanh", "gains": {**mine, "alpha": 0.5}}))
    with pytest.raises(UserError, match=r"mine.json: gains.alpha: must be > 1"):
        sim.main([str(path), "--gains", str(gains_file)])
