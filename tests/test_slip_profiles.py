"""The slip model in the simulator: heading/speed-dependent sigma, signed i, effective track, line path."""
import math

import numpy as np
import pytest

from derivations.slip_model import slope_coefficients
from verify.sim.plant import body_speed, integrate_period, wheel_commands
from verify.sim.scenario import Scenario, dump_scenario, load_scenario, parse_scenario
from verify.sim.simulate import simulate
from verify.sim.slip_profiles import HeadingSlip, Profile, parse_slope
from verify.sim.trajectories import Circle, Line


def test_effective_track_turns_slower_and_the_believed_track_compensates():
    R, B, chi = 0.3, 1.0, 2.0
    wl, wr = wheel_commands(1.0, 0.5, 0.0, -0.1, R, B, chi)
    v, w = body_speed(wl, wr, 0.0, -0.1, R, B, chi)
    assert (float(v), float(w)) == pytest.approx((1.0, 0.5), abs=1e-14)
    assert float(body_speed(wl, wr, 0.0, -0.1, R, B, 1.0)[1]) == pytest.approx(1.0)  # believing 1 m: twice the turn


def test_creep_on_a_contour_line_is_a_constant_lateral_velocity():
    """Driving along +x with the slope falling to -y (to the right), the robot drifts right at
    the creep velocity whatever its speed (v >> v_0)."""
    sc, ss, uc, us = (float(e) for e in slope_coefficients(-math.pi / 2, 0.0, 0.03))
    h = HeadingSlip(sc, ss, uc, us, 0.05)
    for speed in (0.5, 1.5):
        w = np.array([speed / 0.3])
        T = 2.0
        slip = (0.0, 0.0, 0.0)
        _, y, _ = integrate_period((np.zeros(1), np.zeros(1), np.zeros(1)), w, w, T, 50, lambda j: slip, 0.3, 1.0,
                                   heading=h)
        lateral = -y[0] / T
        assert lateral == pytest.approx(0.03 * speed ** 2 / (speed ** 2 + 0.05 ** 2), rel=1e-9)


def test_slope_table_equals_heading_coefficients():
    h = parse_slope({"downhill_deg": 30.0, "sigma_amplitude": 0.1, "creep_speed": 0.02})
    th = np.linspace(0, 2 * math.pi, 13)
    rel = th - math.radians(30.0)
    expected = 0.1 * np.sin(rel) + 0.02 * np.sin(rel) * 1.0 / (1.0 + 0.05 ** 2)
    assert np.allclose(h(th, 1.0), expected, atol=1e-15)


SLOPE = """\
name = "slope"
duration = 6.0
[trajectory]
kind = "circle"
radius = 5.0
omega = 0.2
[initial_pose]
x = 0.0
y = 5.0
theta_deg = 0.0
[controller]
variant = "exact"
[slip]
sigma = { kind = "constant", value = 0.03 }
slope = { downhill_deg = -90.0, sigma_amplitude = 0.1 }
i_R = { kind = "constant", value = -0.1 }
[vehicle]
icr_expansion = 2.0
[estimate]
icr_expansion = 2.0
"""


def test_recorded_true_sigma_follows_the_heading():
    import tomllib
    s = parse_scenario(tomllib.loads(SLOPE))
    [(b, j)] = simulate([s])
    expected = 0.03 + 0.1 * np.sin(b.theta[j] + math.pi / 2)
    assert np.allclose(b.sigma[j], expected, atol=1e-12)
    # The known estimate uses the measured heading (no noise here): the same value.
    assert np.allclose(b.sigma_est[j], expected, atol=1e-12)


def test_round_trip_keeps_the_model_fields(tmp_path):
    import tomllib
    s = parse_scenario(tomllib.loads(SLOPE))
    p = tmp_path / "s.toml"
    p.write_text(dump_scenario(s))
    again = load_scenario(p)
    assert again.table() == s.table() and again.slip_heading == s.slip_heading
    assert again.vehicle.icr_expansion == 2.0 and again.estimate.icr_expansion == 2.0
    assert again.slip["i_R"].params == {"value": -0.1}


