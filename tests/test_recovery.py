"""Recovery near and outside the law's domain: derivation, simulation, generated C (SIL), start-pose grid."""
import math

import numpy as np
import pytest
import sympy as sp

from codegen import binding
from common.errors import UserError
from derivations import numeric
from derivations.kanayama import lyapunov_rate
from derivations.recovery import DEFAULT_BANDS
from verify.sim.kanayama import DEFAULT_KANAYAMA
from verify.sim.plant import ramp, traction_accel_limit, traction_step
from verify.sim.scenario import Controller, Scenario, dump_scenario, parse_scenario
from verify.sim.simulate import simulate_batch
from verify.sim.trajectories import Circle

TUNED = dict(xi1=99.996865, xi2=0.010085432, k1=19.222261, k2=11.574023, alpha=1.0010248, beta=0.0010014822,
             c=2.9361891)


def _bands():
    b = DEFAULT_BANDS
    return (b["band_low"], b["band_high"], b["radius_low"], b["radius_high"], math.radians(b["heading_low_deg"]),
            math.radians(b["heading_high_deg"]))


def _params():
    k = DEFAULT_KANAYAMA
    return np.array([k.kx, k.ky, k.ktheta, *_bands()])


def _draw(n, seed=5):
    """Rows of LAW_ARGS + RECOVERY_PARAMS around a reference: ahead, behind, sideways, reversed."""
    rng = np.random.default_rng(seed)
    gains = np.array(list(TUNED.values()))
    rows = np.empty((n, 16 + 9))
    rows[:, 0:2] = rng.uniform(-2, 2, (n, 2))
    rows[:, 2] = rng.uniform(-math.pi, math.pi, n)
    near = np.arange(n) % 2 == 0  # half close to the reference (the law's own region), half anywhere
    spread = np.where(near, 0.15, 1.5)[:, None]
    rows[:, 3:5] = rows[:, 0:2] + rng.uniform(-1, 1, (n, 2)) * spread
    rows[:, 5] = rows[:, 2] + rng.uniform(-1, 1, n) * np.where(near, 0.5, math.pi)
    rows[:, 6] = rng.uniform(0.2, 1.5, n)
    rows[:, 7] = rng.uniform(-0.5, 0.5, n)
    rows[:, 8] = rng.uniform(-0.2, 0.2, n)
    rows[:, 9:16] = gains
    rows[:, 16:] = _params()
    return rows


def test_kanayama_lyapunov_rate_is_nonpositive():
    dV = sp.factor(lyapunov_rate())
    from derivations.kanayama import K_theta, K_x, K_y
    from derivations.symbols import X_e, theta_e, v_d
    expected = -(K_theta * v_d * sp.sin(theta_e) ** 2 + K_x * K_y * X_e ** 2) / K_y
    assert sp.simplify(dV - expected) == 0


