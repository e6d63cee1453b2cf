"""The checks of `derivations.slope_model` for the derivation report: the paper's special case, the
plane-to-gravity mapping, the heading model of `derivations.slip_model` on a plane, linearity in the
coefficients, the yaw share, the plant's track fixed point and the one-period discretisation."""
from dataclasses import dataclass
from functools import cache

import sympy as sp

from .kinematics import global_velocity_slip, wheel_to_body
from .slip_estimator import T, closed_form_displacement, t, theta_0
from .slip_model import lateral_slip as heading_lateral_slip
from .slip_model import plant_rates, sigma_0, v_0
from .slope_model import (
    LATERAL,
    LONGITUDINAL,
    TRACK,
    a_g,
    a_s,
    body_to_global,
    creep_factor,
    evaluate,
    g_y,
    heading_coefficients,
    i_0,
    lateral_regressor,
    lateral_slip,
    lateral_velocity,
    longitudinal_regressor,
    longitudinal_slip,
    period_displacement,
    phi_s,
    plane_gravity,
    plant_rates_inputs,
    plant_rates_plane,
    psi_s,
    track_gain,
    track_gain_from_wheels,
    track_regressor,
    yaw_share,
)
from .symbols import omega_L, omega_p, omega_R, theta_p, v_p


@dataclass(frozen=True)
class ModelCheck:
    """One property of the model with its SymPy residual (zero when it holds)."""

    key: str
    title: str
    residual: object
    holds: bool
    note: str = ""


def _check(key, title, exprs, note=""):
    res = sp.Matrix([sp.simplify(sp.expand_trig(sp.sympify(e))) for e in exprs])
    return ModelCheck(key, title, res, all(e == 0 for e in res), note)


def check_paper_special_case():
    """sigma_0 alone, chi = 1 and a constant i: Eq. 8 (i_L = i_R = i) then Eq. 11, and sigma = sigma_0."""
    special = (sigma_0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, i_0, 0)
    gx, gy = sp.symbols("g_x g_y", real=True)
    model = plant_rates_inputs(theta_p, omega_L, omega_R, gx, gy, special)
    v, w = wheel_to_body(omega_L, omega_R, i_0, i_0)
    paper = global_velocity_slip(theta_p, v, w, sigma_0)
    s, i, chi_out, xe = evaluate(gx, gy, v_p, omega_p, special)
    return _check("special_case", "sigma_0 alone, chi = 1, constant i give Eqs. 8 and 11 (sigma = sigma_0, "
                  "chi = 1, i_L = i_R = i_0, x_eff = 0)", [a - b for a, b in zip(model, paper)]
                  + [s - sigma_0, chi_out - 1, i - i_0, xe])


def check_plane_gravity():
    """Gravity (sin phi cos psi, sin phi sin psi, -cos phi) of the tilted plane, in the body frame."""
    world = sp.Matrix([sp.sin(phi_s) * sp.cos(psi_s), sp.sin(phi_s) * sp.sin(psi_s), -sp.cos(phi_s)])
    axes = sp.Matrix([[sp.cos(theta_p), sp.sin(theta_p), 0], [-sp.sin(theta_p), sp.cos(theta_p), 0], [0, 0, 1]])
    body = axes * world  # rows: the body x, y, z axes in the world frame
    g = plane_gravity()
    res = [body[j] - g[j] for j in range(3)] + [sum(e ** 2 for e in g) - 1]
    res += [sp.Matrix(plane_gravity(0)) - sp.Matrix([0, 0, -1])]
    res += [plane_gravity(phi_s, theta_p - sp.pi / 2)[1] + sp.sin(phi_s),  # downhill to the right: g_y < 0
            plane_gravity(phi_s, theta_p)[0] - sp.sin(phi_s)]  # nose downhill: g_x > 0
    flat = [e for r in res for e in (r if isinstance(r, sp.MatrixBase) else [r])]
    return _check("plane_gravity", "g = R_z(theta)^T (sin phi cos psi, sin phi sin psi, -cos phi) = (sin phi "
                  "cos(theta - psi), sin phi sin(psi - theta), -cos phi), unit; level (0, 0, -1); downhill to the "
                  "right g_y = -sin phi; nose downhill g_x = sin phi", flat,
                  "the physics plant's gravity (verify/physics/model.py gravity_vector) in the chassis frame")


