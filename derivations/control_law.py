"""Sliding surfaces (Eqs. 15, 22) and the control laws of every variant (Eqs. 18, 25 and fixes).

A variant fixes the error frame, the sliding surface and the error dynamics the law is
solved against; the reaching law (sgn, tanh, double_power) is chosen independently.
"""
from dataclasses import dataclass
from functools import cache

import sympy as sp

from common.errors import UserError

from . import printed
from .error_dynamics import error_dynamics, tracking_error
from .reaching_law import check_reaching, reaching_vector
from .symbols import R_1, R_2, X_e, Y_e, c, omega_p, s_1, s_2, sigma, theta_d, theta_e, theta_p, v_p

VARIANTS = {
    "paper_noslip": "Eq. 18 as printed (no-slip model; c v_d theta_e where the algebra gives sin)",
    "paper": "Eq. 25 as printed (slip compensation as published)",
    "paper_fixed": "Eq. 25 re-solved from the paper's own Eq. 23 (the reference slips like the robot)",
    "exact": "robot slips (Eq. 11), reference does not (Eq. 13); surface shifted by atan(sigma)",
}


def check_variant(name):
    """Raise `UserError` unless ``name`` is a known law variant."""
    if name not in VARIANTS:
        raise UserError(f"unknown law variant {name!r}; choose one of {', '.join(VARIANTS)}")


@dataclass(frozen=True)
class ControlLaw:
    """One control law, in error coordinates (X_e, Y_e, theta_e) and v_d, omega_d, sigma, gains.

    Attributes
    ----------
    variant, reaching : str
        Names from `VARIANTS` and `derivations.reaching_law.REACHING_LAWS`.
    surface : sympy.Matrix
        (s_1, s_2) in error coordinates.
    dynamics : sympy.Matrix
        The error dynamics (in v_p, omega_p) the law was designed for.
    v, omega : sympy.Expr
        The explicit law (v_p no longer contains omega_p).
    omega_denominator : sympy.Expr
        The expression omega divides by; the law is singular where it vanishes.
    frame_slip : sympy.Expr
        The sigma of the error transform (0 means Eq. 12, sigma means Eq. 20).
    """

    variant: str
    reaching: str
    surface: sp.Matrix
    dynamics: sp.Matrix
    v: sp.Expr
    omega: sp.Expr
    omega_denominator: sp.Expr
    frame_slip: sp.Expr


def sliding_surface(variant):
    """(s_1, s_2) of a variant: Eqs. 15/22, or for ``exact`` shifted by atan(sigma)."""
    check_variant(variant)
    shift = sp.atan(sigma) if variant == "exact" else 0  # removes the slip offset (manifold.py)
    return sp.Matrix([X_e, theta_e + c * Y_e + shift])


def design_dynamics(variant):
    """The error dynamics a variant is solved against."""
    check_variant(variant)
    if variant == "paper_noslip":
        return error_dynamics(0, 0, 0)  # Eq. 14 (checked to hold)
    if variant in ("paper", "paper_fixed"):
        return printed.eq21()  # the paper's own slip model, whatever it assumes
    return error_dynamics(sigma, 0, sigma)


def surface_rate(surface, dynamics):
    """s' = (ds/de) e' for a surface whose coefficients are constant in time."""
    return surface.jacobian(sp.Matrix([X_e, Y_e, theta_e])) * dynamics


def solve_opaque(surface, dynamics):
    """Solve s'(v_p, omega_p) = (R_1, R_2) for (v_p, omega_p), the reaching values kept opaque.

    Returns v, omega and omega's denominator. Opaque R_i also keep simplification away from
    |s|^alpha sgn(s), which it would turn into s |s^(alpha-1)|: complex for s < 0 numerically.
    """
    s_dot = surface_rate(surface, dynamics)
    A, b = sp.linear_eq_to_matrix([s_dot[0] - R_1, s_dot[1] - R_2], [v_p, omega_p])
    if A[1, 0] != 0:
        raise AssertionError("s_2' depends on v_p; the triangular solve below does not apply")
    omega = sp.simplify(b[1] / A[1, 1])
    v = sp.simplify((b[0] - A[0, 1] * omega) / A[0, 0])
    return v, omega, sp.factor(-A[1, 1])


def reaching_values(reaching, surface):
    """Substitution {R_1, R_2} -> the named reaching law evaluated on the surface."""
    R = reaching_vector(reaching, s_1, s_2).subs({s_1: surface[0], s_2: surface[1]}, simultaneous=True)
    return {R_1: R[0], R_2: R[1]}


@cache
def opaque_law(variant):
    """(v, omega, omega_denominator) of a variant with the reaching values R_1, R_2 opaque (solved once per
    process: every reaching law, the proofs and the report substitute into the same solution)."""
    check_variant(variant)
    surface = sliding_surface(variant)
    if variant not in ("paper_noslip", "paper"):
        return solve_opaque(surface, design_dynamics(variant))
    v, omega = printed.eq18(None) if variant == "paper_noslip" else printed.eq25(None)
    v = v.subs(omega_p, omega)
    return v, omega, sp.factor(sp.fraction(sp.together(omega))[1])


@cache
def control_law(variant="exact", reaching="tanh"):
    """Build the `ControlLaw` of a variant with a reaching law.

    Examples
    --------
    >>> law = control_law("exact", "sgn")
    >>> law.omega_denominator
    X_e*c + 1
    """
    check_variant(variant)
    check_reaching(reaching)
    surface = sliding_surface(variant)
    v, omega, denominator = opaque_law(variant)
    on_surface = reaching_values(reaching, surface)
    v, omega = v.subs(on_surface), omega.subs(on_surface)
    dynamics = design_dynamics(variant)
    frame_slip = 0 if variant == "paper_noslip" else sigma
    return ControlLaw(variant, reaching, surface, dynamics, v, omega, denominator, frame_slip)


def wrapped_heading_error():
    """theta_d - theta_p wrapped to (-pi, pi] (atan2 is pi at the cut, never -pi)."""
    return sp.atan2(sp.sin(theta_d - theta_p), sp.cos(theta_d - theta_p))


def in_pose_coordinates(expr, frame_slip):
    """``expr`` with X_e, Y_e, theta_e replaced by pose and reference (Eq. 20, or 12 at slip 0).

    sin and cos of theta_e take theta_d - theta_p directly (periodic, no wrap needed); only a
    bare theta_e gets the wrapped atan2 form, so the law computes one atan2, not three.
    """
    e = tracking_error(frame_slip)
    dtheta = theta_d - theta_p
    expr = sp.sympify(expr).subs({sp.sin(theta_e): sp.sin(dtheta), sp.cos(theta_e): sp.cos(dtheta)})
    return expr.subs({X_e: e[0], Y_e: e[1], theta_e: wrapped_heading_error()}, simultaneous=True)
