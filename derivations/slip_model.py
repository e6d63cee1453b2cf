"""Slip model for skid-steered robots on slopes: lateral slip that depends on heading and speed,
signed longitudinal slip and an effective track width. The paper's Eqs. 6-11 are its special case.

This module is the one definition of the slip model; the simulator (`verify.sim.plant`), the
tuner's CasADi loop, the log identification and the online estimator lambdify these
expressions and never retype them.

The model
---------
Wheels (Eq. 6, signed slip)::

    V_j = R_c omega_j (1 - i_j),      j = L, R,     I_MIN <= i_j < I_MAX  (-0.5 <= i < 0.9)

A negative i is a wheel whose ground speed exceeds its rim speed: in a skid-steer turn the
inner side is dragged forward by the chassis (it "slips backwards" relative to its rim).

Body speeds (Eq. 8 with an effective track, Mandow et al., IROS 2007)::

    v = (V_R + V_L) / 2,    omega = (V_R - V_L) / (chi b_w),     b_eff = chi b_w

chi >= 1 is the ICR expansion factor: the instantaneous centres of rotation of the two treads lie
at -/+ chi b_w / 2, outside the wheels (chi = 1: a rolling differential drive). Derived below
from the tread ICR definitions, `check_icr_track`.

Lateral slip (Eq. 9, y' = sigma v, body y to the right of the heading as in Eq. 10)::

    sigma(t, theta, v) = sigma_0(t) + sigma_c cos(theta) + sigma_s sin(theta)
                         + (u_c cos(theta) + u_s sin(theta)) g(v),      g(v) = v / (v^2 + v_0^2)

It is linear in the coefficients beta = (sigma_0, sigma_c, sigma_s, u_c, u_s):
sigma = phi(theta, v)^T beta with the regressor `heading_regressor` (least squares, recursive
or batch, estimates beta directly). Units: sigma_0, sigma_c, sigma_s dimensionless; u_c, u_s and
v_0 in m/s; g in s/m.

Why this form (a side slope)
----------------------------
A slope of inclination beta_s whose downhill direction has azimuth psi (global frame, rad) pulls
the robot along the ground with m g sin(beta_s) toward psi. The share across the heading, to the
right (the body y-axis of Eq. 10, unit vector (sin theta, -cos theta)), is
m g sin(beta_s) sin(theta - psi). Two contact responses turn that force into a lateral velocity:

* a tyre with cornering stiffness: a slip angle proportional to the force, tan(alpha) =
  A sin(theta - psi), the same at every speed: the sigma_c, sigma_s terms, with
  sigma_s = A cos(psi), sigma_c = -A sin(psi) (`slope_coefficients`);
* creep (soft soil, or the soft contact of a physics engine): a lateral *velocity* v_c
  sin(theta - psi) proportional to the force, whatever the forward speed; so sigma = v_lat / v
  falls as 1 / v. A physics-engine run of a 300 kg skid-steer robot on 10 deg measured sigma =
  0.057, 0.028, 0.019 at 0.5, 1.0, 1.5 m/s: sigma v = 0.028, 0.028, 0.029 m/s, a constant creep
  velocity. The u_c, u_s terms, u_s = v_c cos(psi), u_c = -v_c sin(psi).

Limits (`limits`, checked in SymPy):

* |v| >> v_0: g(v) -> 1/v, the creep velocity sigma v -> u_c cos + u_s sin, independent of speed;
* v -> 0: g(v) -> 0 linearly and the creep velocity sigma v = u v^2/(v^2 + v_0^2) -> 0
  quadratically: a standing robot does not creep (static friction holds it; a rolling wheel
  renews its contact patch and creeps). sigma stays bounded, |g| <= 1/(2 v_0) at |v| = v_0;
* v < 0 (reversing): g is odd, so the creep velocity keeps its downhill direction; the
  speed-independent terms, as in the paper's Eq. 9, reverse with v.

v_0 is a fixed model constant (default `CREEP_V0` = 0.05 m/s; at 0.5 m/s it lowers g by 1 %),
not a fitted coefficient.

Special case: chi = 1 and beta = (sigma, 0, 0, 0, 0) is the paper's Eq. 8 + Eq. 11 exactly
(`check_paper_special_case`).

Bounds (physical, shared by every tool): |sigma| <= SIGMA_MAX = tan 30 deg, I_MIN <= i < I_MAX,
CHI_MIN <= chi <= CHI_MAX.

How the tools use it
--------------------
* Scenario files (`verify.sim.scenario`): ``[slip] sigma`` is the time profile sigma_0(t) as
  before; ``slip.heading = { sigma_cos, sigma_sin, creep_cos, creep_sin, creep_v0 }`` (or the
  physical form ``slip.slope = { downhill_deg, sigma_amplitude, creep_speed, creep_v0 }``) adds
  the heading and speed terms; ``vehicle.icr_expansion`` is the true chi, ``estimate.icr_expansion``
  the controller's belief (default 1: the geometric track).
* Plant (truth): sigma at every RK4 stage from the stage heading and the body speed the wheels
  produce under the true i and chi.
* Controller belief in the "known" estimate modes: sigma evaluated at the *measured* heading and
  the reference speed v_d at t_k (what a controller knows before it computes its command), then
  scaled/biased as the mode says; its wheel-speed inverse (`body_to_wheel_eff`) uses the believed
  i_L, i_R and chi.

Public API
----------
Symbols: ``chi``, ``psi_down``, ``v_0`` and `COEFFICIENTS` (sigma_0, sigma_c, sigma_s, u_c, u_s),
`COEFFICIENT_NAMES` (the scenario-file and log-fit names).
Expressions: `speed_weight`, `heading_regressor`, `lateral_slip`, `wheel_to_body_eff`,
`body_to_wheel_eff`, `plant_rates`, `slope_coefficients`.
Numeric (NumPy, lambdified once): `lateral_slip_numeric`, `heading_regressor_numeric`,
`plant_rates_numeric` (argument order `PLANT_ARGS`).
Checks for the report: `check_all` (list of `SlipModelCheck`), `report_entries`, `report_lines`.
Bounds: `SIGMA_MAX`, `I_MIN`, `I_MAX`, `CHI_MIN`, `CHI_MAX`; default v_0: `CREEP_V0`.
"""
from dataclasses import dataclass
from functools import cache