def check_heading_model():
    """On a plane, the heading model with `heading_coefficients` is this model's g_y terms (plants equal)."""
    chi_h = sp.Symbol("chi", positive=True)
    coeffs = (sigma_0, a_s, a_g, 0, 0, 0, 0, 1 / chi_h, 0, 0, 0, i_0, 0)
    new = plant_rates_plane(coefficients=coeffs)
    s0, sc, ss, uc, us = heading_coefficients(coefficients=coeffs)
    old = plant_rates(theta_p, omega_L, omega_R, s0, i_0, i_0, chi_h, (sc, ss, uc, us), v_0)
    v = sp.Symbol("v", positive=True)
    gx, gy, _ = plane_gravity()
    sig_new = lateral_slip(gx, gy, v, 0, coeffs[:7], v_0, None)
    sig_old = heading_lateral_slip(theta_p, v, (s0, sc, ss, uc, us), v_0)
    return _check("heading_model", "the heading model sigma_0 + sigma_c cos + sigma_s sin + creep terms is the "
                  "g_y terms on a plane: (sigma_c, sigma_s) = a_s sin(phi) (-sin psi, cos psi), (u_c, u_s) = a_g "
                  "sin(phi) (-sin psi, cos psi)", [a - b for a, b in zip(new, old)] + [sig_new - sig_old],
                  "plants equal for every v; sigma equal for |v| >= v_f")


def check_linear_in_coefficients():
    """v_y, kappa and i are linear in their blocks: Jacobian = regressor, Hessian = 0."""
    res = []
    for expr, phi, block in ((lateral_velocity(), lateral_regressor(), LATERAL), (track_gain(), track_regressor(),
                                                                                  TRACK),
                             (longitudinal_slip(), longitudinal_regressor(), LONGITUDINAL)):
        res += [sp.diff(expr, b) - f for b, f in zip(block, phi)]
        res += [sp.diff(expr, a, b) for a in block for b in block]
    return _check("linear", "v_y, kappa, i are linear in their coefficient blocks (Jacobian = regressor)", res)


def check_yaw_share():
    """v_y = -sigma_0 v + a_s g_y v + a_g g_y c(v) + x_eff omega, and sigma = -v_y / v at |v| >= v_f."""
    vy = lateral_velocity()
    res = [vy - (-sigma_0 * v_p + a_s * g_y * v_p + a_g * g_y * creep_factor() + yaw_share() * omega_p)]
    res.append(lateral_slip(floor=None) + vy / v_p)
    return _check("yaw_share", "v_y = -sigma_0 v + a_s g_y v + a_g g_y c(v) + x_eff omega; sigma = -v_y/v", res)


def check_track_fixed_point():
    """track_gain_from_wheels solves kappa = k_0 + k_y|g_y| + (k_w + k_yw|g_y|)|omega|, omega = (1-i) kappa d."""
    d, p, A = sp.Symbol("d", nonnegative=True), sp.Symbol("p", positive=True), sp.Symbol("A", positive=True)
    B = sp.Symbol("B", real=True)
    kappa = A / (1 - p * d * B)
    direct = track_gain_from_wheels(g_y, d, 1 - p, (A, 0, B, 0))
    return _check("track_fixed_point", "the plant's kappa solves its own |omega| dependence exactly",
                  [kappa - (A + B * p * d * kappa), direct - kappa],
                  "with A = k_0 + k_y|g_y|, B = k_w + k_yw|g_y|, p = 1 - i; valid while 1 - p|d|B > 0, kappa > 0")


def check_discretisation():
    """(v, v_y, omega) held over T: the exact displacement is the sinc form, and it is
    `derivations.slip_estimator.closed_form_displacement` with sigma = -v_y/v."""
    v, w, vy = sp.Symbol("v", positive=True), sp.Symbol("omega", real=True), sp.Symbol("v_y", real=True)
    rate = body_to_global(theta_0 + w * t, v, vy, w)
    exact = [sp.integrate(rate[j], (t, 0, T), conds="none") for j in range(3)]
    sinc = period_displacement(v, vy, w)
    paper = closed_form_displacement(v, w, -vy / v)
    res = [sp.expand_trig(sp.expand(a - b)) for a, b in zip(exact, sinc)] + [a - b for a, b in zip(sinc, paper)]
    th_m = theta_0 + w * T / 2
    rot = [sp.cos(th_m) * sinc[0] + sp.sin(th_m) * sinc[1], -sp.sin(th_m) * sinc[0] + sp.cos(th_m) * sinc[1]]
    S = sp.sin(w * T / 2) / (w * T / 2)
    res += [rot[0] - v * T * S, rot[1] - vy * T * S]
    return _check("discretisation", "one period with (v, v_y, omega) held: (dX, dY) = T S R(theta_m)(v, v_y), "
                  "S = sinc(omega T/2); equal to the paper-model form with sigma = -v_y/v; rotated by theta_m it "
                  "is T S (v, v_y)", res)


@cache
def check_all():
    """Every model check, in report order (a tuple, computed once per process)."""
    return (check_paper_special_case(), check_plane_gravity(), check_heading_model(), check_linear_in_coefficients(),
            check_yaw_share(), check_track_fixed_point(), check_discretisation())
