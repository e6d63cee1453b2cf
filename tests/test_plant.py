"""The plant (verify.sim.plant) against analytic solutions: straight line, constant slip, arcs."""
import math

import numpy as np
import pytest

from verify.sim.plant import Vehicle, body_speed, integrate_period, saturate, wheel_commands

R, B = 0.3, 1.0


def _const(sigma, il, ir):
    value = (sigma, il, ir)
    return lambda j: value  # the same slip at every RK4 node


@pytest.mark.parametrize("sigma", [0.0, 0.05, -0.1, 0.2])
def test_straight_line_under_lateral_slip(sigma):
    """Eq. 11 with omega = 0: a straight line at theta - atan(sigma), speed v sqrt(1 + sigma^2)."""
    theta0, v, T = 0.7, 1.3, 2.0
    w = np.array([v / R])
    x, y, th = integrate_period((np.zeros(1), np.zeros(1), np.full(1, theta0)), w, w, T, 10,
                                _const(sigma, 0.0, 0.0), R, B)
    direction = theta0 - math.atan(sigma)
    dist = v * math.sqrt(1 + sigma ** 2) * T
    assert x[0] == pytest.approx(dist * math.cos(direction), abs=1e-12)
    assert y[0] == pytest.approx(dist * math.sin(direction), abs=1e-12)
    assert th[0] == pytest.approx(theta0, abs=1e-15)


@pytest.mark.parametrize("i", [0.05, 0.1, 0.15])
def test_longitudinal_slip_scales_speed(i):
    v, T = 1.0, 3.0
    w = np.array([v / R])
    x, y, _ = integrate_period((np.zeros(1), np.zeros(1), np.zeros(1)), w, w, T, 10, _const(0.0, i, i), R, B)
    assert x[0] == pytest.approx((1 - i) * v * T, rel=1e-12)
    assert y[0] == pytest.approx(0.0, abs=1e-12)


def test_arc_matches_exact_solution_and_rk4_order():
    """Constant v, omega, sigma: the exact pose is an arc; RK4 error falls ~16x per halved step."""
    v, omega, sigma, T = 1.0, 0.8, 0.1, 2.0
    wl = np.array([(v - B * omega / 2) / R])
    wr = np.array([(v + B * omega / 2) / R])
    th_T = omega * T
    # Integral of v (cos th + sigma sin th, sin th - sigma cos th) with th = omega t.
    x_exact = v / omega * (math.sin(th_T) + sigma * (1 - math.cos(th_T)))
    y_exact = v / omega * ((1 - math.cos(th_T)) - sigma * math.sin(th_T))
    errs = []
    for n in (4, 8, 16):
        x, y, th = integrate_period((np.zeros(1), np.zeros(1), np.zeros(1)), wl, wr, T, n,
                                    _const(sigma, 0.0, 0.0), R, B)
        assert th[0] == pytest.approx(th_T, abs=1e-12)
        errs.append(math.hypot(x[0] - x_exact, y[0] - y_exact))
    assert errs[-1] < 1e-6
    assert errs[0] / errs[1] > 12 and errs[1] / errs[2] > 12


def test_wheel_commands_invert_eq8_with_estimated_slip():
    rng = np.random.default_rng(0)
    v, w = rng.uniform(-2, 2, 50), rng.uniform(-2, 2, 50)
    il, ir = rng.uniform(0, 0.2, 50), rng.uniform(0, 0.2, 50)
    wl, wr = wheel_commands(v, w, il, ir, R, B)
    v2, w2 = body_speed(wl, wr, il, ir, R, B)
    np.testing.assert_allclose(v2, v, atol=1e-12)
    np.testing.assert_allclose(w2, w, atol=1e-12)


def test_saturation_scales_both_wheels_and_keeps_curvature():
    wl, wr = np.array([10.0, 1.0, -20.0]), np.array([5.0, 2.0, 4.0])
    sl, sr, sat = saturate(wl, wr, R, 2.5)
    assert list(sat) == [True, False, True]
    assert np.all(R * np.maximum(np.abs(sl), np.abs(sr)) <= 2.5 + 1e-12)
    assert R * max(abs(sl[0]), abs(sr[0])) == pytest.approx(2.5)
    np.testing.assert_allclose(sl / sr, wl / wr)  # same ratio: same curvature
    assert (sl[1], sr[1]) == (1.0, 2.0)


def test_time_varying_slip_is_sampled_at_stage_times():
    """sigma(t) = t on a straight line heading 0: Y' = -sigma v, so Y(T) = -v T^2 / 2 exactly (RK4)."""
    v, T = 1.0, 1.0
    w = np.array([v / R])

    substeps = 3

    def slip(j):  # node j of the period lies at t = j h / 2
        return np.array([j * T / substeps / 2]), 0.0, 0.0
    _, y, _ = integrate_period((np.zeros(1), np.zeros(1), np.zeros(1)), w, w, T, substeps, slip, R, B)
    assert y[0] == pytest.approx(-v * T ** 2 / 2, abs=1e-12)


def test_rk4_is_the_same_integrator_on_numpy_and_casadi():
    """The simulator and the tuner/C loop share `rk4`: one step on symbols equals one on numbers."""
    import casadi as ca

    from verify.sim.plant import rk4

    def rate(x, u):
        return -u * x * x

    nodes = [1.0, 1.5, 2.0, 2.5, 3.0]
    num = rk4(rate, np.array([0.7]), lambda j: nodes[j], 0.05, 2)
    x = ca.SX.sym("x")
    sym = ca.Function("f", [x], [rk4(rate, x, lambda j: nodes[j], 0.05, 2)])
    assert float(sym(0.7)) == pytest.approx(float(num[0]), abs=1e-15)


def test_vehicle_defaults():
    assert Vehicle() == Vehicle(wheel_radius=0.3, track_width=1.0, wheel_speed_limit=2.5)