import sympy as sp

from .kinematics import global_velocity_slip, wheel_to_body
from .slip_bounds import CHI_MAX, CHI_MIN, I_MAX, I_MIN, SIGMA_MAX
from .symbols import R_c, b_w, i_L, i_R, omega_L, omega_p, omega_R, sigma, theta_p, v_p

# Model symbols (beside the paper's in `derivations.symbols`).
chi = sp.Symbol("chi", positive=True)  # ICR expansion factor, b_eff = chi b_w
psi_down = sp.Symbol("psi", real=True)  # azimuth of the downhill direction (rad)
A_slope = sp.Symbol("A_sigma", nonnegative=True)  # tyre slip-ratio amplitude across the slope
v_creep = sp.Symbol("v_c", nonnegative=True)  # creep velocity across the slope (m/s)
v_0 = sp.Symbol("v_0", positive=True)  # creep regularisation speed (m/s)
sigma_0, sigma_c, sigma_s = sp.symbols("sigma_0 sigma_c sigma_s", real=True)
u_c, u_s = sp.symbols("u_c u_s", real=True)

COEFFICIENTS = (sigma_0, sigma_c, sigma_s, u_c, u_s)
COEFFICIENT_NAMES = ("sigma0", "sigma_cos", "sigma_sin", "creep_cos", "creep_sin")
"""Scenario-file / identification names of `COEFFICIENTS`, same order."""

CREEP_V0 = 0.05
"""Default creep regularisation speed v_0 (m/s)."""


def speed_weight(v=v_p, v0=v_0):
    """g(v) = v / (v^2 + v_0^2) (s/m): the creep share of sigma per unit creep velocity.

    Examples
    --------
    >>> speed_weight(sp.Integer(1), sp.Integer(0))
    1
    """
    return v / (v ** 2 + v0 ** 2)


def heading_regressor(theta=theta_p, v=v_p, v0=v_0):
    """phi(theta, v) with sigma = phi^T beta, beta = `COEFFICIENTS`.

    Examples
    --------
    >>> heading_regressor(sp.Integer(0), v_p, v_0)[0:2]
    [1, 1]
    """
    g = speed_weight(v, v0)
    return [sp.Integer(1), sp.cos(theta), sp.sin(theta), sp.cos(theta) * g, sp.sin(theta) * g]