def test_paper_model_runs_are_unchanged_by_default_fields():
    """chi = 1 and no heading terms given explicitly: bit-identical to leaving them out."""
    base = Scenario("a", 3.0, slip={"sigma": Profile("constant", {"value": 0.08})})
    explicit = base.with_(vehicle={"icr_expansion": 1.0}, estimate={"icr_expansion": 1.0}, slip_heading=HeadingSlip())
    (b1, _), (b2, _) = simulate([base, explicit])
    assert np.array_equal(b1.x, b2.x) and np.array_equal(b1.theta, b2.theta)


def test_line_and_offset_circle_references():
    line = Line((1.0, 2.0), 30.0, 0.5).reference(np.array([0.0, 2.0]))
    assert line[1, :2] == pytest.approx([1.0 + math.cos(math.radians(30)), 2.0 + math.sin(math.radians(30))])
    assert line[:, 2] == pytest.approx([math.radians(30)] * 2) and np.all(line[:, 4] == 0)
    c = Circle(2.0, 0.5, center=(1.0, -1.0), phase_deg=90.0).reference(np.array([0.0]))[0]
    assert c[:3] == pytest.approx([3.0, -1.0, -math.pi / 2])
    assert Circle().params() == {"kind": "circle", "radius": 1.0, "omega": 1.0}


def test_shipped_slope_scenarios_measure_the_compensation():
    """Short runs of the two shipped slope scenarios: knowing sigma beats believing zero (steady-state peak:
    the uncompensated error swings with heading, so an RMS over a few seconds depends on the phase)."""
    from verify.sim.metrics import batch_metrics
    from verify.sim.scenario import SCENARIO_DIR
    runs = []
    for name in ("field_slope_circle_skid", "field_slope_contour_line"):
        s = load_scenario(SCENARIO_DIR / f"{name}.toml").with_(duration=12.0)
        runs += [s, s.with_(estimate={"mode": "none"})]
    res = simulate(runs)
    ss = [float(batch_metrics(b)["ss_peak"][j]) for b, j in res]
    assert ss[0] < ss[1] / 2 and ss[2] < ss[3] / 10, ss


def test_believing_the_mean_sigma_only():
    """estimate.heading_terms = false: the controller's sigma is the profile (0.03), the truth swings."""
    import tomllib
    s = parse_scenario(tomllib.loads(SLOPE.replace("[estimate]\n", "[estimate]\nheading_terms = false\n")))
    [(b, j)] = simulate([s.with_(duration=6.0)])
    assert np.all(b.sigma_est[j] == 0.03) and np.ptp(b.sigma[j]) > 0.05
    assert "heading_terms = false" in dump_scenario(s)


def test_a_periodic_table_is_a_true_slip_and_reads_back(tmp_path):
    """A `Periodic` profile in a file: the kinematic plant's true sigma is the table at t modulo the period
    (linear between knots), the file round-trips, and a longitudinal table out of range is refused."""
    import tomllib

    from common.errors import UserError

    text = SLOPE.replace('sigma = { kind = "constant", value = 0.03 }\nslope = { downhill_deg = -90.0, '
                         'sigma_amplitude = 0.1 }', 'sigma = { kind = "periodic", period = 2.0, '
                         'values = [0.0, 0.02, 0.04, 0.02] }')
    s = parse_scenario(tomllib.loads(text))
    [(b, j)] = simulate([s.with_(duration=3.0)])
    expected = np.interp(np.mod(b.t, 2.0), [0.0, 0.5, 1.0, 1.5, 2.0], [0.0, 0.02, 0.04, 0.02, 0.0])
    assert np.allclose(b.sigma[j], expected, atol=1e-12)
    p = tmp_path / "s.toml"
    p.write_text(dump_scenario(s))
    assert load_scenario(p).table() == s.table()
    bad = text.replace('i_R = { kind = "constant", value = -0.1 }',
                       'i_R = { kind = "periodic", period = 2.0, values = [0.0, 0.95] }')
    with pytest.raises(UserError, match="slip.i_R"):
        parse_scenario(tomllib.loads(bad))
