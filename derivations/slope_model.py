"""The slip model with inputs: a skid-steer's lateral slip, effective track and longitudinal slip as
functions of the IMU's body-frame gravity, the speed and the turn rate, with constant coefficients.

This is the toolkit's one slip model; `derivations.slope_estimator` estimates its
coefficients online, `derivations.slope_excitation` says which paths excite which of them.

Inputs, per period
------------------
* ``g_x, g_y``: body-frame components of the unit gravity vector from the IMU (x forward, y left,
  z up). Level ground is (0, 0, -1); ``g_y < 0`` when the left side is uphill, ``g_x > 0`` when the
  nose points downhill. On a plane of slope phi falling towards azimuth psi, at heading theta
  (`plane_gravity`, checked by `derivations.slope_model_checks.check_plane_gravity`)::

      g = (sin(phi) cos(theta - psi), sin(phi) sin(psi - theta), -cos(phi))

* ``v`` [m/s], ``omega`` [rad/s]: the body speed and turn rate. For the law the reference's
  (v_d, omega_d); for a fit, the speeds predicted from the applied wheels.

The model (body y to the LEFT here, as the IMU; v_y is the pose point's lateral velocity)::

    v_y   = -sigma_0 v + a_s g_y v + a_g g_y c(v) + x_eff omega,     c(v) = v^2 / (v^2 + v_0^2)
    x_eff = a_c v + a_x g_x + a_w g_y omega + a_cc v |omega|                    [m, yaw share]
    kappa = 1/chi = k_0 + k_y |g_y| + k_w |omega| + k_yw |g_y| |omega|           (track)
    i     = i_0 + i_x g_x                                            (longitudinal, both sides)

Wheels to body (Eq. 8 with i_L = i_R = i and the effective track chi b_w, as
`derivations.slip_model.wheel_to_body_eff`): ``v = s (1 - i)``, ``omega = (1 - i) kappa d`` with
``s = R_c (omega_L + omega_R)/2`` and ``d = R_c (omega_R - omega_L)/b_w``. The plant solves kappa's
own dependence on |omega| exactly (`track_gain_from_wheels`); the estimator, which must stay linear,
evaluates the track regressor at the reference's |omega_d|.

Outputs for the controller (`evaluate`): sigma in the project's sign (positive drifts RIGHT, the
body y of Eqs. 9-10 points right), with a speed floor v_f on the velocity terms::

    sigma = sigma_0 - a_s g_y - (a_g g_y c(v) + x_eff omega) / v_floored,   v_floored = sign(v) max(|v|, v_f)

(= -v_y / v for |v| >= v_f), i_left = i_right = i, chi = 1/kappa and x_eff.

Coefficients, units and physics
-------------------------------
* sigma_0 [-]: a constant slip angle (tan), the paper's sigma. Special case: sigma_0 alone,
  chi = 1, i constant is Eqs. 8-11 exactly (`derivations.slope_model_checks`).
* a_s [-]: cornering stiffness. A tyre's slip angle grows with the side force, so sigma gains
  -a_s g_y, the same at every speed. The physics plant's tyres do not show it (its soft contact
  creeps at a speed instead), so its calibrated prior holds a_s at 0; a real tyre needs it.
* a_g [m/s]: creep down the slope at a speed independent of v (soft soil, a physics engine's
  contact); c(v) stops it at standstill (static friction), v_0 = `derivations.slip_model.CREEP_V0`.
* a_c [s], a_x [m s/rad], a_w [m s^2/rad^2], a_cc [s^2/rad^2]: the ICR's shift ahead of the pose
  point in a turn, with the fore-aft load transfer (g_x) and in tight turns.
* k_0, k_y [-], k_w, k_yw [s/rad]: kappa = 1/chi, the inverse effective-track scale (side load
  transfer and turn rate widen the effective track).
* i_0, i_x [-]: longitudinal slip and its fore-aft gravity share.

The heading model of `derivations.slip_model` on a plane
--------------------------------------------------------
``sigma = sigma_0 + sigma_c cos(theta) + sigma_s sin(theta) + (u_c cos + u_s sin) v/(v^2 + v_0^2)`` is
this model's g_y terms on a known plane: with g_y = -sin(phi) sin(theta - psi),
``(sigma_c, sigma_s) = a_s sin(phi) (-sin psi, cos psi)`` and ``(u_c, u_s) = a_g sin(phi) (-sin psi,
cos psi)`` (`heading_coefficients`; `slope_model_checks.check_heading_model` proves the plants equal). The heading
model has no g_x or turn terms and needs the slope's azimuth; this one takes the IMU's gravity.

Bounds are `derivations.slip_model`'s: |sigma| <= SIGMA_MAX, CHI_MIN <= chi <= CHI_MAX; |i| <= 0.5.
"""
from functools import cache

