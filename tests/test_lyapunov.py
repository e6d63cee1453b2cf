"""Lyapunov proofs, and independent closed-loop checks of what they conclude."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from common.errors import UserError
from derivations.gains import DEFAULT_GAINS
from derivations.lyapunov import prove, reaching_term_negative
from derivations.numeric import control, control_function


@pytest.mark.parametrize("reaching", ["sgn", "tanh", "double_power"])
def test_exact_and_paper_fixed_are_proved(reaching):
    assert prove("exact", reaching).status == "proved"
    assert prove("exact", reaching, "slipping_robot").status == "proved"
    assert prove("paper_fixed", reaching).status == "proved"


@pytest.mark.parametrize("variant", ["paper", "paper_noslip"])
def test_printed_laws_fail_with_a_counterexample(variant):
    result = prove(variant, "tanh")
    assert result.status == "failed"
    assert result.counterexample["V_dot"] > 0


def test_reaching_terms_are_sign_definite():
    assert all(reaching_term_negative(r) for r in ("sgn", "tanh", "double_power"))


def _plant(state, v, w, slip):
    """Eq. 11, typed here independently of derivations/."""
    x, y, th = state
    return np.array([v * (np.cos(th) + slip * np.sin(th)), v * (np.sin(th) - slip * np.cos(th)), w])


def _surface(pose, ref, slip, gains, shift):
    a = np.cos(pose[2]) + slip * np.sin(pose[2])
    b = np.sin(pose[2]) - slip * np.cos(pose[2])
    dx, dy = ref[0] - pose[0], ref[1] - pose[1]
    xe, ye = a * dx + b * dy, -b * dx + a * dy
    th = np.arctan2(np.sin(ref[2] - pose[2]), np.cos(ref[2] - pose[2]))
    return np.array([xe, th + gains.c * ye + shift])


def test_counterexample_really_increases_V():
    """At the paper_noslip counterexample, one short step of the true plant increases V_s."""
    ce = prove("paper_noslip", "tanh").counterexample
    g = DEFAULT_GAINS
    # a pose/reference pair with that error: robot at origin heading 0, so (X_e, Y_e) = (dX, dY)
    pose = np.zeros(3)
    ref = np.array([ce["X_e"], ce["Y_e"], ce["theta_e"], ce["v_d"], ce["omega_d"]])
    v, w, _ = control(pose, ref, 0.0, g, "paper_noslip", "tanh")
    dt = 1e-6
    pose2 = pose + dt * _plant(pose, float(v), float(w), 0.0)
    th_d = ref[2] + dt * ref[4]
    ref2 = np.array([ref[0] + dt * ref[3] * np.cos(ref[2]), ref[1] + dt * ref[3] * np.sin(ref[2]), th_d])
    V = lambda p, r: 0.5 * np.sum(_surface(p, r, 0.0, g, 0.0) ** 2)
    assert (V(pose2, ref2) - V(pose, ref[:3])) / dt > 0.5 * ce["V_dot"]


def test_paper_surface_under_slip_settles_at_the_predicted_offset():
    """A law that keeps s' = R(s) on the paper's surface, on a slipping robot, settles at
    distance atan(sigma) / (c sqrt(1 + sigma^2)) from a straight reference."""
    import sympy as sp

    from derivations.control_law import reaching_values, sliding_surface, solve_opaque
    from derivations.error_dynamics import error_dynamics
    from derivations.symbols import GAINS, X_e, Y_e, omega_d, sigma, theta_e, v_d

    surface = sliding_surface("paper_fixed")
    v, w, _ = solve_opaque(surface, error_dynamics(sigma, 0, sigma))
    R = reaching_values("tanh", surface)
    law = sp.lambdify((X_e, Y_e, theta_e, v_d, omega_d, sigma) + GAINS, [v.subs(R), w.subs(R)], "numpy")
    g, slip = DEFAULT_GAINS, np.tan(np.radians(5))

    def rhs(t, z):
        pose = z
        ref = np.array([t, 0.0, 0.0])  # straight line along +X at 1 m/s (Eq. 13)
        a = np.cos(pose[2]) + slip * np.sin(pose[2])
        b = np.sin(pose[2]) - slip * np.cos(pose[2])
        dx, dy = ref[0] - pose[0], ref[1] - pose[1]
        vv, ww = law(a * dx + b * dy, -b * dx + a * dy, ref[2] - pose[2], 1.0, 0.0, slip, *g.as_tuple())
        return _plant(pose, vv, ww, slip)

    sol = solve_ivp(rhs, (0, 40), [0.0, 0.3, 0.0], rtol=1e-10, atol=1e-12)
    predicted = np.arctan(slip) / (g.c * np.sqrt(1 + slip ** 2))
    # 1 %: the printed reaching law approaches s = 0 only asymptotically (see the report)
    assert abs(abs(sol.y[1, -1]) - predicted) < 0.01 * predicted, (sol.y[1, -1], predicted)
    assert predicted > 0.02  # a visible offset at 5 degrees: 2 cm-scale


def test_numeric_law_rejects_gains_outside_the_constraints():
    with pytest.raises(UserError, match="gains.alpha: must be > 1, got 0.9"):
        control(np.zeros(3), np.ones(5), 0.0, {**DEFAULT_GAINS.as_dict(), "alpha": 0.9})
    with pytest.raises(UserError, match="gains.xi2: missing"):
        control(np.zeros(3), np.ones(5), 0.0, {"xi1": 1.0})
    assert control_function("exact", "tanh") is control_function("exact", "tanh")
