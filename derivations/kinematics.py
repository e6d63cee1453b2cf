"""Kinematic models of the skid-steered robot, without slip (Eqs. 1-5) and with slip (Eqs. 6-11).

Each function returns SymPy expressions built from `derivations.symbols`; the printed forms
of the same equations live in `derivations.printed` and are compared in `equation_checks`.
"""
import sympy as sp

from .symbols import R_c, b_w, i_L, i_R, omega_L, omega_p, omega_R, sigma, theta_p, v_p


def wheel_to_body(w_L=omega_L, w_R=omega_R, slip_L=i_L, slip_R=i_R, track_factor=1):
    """Body speed (v_p, omega_p) from wheel angular speeds with longitudinal slip (Eqs. 6, 8).

    With ``slip_L = slip_R = 0`` this is the non-slip map of Eqs. 1-2. ``track_factor`` is the
    ICR expansion factor chi of a skid-steer vehicle: omega uses the effective track chi b_w
    (`derivations.slip_model`); the default 1 is the paper's Eq. 8.
    """
    V_L = R_c * w_L - slip_L * R_c * w_L  # Eq. 6
    V_R = R_c * w_R - slip_R * R_c * w_R
    return (V_R + V_L) / 2, (V_R - V_L) / (track_factor * b_w)  # Eq. 2 applied to the slipping axle speeds


def body_to_wheel(v=v_p, omega=omega_p, slip_L=i_L, slip_R=i_R):
    """Wheel angular speeds (omega_L, omega_R) that produce (v, omega): Eq. 8 solved."""
    wl, wr = sp.symbols("w_l w_r", real=True)
    v_expr, w_expr = wheel_to_body(wl, wr, slip_L, slip_R)
    sol = sp.solve([sp.Eq(v_expr, v), sp.Eq(w_expr, omega)], [wl, wr], dict=True)[0]
    return sp.simplify(sol[wl]), sp.simplify(sol[wr])


def nonholonomic_constraint(theta=theta_p):
    """Row A(q) of the no-side-slip constraint A(q) q' = 0 (Eqs. 3-4)."""
    return sp.Matrix([[-sp.sin(theta), sp.cos(theta), 0]])


def global_velocity_noslip(theta=theta_p, v=v_p, omega=omega_p):
    """(X', Y', theta') of the rolling robot: q' = S(q) [v, omega] with A S = 0 (Eq. 5)."""
    S = sp.Matrix([[sp.cos(theta), 0], [sp.sin(theta), 0], [0, 1]])
    return S * sp.Matrix([v, omega])


def body_velocity_slip(v=v_p, omega=omega_p, slip=sigma):
    """(x', y', theta') in the body frame under lateral slip y' = sigma x' (Eq. 9)."""
    return sp.Matrix([v, slip * v, omega])


def body_to_global_printed(theta=theta_p):
    """The body-to-global matrix as printed in Eq. 10 (determinant -1: a reflection).

    It is a rotation only if the body y-axis points to the *right* of the heading, so with
    Eq. 9 a positive sigma is a drift to the right (clockwise of the heading).
    """
    return sp.Matrix([[sp.cos(theta), sp.sin(theta), 0], [sp.sin(theta), -sp.cos(theta), 0], [0, 0, 1]])


def global_velocity_slip(theta=theta_p, v=v_p, omega=omega_p, slip=sigma):
    """(X', Y', theta') of the slipping robot, Eq. 10 applied to Eq. 9 (gives Eq. 11)."""
    return sp.expand(body_to_global_printed(theta) * body_velocity_slip(v, omega, slip))