import sympy as sp

from .slip_bounds import I_BOUND  # noqa: F401 (the default |i| bound of the model's output)
from .slip_estimator import T, theta_0
from .slip_model import sigma_0, slope_coefficients, v_0
from .symbols import R_c, b_w, omega_L, omega_p, omega_R, theta_p, v_p

g_x, g_y, g_z = sp.symbols("g_x g_y g_z", real=True)
v_f = sp.Symbol("v_f", positive=True)  # speed floor of sigma's velocity terms (m/s)
phi_s = sp.Symbol("phi_s", nonnegative=True)  # slope inclination (rad)
psi_s = sp.Symbol("psi_s", real=True)  # azimuth of the downhill direction (rad)
a_s, a_g, a_c, a_x, a_w, a_cc = sp.symbols("a_s a_g a_c a_x a_w a_cc", real=True)
k_0, k_y, k_w, k_yw = sp.symbols("k_0 k_y k_w k_yw", real=True)
i_0, i_x = sp.symbols("i_0 i_x", real=True)

LATERAL = (sigma_0, a_s, a_g, a_c, a_x, a_w, a_cc)
TRACK = (k_0, k_y, k_w, k_yw)
LONGITUDINAL = (i_0, i_x)
COEFFICIENTS = LATERAL + TRACK + LONGITUDINAL
COEFFICIENT_NAMES = tuple(str(c) for c in COEFFICIENTS)
"""``sigma_0, a_s, a_g, a_c, a_x, a_w, a_cc, k_0, k_y, k_w, k_yw, i_0, i_x``: files, structs, logs."""
BLOCKS = {"lateral": LATERAL, "track": TRACK, "longitudinal": LONGITUDINAL}

V_FLOOR = 0.2
"""Default speed floor v_f (m/s) of sigma's velocity terms."""


def creep_factor(v=v_p, v0=v_0):
    """c(v) = v^2 / (v^2 + v_0^2): 0 at standstill (quadratically), 1 at speed.

    Examples
    --------
    >>> creep_factor(sp.Integer(0))
    0
    """
    return v ** 2 / (v ** 2 + v0 ** 2)


def lateral_regressor(gx=g_x, gy=g_y, v=v_p, omega=omega_p, v0=v_0):
    """phi_lat with v_y = phi_lat . `LATERAL` (m/s per unit coefficient).

    Examples
    --------
    >>> lateral_regressor(0, 0, v_p, 0)[:2]
    [-v_p, 0]
    """
    return [-v, gy * v, gy * creep_factor(v, v0), v * omega, gx * omega, gy * omega ** 2, v * omega * sp.Abs(omega)]


def track_regressor(gy=g_y, omega=omega_p):
    """phi_trk with kappa = phi_trk . `TRACK`."""
    return [sp.Integer(1), sp.Abs(gy), sp.Abs(omega), sp.Abs(gy) * sp.Abs(omega)]


def longitudinal_regressor(gx=g_x):
    """phi_lon with i = phi_lon . `LONGITUDINAL`."""
    return [sp.Integer(1), gx]


def dot(phi, coefficients):
    """sum phi_j beta_j (no simplification)."""
    return sp.Add(*(f * b for f, b in zip(phi, coefficients)))


def lateral_velocity(gx=g_x, gy=g_y, v=v_p, omega=omega_p, coefficients=LATERAL, v0=v_0):
    """v_y (m/s, body y to the left)."""
    return dot(lateral_regressor(gx, gy, v, omega, v0), coefficients)


def yaw_share(gx=g_x, gy=g_y, v=v_p, omega=omega_p, coefficients=LATERAL):
    """x_eff (m): the part of v_y proportional to omega, v_y = ... + x_eff omega."""
    _, _, _, ac, ax, aw, acc = coefficients
    return ac * v + ax * gx + aw * gy * omega + acc * v * sp.Abs(omega)


