"""Independent numeric cross-check: derived error dynamics vs finite differences of simulated poses.

The robot and reference motions and the error transform are typed here by hand from the
paper (Eqs. 11, 13, 20), on purpose: they must not come from derivations/.
"""
import numpy as np
import pytest
import sympy as sp

from derivations.error_dynamics import error_dynamics
from derivations.symbols import X_e, Y_e, omega_d, omega_p, sigma, theta_e, v_d, v_p


def arc(x0, y0, th0, v, w, slip, t):
    """Closed-form pose under Eq. 11 for constant v, w (w != 0)."""
    th = th0 + w * t
    x = x0 + v / w * ((np.sin(th) - np.sin(th0)) - slip * (np.cos(th) - np.cos(th0)))
    y = y0 + v / w * (-(np.cos(th) - np.cos(th0)) - slip * (np.sin(th) - np.sin(th0)))
    return x, y, th


def error(t, robot, reference, frame_slip):
    xp, yp, thp = arc(*robot, t)
    xd, yd, thd = arc(*reference, t)
    a = np.cos(thp) + frame_slip * np.sin(thp)
    b = np.sin(thp) - frame_slip * np.cos(thp)
    dx, dy = xd - xp, yd - yp
    return np.array([a * dx + b * dy, -b * dx + a * dy, thd - thp])


@pytest.mark.parametrize("case", ["no_slip", "true_slip", "slipping_reference"])
def test_error_dynamics_match_finite_differences(case):
    rng = np.random.default_rng(12)
    f = {"no_slip": (0, 0, 0), "true_slip": (sigma, 0, sigma), "slipping_reference": (sigma, sigma, sigma)}[case]
    rhs = sp.lambdify((X_e, Y_e, theta_e, v_p, omega_p, v_d, omega_d, sigma), list(error_dynamics(*f)), "numpy")
    h = 1e-3
    worst = 0.0
    for _ in range(200):
        sig = rng.uniform(-0.3, 0.3)
        v, w, vd, wd = rng.uniform(0.2, 2), rng.uniform(0.1, 1.5), rng.uniform(0.2, 2), rng.uniform(0.1, 1.5)
        robot = (*rng.uniform(-2, 2, 2), rng.uniform(-np.pi, np.pi), v, w, 0.0 if case == "no_slip" else sig)
        reference = (*rng.uniform(-2, 2, 2), rng.uniform(-np.pi, np.pi), vd, wd,
                     sig if case == "slipping_reference" else 0.0)
        frame = 0.0 if case == "no_slip" else sig
        t0 = rng.uniform(0, 3)
        e = lambda t: error(t, robot, reference, frame)
        fd = (e(t0 - 2 * h) - 8 * e(t0 - h) + 8 * e(t0 + h) - e(t0 + 2 * h)) / (12 * h)  # 5-point stencil
        derived = np.array(rhs(*e(t0), v, w, vd, wd, sig), dtype=float)
        worst = max(worst, float(np.max(np.abs(derived - fd))))
    assert worst < 1e-8, worst
