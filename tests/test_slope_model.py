"""The slip model with inputs (`derivations.slope_model`): special case, gravity mapping, heading model,
linearity, track fixed point, discretisation; numeric forms against the symbolic ones and the physics plant."""
import math

import numpy as np
import pytest
import sympy as sp

from derivations import slip_model as old
from derivations import slope_model as m
from derivations import slope_model_checks
from derivations.symbols import omega_p, v_p
from verify.physics.model import gravity_vector
from verify.sim.scenario import Ground

BOUNDS = (old.SIGMA_MAX, old.CHI_MIN, old.CHI_MAX, m.I_BOUND)
RNG = np.random.default_rng(17)


@pytest.fixture(scope="module")
def checks():
    return {c.key: c for c in slope_model_checks.check_all()}


@pytest.mark.parametrize("key", ["special_case", "plane_gravity", "heading_model", "linear", "yaw_share",
                                 "track_fixed_point", "discretisation"])
def test_every_model_check_holds(checks, key):
    assert checks[key].holds, (key, checks[key].residual)


def test_plane_gravity_is_the_physics_plants_gravity_in_the_chassis_frame():
    for slope, down in ((10.0, -90.0), (15.0, 30.0), (0.0, 0.0)):
        g = np.array(gravity_vector(Ground(slope, down, 0.8)))
        g /= np.linalg.norm(g)
        for theta in np.linspace(-3.0, 3.0, 7):
            body = np.array([[math.cos(theta), math.sin(theta), 0], [-math.sin(theta), math.cos(theta), 0], [0, 0, 1]])
            mapped = m.plane_gravity_numeric()(math.radians(slope), math.radians(down), theta)
            assert np.allclose(body @ g, np.array(mapped, dtype=float), atol=1e-15)


def test_gravity_signs_on_the_contour_line():
    # heading +X on a slope falling towards -Y: downhill to the right, the left side uphill
    gx, gy, gz = (float(x) for x in m.plane_gravity_numeric()(math.radians(10), -math.pi / 2, 0.0))
    assert gx == pytest.approx(0.0, abs=1e-16) and gy < 0 and gz < 0
    # the model then drifts downhill (to the right: sigma > 0 in the project's sign)
    coef = np.zeros(13)
    coef[2], coef[7] = 0.145, 0.5
    sigma = m.evaluate_numeric()(gx, gy, 1.0, 0.0, *coef, *BOUNDS, old.CREEP_V0, m.V_FLOOR)[0]
    assert float(sigma) == pytest.approx(0.145 * math.sin(math.radians(10)) / (1 + old.CREEP_V0 ** 2), rel=1e-12)


def test_lateral_velocity_is_the_regressor_times_the_coefficients():
    f = sp.lambdify((m.g_x, m.g_y, v_p, omega_p) + m.LATERAL, m.lateral_velocity(v0=old.CREEP_V0))
    phi = sp.lambdify((m.g_x, m.g_y, v_p, omega_p), m.lateral_regressor(v0=old.CREEP_V0))
    for _ in range(5):
        x = RNG.normal(size=4)
        a, b = RNG.normal(size=7), RNG.normal(size=7)
        assert f(*x, *a) == pytest.approx(np.dot(phi(*x), a), rel=1e-12)
        assert f(*x, *(a + 2 * b)) == pytest.approx(f(*x, *a) + 2 * f(*x, *b), rel=1e-12)


def test_special_case_plant_is_the_paper_plant():
    new = m.plant_rates_numeric()
    paper = old.plant_rates_numeric()
    coef = [0.04, 0, 0, 0, 0, 0, 0, 1.0, 0, 0, 0, 0.07, 0]
    for th, wl, wr, gx, gy in RNG.normal(size=(5, 5)) * [2, 3, 3, 0.2, 0.2]:
        a = new(th, wl, wr, gx, gy, 0.3, 1.0, *coef, old.CREEP_V0)
        b = paper(th, wl, wr, 0.04, 0.07, 0.07, 0.3, 1.0, 1.0, 0, 0, 0, 0, old.CREEP_V0)
        assert np.allclose(np.array(a, dtype=float), np.array(b, dtype=float), rtol=1e-12, atol=1e-14)


def test_heading_model_on_a_plane_equals_the_g_y_terms_at_speed():
    slope, down = math.radians(12.0), math.radians(40.0)
    s0, a_s, a_g = 0.01, 0.08, 0.15
    heading = [float(e) for e in m.heading_coefficients(slope, down, (s0, a_s, a_g) + (0,) * 10)]
    coef = np.array([s0, a_s, a_g, 0, 0, 0, 0, 0.5, 0, 0, 0, 0, 0])
    for theta in np.linspace(-3, 3, 9):
        for v in (0.2, 0.7, 1.5, -0.9):
            gx, gy, _ = m.plane_gravity_numeric()(slope, down, theta)
            new = m.evaluate_numeric()(gx, gy, v, 0.0, *coef, *BOUNDS, old.CREEP_V0, m.V_FLOOR)[0]
            assert float(new) == pytest.approx(old.lateral_slip_numeric()(theta, v, *heading, old.CREEP_V0),
                                               abs=1e-14)


def test_sigma_is_finite_and_bounded_at_standstill_and_turning_on_the_spot():
    coef = np.array([0.0, 0.0, 0.145, -0.087, -0.897, 2.48, -0.142, 0.56, -0.44, -0.11, -0.31, 0.0, -0.15])
    f = m.evaluate_numeric()
    for v, w in ((0.0, 0.0), (0.0, 0.8), (-0.05, -0.8), (1e-9, 0.3)):
        sigma, i, chi, xe = (float(x) for x in f(0.17, -0.17, v, w, *coef, *BOUNDS, old.CREEP_V0, m.V_FLOOR))
        assert abs(sigma) <= old.SIGMA_MAX and old.CHI_MIN <= chi <= old.CHI_MAX and abs(i) <= m.I_BOUND
        assert math.isfinite(xe)
    assert float(f(0.0, -0.17, 0.0, 0.0, *coef, *BOUNDS, old.CREEP_V0, m.V_FLOOR)[0]) == 0.0  # no creep at rest


def test_plant_track_solves_its_own_turn_rate():
    coef = np.array([0, 0, 0, 0, 0, 0, 0, 0.56, -0.44, -0.11, -0.31, 0.01, -0.15])
    R, b, gx, gy = 0.3, 1.0, 0.1, -0.15
    for wl, wr in ((3.0, 3.6), (4.0, 1.0), (-2.0, 2.0)):
        _, _, omega = m.plant_rates_numeric()(0.3, wl, wr, gx, gy, R, b, *coef, old.CREEP_V0)
        i = coef[11] + coef[12] * gx
        d = R * (wr - wl) / b
        kappa = coef[7] + coef[8] * abs(gy) + (coef[9] + coef[10] * abs(gy)) * abs(omega)
        assert float(omega) == pytest.approx((1 - i) * kappa * d, rel=1e-12)