def track_gain(gy=g_y, omega=omega_p, coefficients=TRACK):
    """kappa = 1/chi at the turn rate ``omega``."""
    return dot(track_regressor(gy, omega), coefficients)


def longitudinal_slip(gx=g_x, coefficients=LONGITUDINAL):
    """i (both sides)."""
    return dot(longitudinal_regressor(gx), coefficients)


def floored_inverse(v=v_p, floor=v_f):
    """1 / (sign(v) max(|v|, floor)): 1/v at speed, +-1/floor below (sign(0) = +)."""
    return sp.Piecewise((1 / sp.Max(v, floor), v >= 0), (1 / sp.Min(v, -floor), True))


def lateral_slip(gx=g_x, gy=g_y, v=v_p, omega=omega_p, coefficients=LATERAL, v0=v_0, floor=v_f):
    """sigma (project sign, positive drifts right); ``floor=None``: -v_y/v without the floor.

    Examples
    --------
    >>> lateral_slip(coefficients=(sigma_0, 0, 0, 0, 0, 0, 0))
    sigma_0
    """
    s0, asl, ag = coefficients[:3]
    rest = ag * gy * creep_factor(v, v0) + yaw_share(gx, gy, v, omega, coefficients) * omega
    return s0 - asl * gy - rest * (1 / v if floor is None else floored_inverse(v, floor))


def clamp(x, low, high):
    """min(max(x, low), high)."""
    return sp.Min(sp.Max(x, low), high)


def evaluate(gx=g_x, gy=g_y, v=v_p, omega=omega_p, coefficients=COEFFICIENTS, bounds=None, v0=v_0, floor=v_f):
    """(sigma, i, chi, x_eff) for the law; ``bounds = (sigma_max, chi_min, chi_max, i_max)`` clamps them."""
    lat, trk, lon = coefficients[:7], coefficients[7:11], coefficients[11:]
    s = lateral_slip(gx, gy, v, omega, lat, v0, floor)
    kappa, i = track_gain(gy, omega, trk), longitudinal_slip(gx, lon)
    if bounds is not None:
        smax, cmin, cmax, imax = bounds
        s, kappa, i = clamp(s, -smax, smax), clamp(kappa, 1 / cmax, 1 / cmin), clamp(i, -imax, imax)
    return s, i, 1 / kappa, yaw_share(gx, gy, v, omega, lat)


def plane_gravity(slope=phi_s, downhill=psi_s, heading=theta_p):
    """(g_x, g_y, g_z): unit gravity in the body frame on a plane (slope, downhill azimuth), heading."""
    return (sp.sin(slope) * sp.cos(heading - downhill), sp.sin(slope) * sp.sin(downhill - heading), -sp.cos(slope))


def track_gain_from_wheels(gy=g_y, d=None, slip=i_0, coefficients=TRACK):
    """kappa solving kappa = track_gain(g_y, |omega|) with omega = (1 - i) kappa d (the plant's track).

    Valid while 1 - (1 - i)|d| (k_w + k_yw |g_y|) > 0 and kappa > 0 (`check_track_fixed_point`).
    """
    d = sp.Symbol("d", real=True) if d is None else d
    k0, ky, kw, kyw = coefficients
    return (k0 + ky * sp.Abs(gy)) / (1 - (1 - slip) * sp.Abs(d) * (kw + kyw * sp.Abs(gy)))


def body_motion(gx=g_x, gy=g_y, w_L=omega_L, w_R=omega_R, coefficients=COEFFICIENTS, v0=v_0):
    """(v, v_y, omega) of the body from the wheel speeds (Eq. 8 with the model's i and chi)."""
    lat, trk, lon = coefficients[:7], coefficients[7:11], coefficients[11:]
    i = longitudinal_slip(gx, lon)
    d = R_c * (w_R - w_L) / b_w
    v = R_c * (w_L + w_R) / 2 * (1 - i)
    omega = (1 - i) * track_gain_from_wheels(gy, d, i, trk) * d
    return v, lateral_velocity(gx, gy, v, omega, lat, v0), omega


def body_to_global(theta, v, vy, omega):
    """(X', Y', theta') of a body velocity (v forward, v_y left, omega)."""
    return (v * sp.cos(theta) - vy * sp.sin(theta), v * sp.sin(theta) + vy * sp.cos(theta), omega)