def lateral_slip(theta=theta_p, v=v_p, coefficients=COEFFICIENTS, v0=v_0):
    """sigma(theta, v) of the model (dimensionless); sigma_0 may itself be a time profile.

    Examples
    --------
    >>> lateral_slip(theta_p, v_p, (sp.Symbol('s'), 0, 0, 0, 0))
    s
    """
    return sum((f * b for f, b in zip(heading_regressor(theta, v, v0), coefficients)), sp.Integer(0))


def slope_coefficients(psi=psi_down, amplitude=A_slope, creep=v_creep):
    """(sigma_c, sigma_s, u_c, u_s) of a side slope with downhill azimuth ``psi``.

    ``amplitude`` is the tyre slip-ratio amplitude A (sigma swings A sin(theta - psi)) and
    ``creep`` the creep velocity v_c (m/s) across the slope.

    Examples
    --------
    >>> slope_coefficients(sp.pi / 2, 1, 0)
    (-1, 0, 0, 0)
    """
    return (-amplitude * sp.sin(psi), amplitude * sp.cos(psi), -creep * sp.sin(psi), creep * sp.cos(psi))


def wheel_to_body_eff(w_L=omega_L, w_R=omega_R, slip_L=i_L, slip_R=i_R, expansion=chi):
    """(v, omega) from wheel speeds with signed slip and effective track chi b_w (Eq. 8 generalised).

    Examples
    --------
    >>> wheel_to_body_eff(expansion=1) == wheel_to_body()
    True
    """
    return wheel_to_body(w_L, w_R, slip_L, slip_R, track_factor=expansion)


def body_to_wheel_eff(v=v_p, omega=omega_p, slip_L=i_L, slip_R=i_R, expansion=chi):
    """Wheel speeds (omega_L, omega_R) giving (v, omega) under the believed slip and chi."""
    wl, wr = sp.symbols("w_l w_r", real=True)
    v_expr, w_expr = wheel_to_body_eff(wl, wr, slip_L, slip_R, expansion)
    sol = sp.solve([sp.Eq(v_expr, v), sp.Eq(w_expr, omega)], [wl, wr], dict=True)[0]
    return sp.simplify(sol[wl]), sp.simplify(sol[wr])


PLANT_ARGS = (theta_p, omega_L, omega_R, sigma, i_L, i_R, R_c, b_w, chi) + COEFFICIENTS[1:] + (v_0,)
"""Argument order of `plant_rates_numeric` (sigma is the time part sigma_0(t))."""


def plant_rates(theta=theta_p, w_L=omega_L, w_R=omega_R, sigma_t=sigma, slip_L=i_L, slip_R=i_R,
                expansion=chi, coefficients=COEFFICIENTS[1:], v0=v_0):
    """(X', Y', theta') of the slipping robot: wheels -> body (b_eff) -> sigma(theta, v) -> Eq. 11.

    Returns
    -------
    tuple of sympy.Expr
        Global rates; ``sigma_t`` is the time-profile part sigma_0(t).
    """
    v, w = wheel_to_body_eff(w_L, w_R, slip_L, slip_R, expansion)
    s = lateral_slip(theta, v, (sigma_t, *coefficients), v0)
    return tuple(global_velocity_slip(theta, v, w, s))


@cache
def lateral_slip_numeric():
    """NumPy f(theta, v, sigma_0, sigma_c, sigma_s, u_c, u_s, v_0) -> sigma (broadcasting)."""
    return sp.lambdify((theta_p, v_p) + COEFFICIENTS + (v_0,), lateral_slip(), "numpy")


@cache
def heading_regressor_numeric():
    """NumPy f(theta, v, v_0) -> phi, shape (5, ...) broadcast over the inputs (sigma = phi . beta)."""
    import numpy as np

    f = sp.lambdify((theta_p, v_p, v_0), heading_regressor(), "numpy")

    def phi(theta, v, v0=CREEP_V0):
        return np.stack(np.broadcast_arrays(*(np.asarray(r, dtype=float) for r in f(theta, v, v0))))

    return phi


@cache
def plant_rates_numeric():
    """NumPy f(*PLANT_ARGS) -> (X', Y', theta') (broadcasting)."""
    return sp.lambdify(PLANT_ARGS, plant_rates(), "numpy", cse=True)


