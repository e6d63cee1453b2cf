"""Every printed equation beside what follows from the paper's own premises, with a status.

Status is ``holds`` (residual zero), ``conditional`` (zero only under an extra assumption,
stated and itself checked), or ``fails`` (residual printed - derived, simplified).
"""
from dataclasses import dataclass, field
from functools import cache

import sympy as sp

from . import printed
from .control_law import sliding_surface, solve_opaque, surface_rate
from .error_dynamics import error_dynamics, error_transform
from .kinematics import (
    body_to_global_printed,
    global_velocity_noslip,
    global_velocity_slip,
    nonholonomic_constraint,
    wheel_to_body,
)
from .reaching_law import reaching_vector
from .symbols import R_1, alpha_slip, s_1, s_2, sigma, theta_p, v_p


@dataclass(frozen=True)
class EquationCheck:
    """One printed equation against its derivation."""

    key: str
    title: str
    premises: str
    printed: object
    derived: object
    status: str
    residual: object
    condition: str = ""
    note: str = ""
    extra: dict = field(default_factory=dict)


def simplify_residual(expr):
    """Simplify printed - derived until zero is recognisable (rational, then trig)."""
    if isinstance(expr, sp.MatrixBase):
        return expr.applyfunc(simplify_residual)
    expr = sp.cancel(sp.together(sp.expand(expr)))
    if expr == 0:
        return sp.Integer(0)
    return sp.factor(sp.simplify(sp.expand_trig(expr)))


def is_zero(expr):
    return all(e == 0 for e in expr) if isinstance(expr, sp.MatrixBase) else expr == 0


def _compare(key, title, premises, printed_expr, derived_expr, if_not_zero="fails", **kw):
    residual = simplify_residual(sp.sympify(printed_expr).doit() - sp.sympify(derived_expr))
    status = "holds" if is_zero(residual) else if_not_zero
    return EquationCheck(key, title, premises, printed_expr, derived_expr, status, residual, **kw)


def _velocity_row(surface, dynamics):
    """v_p solved from s_1' = R_1 with omega_p kept symbolic, as the printed v rows are written."""
    return sp.solve(sp.Eq(surface_rate(surface, dynamics)[0], R_1), v_p)[0]


def check_kinematics():
    """Eqs. 5, 8, 10, 11."""
    checks = []
    A = nonholonomic_constraint()
    q_dot = global_velocity_noslip()
    checks.append(_compare("eq5", "Eq. 5: kinematics without slip (printed: A(q) times Eq. 5)",
                           "Eqs. 3-4 (q' in the null space of A)",
                           sp.MatMul(A, q_dot, evaluate=False), sp.zeros(1, 1),
                           note="A(q) S(q) = 0 and S has rank 2, so Eq. 5 spans the admissible velocities."))
    checks.append(_compare("eq8", "Eq. 8: body speed from slipping wheels", "Eqs. 2, 6",
                           sp.Matrix(printed.eq8()), sp.Matrix(wheel_to_body())))
    M = body_to_global_printed()
    rotation = sp.Matrix([[sp.cos(theta_p), -sp.sin(theta_p), 0], [sp.sin(theta_p), sp.cos(theta_p), 0],
                          [0, 0, 1]])
    det = sp.simplify(M.det())
    checks.append(_compare(
        "eq10", "Eq. 10: body-to-global transform", "a rotation by theta_p (body y-axis to the left)",
        M, rotation, if_not_zero="conditional",
        condition=("det = -1: a reflection. It is a frame change only if the body y-axis points to the "
                   "right of the heading; with Eq. 9 a positive sigma is then a drift to the right "
                   "(clockwise of the heading). The toolkit keeps this convention."),
        extra={"determinant": det}))
    checks.append(_compare("eq11", "Eq. 11: kinematics with slip", "Eqs. 9, 10",
                           printed.eq11(), global_velocity_slip()))
    return checks