def plant_rates_inputs(theta=theta_p, w_L=omega_L, w_R=omega_R, gx=g_x, gy=g_y, coefficients=COEFFICIENTS, v0=v_0):
    """(X', Y', theta') of the robot under the model, gravity given in the body frame."""
    return body_to_global(theta, *body_motion(gx, gy, w_L, w_R, coefficients, v0))


def plant_rates_plane(theta=theta_p, w_L=omega_L, w_R=omega_R, slope=phi_s, downhill=psi_s,
                      coefficients=COEFFICIENTS, v0=v_0):
    """(X', Y', theta') on a plane: the kinematic plant of ``[ground] slope_deg, downhill_deg``."""
    gx, gy, _ = plane_gravity(slope, downhill, theta)
    return plant_rates_inputs(theta, w_L, w_R, gx, gy, coefficients, v0)


def heading_coefficients(slope=phi_s, downhill=psi_s, coefficients=COEFFICIENTS):
    """(sigma_0, sigma_c, sigma_s, u_c, u_s) of `derivations.slip_model` equal to this model on a plane.

    Exact when a_c = a_x = a_w = a_cc = 0, k_y = k_w = k_yw = 0 and i_x = 0 (the heading model has
    no turn, g_x or track-load terms).
    """
    s0, asl, ag = coefficients[:3]
    sc, ss, uc, us = slope_coefficients(downhill, asl * sp.sin(slope), ag * sp.sin(slope))
    return s0, sc, ss, uc, us


def period_displacement(v=v_p, vy=None, omega=omega_p):
    """(dX, dY, dtheta) over one period T with (v, v_y, omega) held, from heading theta_0 (sinc form)."""
    vy = sp.Symbol("v_y", real=True) if vy is None else vy
    dth = omega * T
    th_m = theta_0 + dth / 2
    S = sp.sin(dth / 2) / (dth / 2)
    return (T * S * (v * sp.cos(th_m) - vy * sp.sin(th_m)), T * S * (v * sp.sin(th_m) + vy * sp.cos(th_m)), dth)


# ---------------------------------------------------------------------------------------------
# Numeric forms (lambdified once)

BOUND_SYMBOLS = sp.symbols("sigma_max chi_min chi_max i_max", positive=True)
EVALUATE_ARGS = (g_x, g_y, v_p, omega_p) + COEFFICIENTS + BOUND_SYMBOLS + (v_0, v_f)
"""Argument order of `evaluate_numeric`."""


@cache
def evaluate_numeric():
    """NumPy f(*EVALUATE_ARGS) -> (sigma, i, chi, x_eff), clamped (broadcasting).

    Examples
    --------
    >>> import numpy as np
    >>> from derivations.slip_model import CHI_MAX, CHI_MIN, CREEP_V0, SIGMA_MAX
    >>> coef = np.zeros(13); coef[7] = 0.5   # k_0 = 0.5: chi = 2, no slip
    >>> [float(x) for x in evaluate_numeric()(0.0, -0.17, 1.0, 0.2, *coef, SIGMA_MAX, CHI_MIN, CHI_MAX, 0.5,
    ...                                       CREEP_V0, V_FLOOR)]
    [0.0, 0.0, 2.0, 0.0]
    """
    from .numeric import _WherePrinter

    return sp.lambdify(EVALUATE_ARGS, evaluate(bounds=BOUND_SYMBOLS), "numpy", printer=_WherePrinter, cse=True)


PLANT_ARGS = (theta_p, omega_L, omega_R, g_x, g_y, R_c, b_w) + COEFFICIENTS + (v_0,)
"""Argument order of `plant_rates_numeric`."""


@cache
def plant_rates_numeric():
    """NumPy f(*PLANT_ARGS) -> (X', Y', theta') with gravity given in the body frame (broadcasting)."""
    from .numeric import _WherePrinter

    return sp.lambdify(PLANT_ARGS, plant_rates_inputs(), "numpy", printer=_WherePrinter, cse=True)


@cache
def plane_gravity_numeric():
    """NumPy f(slope, downhill, heading) -> (g_x, g_y, g_z), angles in rad.

    Examples
    --------
    >>> import math
    >>> [round(float(x), 4) for x in plane_gravity_numeric()(math.radians(10), -math.pi / 2, 0.0)]
    [0.0, -0.1736, -0.9848]
    """
    return sp.lambdify((phi_s, psi_s, theta_p), plane_gravity(), "numpy")