def test_recovery_law_is_the_sliding_mode_law_inside_and_kanayama_outside():
    rows = _draw(4000)
    v, w, d, lam = numeric.recovery_function()(*rows.T)
    v0, w0, d0 = numeric.control_function()(*rows[:, :16].T)
    inside = lam == 1
    assert inside.sum() > 100 and (lam == 0).sum() > 100
    np.testing.assert_allclose(v[inside], v0[inside], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(w[inside], w0[inside], rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(d, d0)
    kv, kw = numeric.kanayama_function()(*rows[:, :8].T, *rows[:, 16:19].T)
    outside = lam == 0
    np.testing.assert_allclose(v[outside], kv[outside], rtol=1e-12, atol=1e-12)
    assert np.isfinite(v).all() and np.isfinite(w).all()
    assert ((d < numeric.SINGULAR_EPS) & np.isfinite(v)).sum() > 100  # the hard stop's set is covered


def test_recovery_command_is_continuous_across_the_singular_set():
    """Sweep the reference along the robot's heading through 1 + c X_e = 0: no jump in (v, omega)."""
    n = 20001
    c = TUNED["c"]
    xd = np.linspace(-1.0 / c - 0.3, 0.2, n)  # reference from well behind (outside) to ahead
    rows = np.zeros((n, 25))
    rows[:, 3] = xd
    rows[:, 4] = 0.1
    rows[:, 5] = 0.3
    rows[:, 6] = 1.0
    rows[:, 9:16] = list(TUNED.values())
    rows[:, 16:] = _params()
    v, w, d, lam = numeric.recovery_function()(*rows.T)
    step = xd[1] - xd[0]
    assert np.max(np.abs(np.diff(v))) < 2e3 * step and np.max(np.abs(np.diff(w))) < 2e3 * step
    v0, w0, _ = numeric.control_function()(*rows[:, :16].T)
    assert np.nanmax(np.abs(w0[np.isfinite(w0)])) > 1e3  # the law itself bursts there


@pytest.fixture(scope="module")
def recover_lib(tmp_path_factory):
    return binding.Library(binding.build(tmp_path_factory.mktemp("recover"), "double"))


def _c_recover(lib, rows, mode=1):
    return lib.recover(np.concatenate([rows[:, :16], np.full((len(rows), 1), float(mode)), rows[:, 16:]], axis=1))


def test_generated_c_recovery_matches_python(recover_lib):
    rows = _draw(3000, seed=11)
    out, codes = _c_recover(recover_lib, rows)
    v, w, d, lam = numeric.recovery_function()(*rows.T)
    err = np.abs(out - np.stack([v, w], 1)) / np.maximum(1, np.abs(np.stack([v, w], 1)))
    assert err.max() < 1e-10
    np.testing.assert_array_equal(codes, np.where(lam < 1, 1, 0))  # ASMC_RECOVERING = 1, ASMC_OK = 0
    assert (codes == 1).sum() > 100 and (codes == 0).sum() > 100


def test_generated_c_stop_mode_is_the_hard_stop(recover_lib):
    rows = _draw(2000, seed=12)
    out, codes = _c_recover(recover_lib, rows, mode=0)
    _, _, d = numeric.control_function()(*rows[:, :16].T)
    singular = numeric.outside_domain(d)
    assert singular.sum() > 50
    assert (codes[singular] == -3).all() and (out[singular] == 0).all()


def test_generated_c_recovery_rejects_bad_parameters(recover_lib):
    rows = _draw(4, seed=13)
    rows[0, 20] = rows[0, 19] = 0.5  # band_low == band_high
    rows[1, 16] = -1.0               # kx <= 0
    rows[2, 22] = np.nan             # NaN heading band
    out, codes = _c_recover(recover_lib, rows)
    assert list(codes[:3]) == [-2, -2, -1] and (out[:3] == 0).all()
    _, bad_mode = _c_recover(recover_lib, rows[3:], mode=7)
    assert bad_mode[0] == -4


def test_generated_default_recovery_matches_python(recover_lib):
    out = recover_lib.default_recovery()
    assert out[0] == 1
    np.testing.assert_allclose(out[1:], _params(), rtol=1e-15)


def _grid_scenarios(offsets, bearings, headings, mode="blend", duration=12.0):
    from derivations.gains import Gains
    traj = Circle(3.0, 0.4)
    ref0 = traj.reference(np.array([0.0]))[0]
    base = Scenario("grid", duration, traj, controller=Controller(gains=Gains(**TUNED)))
    out = []
    for r in offsets:
        for b in bearings:
            for h in headings:
                th = ref0[2] + math.radians(b)
                pose = (ref0[0] + r * math.cos(th), ref0[1] + r * math.sin(th), ref0[2] + math.radians(h))
                out.append(base.with_(initial_pose=pose, controller={"recovery": {"mode": mode}}))
    return out


def test_recovery_grid_sample_reaches_the_band_where_the_hard_stop_sticks():
    """A fast sample of the start-pose grid (the full one is the recovery_grid campaign)."""
    from verify.sim.metrics import batch_metrics
    runs = _grid_scenarios([0.4, 1.5], [0, 90, 180, 270], [0, 180])
    blend = batch_metrics(simulate_batch(runs))
    stop = batch_metrics(simulate_batch([s.with_(controller={"recovery": {"mode": "stop"}}) for s in runs]))
    assert np.isfinite(blend["settle_2mm"]).all()
    assert blend["singular_steps"].sum() == 0
    assert (stop["singular_steps"] > 0).sum() >= 2  # the naive baseline gets stuck from some of these


@pytest.mark.slow
def test_recovery_grid_full():
    """576 start poses: 6 offsets x 12 bearings x 8 headings, 20 s each."""
    from verify.sim.metrics import batch_metrics
    runs = _grid_scenarios([0.05, 0.2, 0.4, 0.8, 1.5, 3.0], range(0, 360, 30), range(0, 360, 45), duration=20.0)
    assert len(runs) >= 500
    m = batch_metrics(simulate_batch(runs))
    assert np.isfinite(m["settle_2mm"]).all()
    assert m["singular_steps"].sum() == 0


def test_turn_limit_bounds_the_turn_correction_in_the_simulator():
    """Started 0.5 m beside a line: the recorded omega - omega_d stays within rate + per_speed times the
    speed of the command applied over the period before, the limit is reached, and the robot still
    reaches the line (more slowly than without the limit)."""
    from derivations.gains import Gains
    from verify.sim.metrics import position_error
    from verify.sim.trajectories import make_trajectory
    line = make_trajectory({"kind": "line", "speed": 1.0})
    base = Scenario("turn", 20.0, line, initial_pose=(0.0, -0.5, 0.0), controller=Controller(gains=Gains(**TUNED)))
    limited = base.with_(controller={"turn_limit": 0.0, "turn_limit_per_speed": 0.5})
    b = simulate_batch([base, limited])
    R = base.vehicle.wheel_radius
    applied = np.concatenate([[0.0], R * (b.wl[1, :-1] + b.wr[1, :-1]) / 2])
    correction = np.abs(b.w[1] - b.wd[1])
    assert np.all(correction <= 0.5 * np.abs(applied) + 1e-12)
    assert np.any(correction >= 0.5 * np.abs(applied) - 1e-12) and correction[0] == 0.0  # none at rest
    assert np.abs(b.w[0] - b.wd[0]).max() > 2 * correction.max()
    err = position_error(b)
    assert err[1, -1] < 2e-3 and np.argmax(err[1] < 0.05) > np.argmax(err[0] < 0.05)


def test_scenario_recovery_round_trip_and_errors():
    s = Scenario("x", 1.0).with_(controller={"recovery": {"mode": "blend", "band_low": 0.3}, "accel_limit": 2.0,
                                             "turn_limit": 0.1, "turn_limit_per_speed": 0.05},
                                 vehicle={"traction_accel": 2.8})
    import tomllib
    back = parse_scenario(tomllib.loads(dump_scenario(s)))
    assert back.table() == s.table() and back.controller == s.controller and back.vehicle == s.vehicle
    table = tomllib.loads(dump_scenario(s))
    table["controller"]["recovery"]["band_low"] = 0.95
    with pytest.raises(Exception, match="band_low .* must be below band_high"):
        parse_scenario(table)
    for key, bad in (("turn_limit", -0.1), ("turn_limit_per_speed", -1.0), ("turn_limit_per_speed", "inf")):
        table = tomllib.loads(dump_scenario(s))
        table["controller"][key] = bad
        with pytest.raises(UserError, match=f"controller.{key}"):
            parse_scenario(table)
    table["controller"]["recovery"] = {"mode": "drive_on"}
    with pytest.raises(Exception, match="controller.recovery.mode: unknown"):
        parse_scenario(table)


def test_traction_helpers():
    assert traction_accel_limit(0.4, 15.0) == pytest.approx(9.81 * math.sqrt((0.4 * math.cos(math.radians(15))) ** 2
                                                                           - math.sin(math.radians(15)) ** 2))
    assert traction_accel_limit(0.2, 15.0) == 0.0  # mu < tan(15 deg): slides
    g = traction_step(np.array([0.0, 1.0]), np.array([2.0, 0.5]), np.array([1.0, 1.0]), 0.1)
    np.testing.assert_allclose(g, [0.1, 0.9])
    wl, wr, lim = ramp(np.array([10.0]), np.array([5.0]), np.zeros(1), np.zeros(1), 0.3, 3.0, 0.01)
    assert lim[0] and 0.3 * wl[0] == pytest.approx(0.03) and wr[0] == pytest.approx(wl[0] / 2)


def test_standing_start_spins_without_ramp_and_not_with_it():
    """Traction limit of 15 deg, mu 0.4 on the kinematic plant: the law's first command spins the
    wheels; a ramp at 90 % of the traction limit keeps the wheelspin ratio small."""
    from derivations.gains import Gains
    accel = float(traction_accel_limit(0.4, 15.0))
    traj = Circle(3.0, 0.4)
    base = Scenario("start", 4.0, traj, initial_pose=(0.0, 3.0, 0.0), controller=Controller(gains=Gains(**TUNED)),
                    ).with_(vehicle={"traction_accel": accel})
    plain, ramped = base, base.with_(controller={"accel_limit": 0.9 * accel})
    b = simulate_batch([plain, ramped])
    spin = b.spin.max(axis=1)
    assert spin[0] > 0.5 and spin[1] < 0.1
    assert b.ramped[1].any() and not b.ramped[0].any()


def test_soft_start_reference_keeps_a_standing_start_on_the_path_without_wheelspin():
    """Standing start on the path, 15 deg and mu 0.4: the reference starting from rest at 2.5 m/s^2
    asks for no speed step, so neither wheelspin nor lag builds up (no command ramp at all)."""
    from derivations.gains import Gains
    from verify.sim.metrics import batch_metrics, position_error
    accel = float(traction_accel_limit(0.4, 15.0))
    line = {"kind": "waypoints", "points": [[0.0, 0.0], [10.0, 0.0], [20.0, 0.0]], "speed": 1.0, "closed": False}
    from verify.sim.trajectories import make_trajectory
    runs = [Scenario("start", 6.0, make_trajectory(dict(line, **extra)), initial_pose=(0.0, 0.0, 0.0),
                     controller=Controller(gains=Gains(**TUNED))).with_(vehicle={"traction_accel": accel})
            for extra in ({}, {"start_accel": 2.5})]
    b = simulate_batch(runs)
    spin, off = b.spin.max(axis=1), position_error(b).max(axis=1)
    assert spin[0] > 0.5 and off[0] > 0.1       # reference at full speed: the wheels spin, the robot lags
    assert spin[1] < 0.1 and off[1] < 0.01      # from rest: under 10 % wheelspin and far under 0.2 m off the path
    assert np.isfinite(batch_metrics(b)["settle_2mm"][1])