# ---------------------------------------------------------------------------------------------
# Checks (for the derivation report)

@dataclass(frozen=True)
class SlipModelCheck:
    """One property of the slip model with its SymPy residual (zero when it holds)."""

    key: str
    title: str
    expression: object
    residual: object
    holds: bool
    note: str = ""


def _zero(expr):
    """(simplified residual, is it zero); matrices element-wise."""
    if isinstance(expr, sp.MatrixBase):
        expr = expr.applyfunc(lambda e: sp.simplify(sp.expand_trig(e)))
        return expr, all(e == 0 for e in expr)
    expr = sp.simplify(sp.expand_trig(sp.sympify(expr)))
    return expr, expr == 0


def check_paper_special_case():
    """chi = 1, beta = (sigma, 0, 0, 0, 0) gives the paper's Eq. 8 followed by Eq. 11."""
    v, w = wheel_to_body()
    paper = global_velocity_slip(theta_p, v, w, sigma)
    model = plant_rates(expansion=1, coefficients=(0, 0, 0, 0))
    res, ok = _zero(sp.Matrix(model) - paper)
    return SlipModelCheck("special_case", "chi = 1 and constant sigma give Eqs. 8 and 11", sp.Matrix(model),
                          res, ok)


def check_icr_track():
    """Mandow's tread ICRs at y = +/- chi b_w / 2 (left/right) give omega = (V_R - V_L)/(chi b_w)."""
    VL, VR, v, w = sp.symbols("V_L V_R v omega", real=True)
    # ICR of a tread: the point of the body frame (y to the left here) where the tread's ground
    # velocity matches the body motion: y_ICR = (v - V_tread) / omega.
    sol = sp.solve([sp.Eq((v - VL), w * chi * b_w / 2), sp.Eq((v - VR), -w * chi * b_w / 2)], [v, w], dict=True)[0]
    ref = wheel_to_body_eff(VL / R_c, VR / R_c, 0, 0)
    res = sp.simplify(sp.Matrix([sol[v], sol[w]]) - sp.Matrix(ref))
    return SlipModelCheck("icr_track", "tread ICRs at -/+ chi b_w/2 give the effective track chi b_w",
                          sp.Matrix([sol[v], sol[w]]), res, all(e == 0 for e in res),
                          "y_ICR,L = (v - V_L)/omega = chi b_w/2, y_ICR,R = (v - V_R)/omega = -chi b_w/2")


def check_slope_mapping():
    """sigma_c cos + sigma_s sin (and the creep pair) equal A sin(theta - psi) (v_c sin(theta - psi))."""
    sc, ss, uc, us = slope_coefficients()
    v = sp.Symbol("v", positive=True)
    model = lateral_slip(theta_p, v, (0, sc, ss, uc, us), v_0)
    physical = A_slope * sp.sin(theta_p - psi_down) + v_creep * sp.sin(theta_p - psi_down) * speed_weight(v, v_0)
    res, ok = _zero(model - physical)
    return SlipModelCheck("slope_mapping", "side slope: sigma = A sin(theta - psi) + v_c sin(theta - psi) g(v)",
                          physical, res, ok)


def check_linear_in_coefficients():
    """sigma = phi^T beta exactly: the Jacobian in beta is phi and does not depend on beta."""
    s = lateral_slip()
    jac = [sp.diff(s, b) for b in COEFFICIENTS]
    res = sp.simplify(sp.Matrix(jac) - sp.Matrix(heading_regressor()))
    second = sp.Matrix([[sp.diff(s, a, b) for b in COEFFICIENTS] for a in COEFFICIENTS])
    ok = all(e == 0 for e in res) and all(e == 0 for e in second)
    return SlipModelCheck("linear", "sigma is linear in (sigma_0, sigma_c, sigma_s, u_c, u_s)", sp.Matrix(jac), res, ok)


