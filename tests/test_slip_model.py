"""The slip model of `derivations.slip_model`: paper special case, ICR track, slope mapping, limits."""
import math

import numpy as np
import pytest
import sympy as sp

from derivations import slip_model as m
from derivations.kinematics import wheel_to_body
from derivations.symbols import theta_p, v_p


@pytest.fixture(scope="module")
def checks():
    return {c.key: c for c in m.check_all()}


@pytest.mark.parametrize("key", ["special_case", "icr_track", "slope_mapping", "linear", "limits"])
def test_every_model_check_holds(checks, key):
    assert checks[key].holds, (key, checks[key].residual)


def test_default_track_factor_is_the_paper_eq8():
    assert all(sp.simplify(a - b) == 0 for a, b in zip(wheel_to_body(track_factor=1), wheel_to_body()))
    v, w = wheel_to_body(track_factor=m.chi)
    assert sp.simplify(w * m.chi - wheel_to_body()[1]) == 0 and sp.simplify(v - wheel_to_body()[0]) == 0


def test_creep_share_is_bounded_and_vanishes_at_standstill():
    f = m.lateral_slip_numeric()
    v = np.linspace(-3, 3, 6001)
    s = f(0.3, v, 0.0, 0.0, 0.0, 0.0, 0.05, 0.1)  # creep_sin = 0.05 m/s
    assert s[3000] == 0.0  # v = 0
    assert np.max(np.abs(s)) <= 0.05 * math.sin(0.3) / (2 * 0.1) + 1e-12
    lateral = s * v  # creep velocity keeps its sign whichever way the robot drives
    assert np.all(lateral >= 0)
    assert lateral[-1] == pytest.approx(0.05 * math.sin(0.3), rel=2e-3)


def test_measured_creep_speeds_fit_one_creep_velocity():
    # sigma = 0.057, 0.028, 0.019 at 0.5, 1.0, 1.5 m/s (physics-engine run, 10 deg slope, heading across)
    f = m.lateral_slip_numeric()
    u = 0.028
    pred = f(math.pi / 2, np.array([0.5, 1.0, 1.5]), 0, 0, 0, 0, u, m.CREEP_V0)
    assert np.allclose(pred, [0.057, 0.028, 0.019], atol=0.003)


def test_slope_coefficients_numeric_matches_sin_of_relative_heading():
    psi, a = math.radians(70.0), 0.1
    sc, ss, uc, us = (float(e) for e in m.slope_coefficients(psi, a, 0.0))
    f = m.lateral_slip_numeric()
    th = np.linspace(-4, 4, 50)
    assert np.allclose(f(th, 1.0, 0.03, sc, ss, uc, us, 0.1), 0.03 + a * np.sin(th - psi), atol=1e-14)


def test_plant_rates_numeric_reduces_to_paper_model():
    f = m.plant_rates_numeric()
    th, wl, wr, s, il, ir, R, b = 0.4, 3.0, 3.6, 0.05, 0.1, -0.1, 0.3, 1.0
    X, Y, T = f(th, wl, wr, s, il, ir, R, b, 1.0, 0, 0, 0, 0, 0.1)
    v = R * (wr * (1 - ir) + wl * (1 - il)) / 2
    w = R * (wr * (1 - ir) - wl * (1 - il)) / b
    assert (X, Y, T) == pytest.approx((v * (math.cos(th) + s * math.sin(th)), v * (math.sin(th) - s * math.cos(th)), w))
    assert f(th, wl, wr, s, il, ir, R, b, 2.0, 0, 0, 0, 0, 0.1)[2] == pytest.approx(w / 2)


def test_regressor_times_coefficients_is_sigma():
    beta = (0.03, 0.01, -0.02, 0.004, 0.02)
    phi = [sp.lambdify((theta_p, v_p, m.v_0), e)(1.1, 0.8, 0.1) for e in m.heading_regressor()]
    assert np.dot(phi, beta) == pytest.approx(m.lateral_slip_numeric()(1.1, 0.8, *beta, 0.1))


def test_numeric_regressor_matches_the_symbolic_one():
    phi = m.heading_regressor_numeric()(0.7, 1.3, 0.05)
    beta = np.array([0.02, -0.01, 0.05, 0.003, -0.02])
    assert np.dot(np.array(phi, dtype=float), beta) == pytest.approx(m.lateral_slip_numeric()(0.7, 1.3, *beta, 0.05))
    rows = m.heading_regressor_numeric()(np.array([0.1, 0.2, 0.3]), 1.0)
    assert rows.shape == (5, 3) and np.all(rows[0] == 1.0)