def check_error_dynamics():
    """Eqs. 14, 16, 20, 21, 23."""
    checks = []
    eq14_derived = error_dynamics(0, 0, 0)
    checks.append(_compare("eq14", "Eq. 14: error dynamics without slip", "Eqs. 5, 12, 13",
                           printed.eq14(), eq14_derived))
    checks.append(_compare("eq16", "Eq. 16: sliding-surface rate without slip", "Eqs. 14, 15",
                           printed.eq16(), surface_rate(sliding_surface("paper_fixed"), eq14_derived)))
    M = error_transform()
    rot = sp.Matrix([[sp.cos(theta_p - alpha_slip), sp.sin(theta_p - alpha_slip), 0],
                     [-sp.sin(theta_p - alpha_slip), sp.cos(theta_p - alpha_slip), 0], [0, 0, 0]])
    scaled = (rot / sp.cos(alpha_slip)).subs(alpha_slip, sp.atan(sigma))
    scaled[2, 2] = 1
    checks.append(_compare(
        "eq20", "Eq. 20: tracking error with slip", "definition",
        M, sp.simplify(sp.expand_trig(scaled)),
        note=("The matrix is sqrt(1 + sigma^2) times the rotation into the frame of the actual "
              "velocity direction theta_p - atan(sigma): errors are measured along the slipping "
              "robot's motion and scaled by sqrt(1 + sigma^2).")))
    true_slip = error_dynamics(sigma, 0, sigma)
    slipping_reference = error_dynamics(sigma, sigma, sigma)
    condition = ("holds only if the reference moves with the slip model of Eq. 11 and the same sigma "
                 "(X_d' = v_d (cos theta_d + sigma sin theta_d), Y_d' = v_d (sin theta_d - sigma cos theta_d)); "
                 "Eq. 13 says the reference obeys the no-slip model, under which the residual is not zero.")
    cond_ok = is_zero(simplify_residual(printed.eq21() - slipping_reference))
    checks.append(_compare("eq21", "Eq. 21: error dynamics with slip", "Eqs. 11, 13, 20",
                           printed.eq21(), true_slip, if_not_zero="conditional", condition=condition,
                           extra={"condition_verified": cond_ok, "derived_under_condition": slipping_reference}))
    surface = sliding_surface("paper_fixed")
    from_eq21 = simplify_residual(printed.eq23() - surface_rate(surface, printed.eq21()))
    checks.append(_compare("eq23", "Eq. 23: sliding-surface rate with slip", "Eqs. 11, 13, 20, 22",
                           printed.eq23(), surface_rate(surface, true_slip), if_not_zero="conditional",
                           condition="the condition of Eq. 21 (it follows from Eq. 21 exactly)",
                           extra={"condition_verified": is_zero(from_eq21)}))
    return checks


def check_control_laws():
    """Eqs. 18 and 25, row by row, against the laws solved from Eqs. 16-17 and 23-24."""
    checks = []
    surface = sliding_surface("paper_fixed")
    v18, w18 = printed.eq18(None)
    no_slip = error_dynamics(0, 0, 0)
    checks.append(_compare("eq18_v", "Eq. 18, v_p row", "Eqs. 16, 17",
                           v18, _velocity_row(surface, no_slip)))
    w18_derived = solve_opaque(surface, no_slip)[1]
    checks.append(_compare(
        "eq18_omega", "Eq. 18, omega_p row", "Eqs. 16, 17", w18, w18_derived,
        note=("The printed c v_d theta_e should be c v_d sin(theta_e): the two agree only to first "
              "order in theta_e (the residual is O(theta_e^3)), so V_s' = s^T R(s) does not follow.")))
    v25, w25 = printed.eq25(None)
    checks.append(_compare("eq25_v", "Eq. 25, v_p row", "Eqs. 23, 24",
                           v25, _velocity_row(surface, printed.eq21()),
                           note="Inherits the condition of Eq. 21 through Eq. 23."))
    checks.append(_compare(
        "eq25_omega", "Eq. 25, omega_p row", "Eqs. 23, 24", w25,
        solve_opaque(surface, printed.eq21())[1],
        note=("Solving the second row of Eq. 23 for omega_p gives the factor c on the sin term and "
              "the denominator 1 + c X_e; the printed row has neither.")))
    return checks


def check_lyapunov_claim():
    """The printed V_s' (after Eqs. 18 and 25) against s_1 R_1 + s_2 R_2 for the sgn law."""
    R = reaching_vector("sgn", s_1, s_2)
    derived = s_1 * R[0] + s_2 * R[1]
    claim = printed.lyapunov_derivative()
    # |s|, sgn(s) are piecewise: compare on each sign of each s_i (p_i > 0).
    p1, p2 = sp.symbols("p_1 p_2", positive=True)
    cases = [{s_1: a * p1, s_2: b * p2} for a in (1, -1) for b in (1, -1)]
    residuals = [simplify_residual((claim - derived).subs(case)) for case in cases]
    residual = sp.Integer(0) if all(r == 0 for r in residuals) else sp.Matrix(residuals)
    status = "holds" if residual == 0 else "fails"
    return [EquationCheck("vdot_17", "V_s' after Eqs. 18, 25", "V_s = (s_1^2 + s_2^2)/2, s' = Eq. 17/24",
                          claim, derived, status, residual,
                          note="Holds when s' equals the reaching law; whether the printed laws achieve "
                               "that is decided in the Lyapunov section.")]


@cache
def check_all():
    """All equation checks, in the paper's order (a tuple, computed once per process)."""
    return tuple(check_kinematics() + check_error_dynamics() + check_control_laws() + check_lyapunov_claim())