def limits():
    """Limits of the creep share, as a dict of name -> (SymPy value, expected, holds)."""
    v = sp.Symbol("v", real=True)
    g = speed_weight(v, v_0)
    vel = g * v  # creep velocity per unit u
    vmax = sp.solve(sp.diff(g, v), v)
    vmax = [r for r in vmax if r.is_positive]
    out = {
        "g(v) as v -> 0": (sp.limit(g, v, 0), sp.Integer(0)),
        "creep velocity g v as v -> 0": (sp.limit(vel, v, 0), sp.Integer(0)),
        "d(g v)/dv at v = 0 (quadratic onset)": (sp.diff(vel, v).subs(v, 0), sp.Integer(0)),
        "creep velocity g v as v -> oo": (sp.limit(vel, v, sp.oo), sp.Integer(1)),
        "v g(v) - 1 as v -> oo (sigma -> u / v)": (sp.limit(v * g - 1, v, sp.oo), sp.Integer(0)),
        "argmax g for v > 0": (vmax[0] if vmax else sp.nan, v_0),
        "max g": (g.subs(v, vmax[0]) if vmax else sp.nan, 1 / (2 * v_0)),
        "g(-v) + g(v) (odd: creep keeps its direction reversing)": (sp.simplify(g.subs(v, -v) + g), sp.Integer(0)),
    }
    return {k: (val, exp, sp.simplify(val - exp) == 0) for k, (val, exp) in out.items()}


def check_limits():
    lim = limits()
    res = sp.Matrix([sp.simplify(val - exp) for val, exp, _ in lim.values()])
    return SlipModelCheck("limits", "creep share: bounded sigma, no creep at standstill, 1/v at speed",
                          sp.Matrix([val for val, _, _ in lim.values()]), res, all(ok for *_, ok in lim.values()),
                          "; ".join(f"{k} = {sp.sstr(val)}" for k, (val, _, _) in lim.items()))


def check_all():
    """Every slip-model check, in report order."""
    return [check_paper_special_case(), check_icr_track(), check_slope_mapping(), check_linear_in_coefficients(),
            check_limits()]


def report_entries(checks=None):
    """The checks as the ``slip_model`` entry of checks.json (strings and booleans)."""
    checks = check_all() if checks is None else checks
    return {c.key: {"title": c.title, "holds": c.holds, "expression": sp.sstr(c.expression),
                    "residual": sp.sstr(c.residual), "note": c.note} for c in checks} | {
        "model": {"sigma": sp.sstr(lateral_slip()), "omega": sp.sstr(wheel_to_body_eff()[1]),
                  "bounds": {"sigma_max": SIGMA_MAX, "i": [I_MIN, I_MAX], "chi": [CHI_MIN, CHI_MAX]},
                  "creep_v0_default": CREEP_V0}}


def report_lines(checks=None):
    """The report.md section on the slip model (Markdown lines)."""
    checks = check_all() if checks is None else checks
    L = ["## Slip model beyond the paper (`derivations/slip_model.py`)\n",
         "Signed longitudinal slip, an effective track $\\chi b_w$ (ICR expansion, Mandow et al., IROS 2007) "
         "and a lateral slip that depends on heading and speed, as a side slope makes it:\n",
         f"$$\n\\omega = {sp.latex(wheel_to_body_eff()[1])}, \\qquad \\sigma = {sp.latex(lateral_slip())}\n$$\n",
         "Units: $\\sigma_0, \\sigma_c, \\sigma_s$ dimensionless; $u_c, u_s, v_0$ in m/s. A slope with downhill "
         "azimuth $\\psi$ gives $\\sigma_c\\cos\\theta + \\sigma_s\\sin\\theta = A\\sin(\\theta - \\psi)$ (tyre slip "
         "angle, speed-independent) and a creep velocity $v_c\\sin(\\theta - \\psi)$ (soft contact; "
         "$\\sigma$ falls as $1/v$). Bounds: "
         f"$|\\sigma| \\le \\tan 30° = {SIGMA_MAX:.4f}$, ${I_MIN:g} \\le i < {I_MAX:g}$, "
         f"${CHI_MIN:g} \\le \\chi \\le {CHI_MAX:g}$.\n",
         "| check | holds | residual |", "|---|---|---|"]
    for c in checks:
        L.append(f"| {c.title} | {'yes' if c.holds else '**no**'} | ${sp.latex(c.residual)}$ |")
    L.append("")
    lim = next(c for c in checks if c.key == "limits")
    L.append(f"Limits of the creep share $g(v) = v/(v^2 + v_0^2)$: {lim.note}.\n")
    return L
