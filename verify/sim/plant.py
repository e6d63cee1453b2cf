"""The slipping skid-steered robot: wheel commands, saturation and the RK4 plant (Eqs. 8, 11).

Every formula is lambdified from `derivations.kinematics` (one source of truth); this module
only adds the timing contract that the C closed-loop example reproduces exactly:

* wheel speeds from (v, omega) by Eq. 8 solved, with the controller's *estimated* i_L, i_R;
* saturation: if either wheel's surface speed R_c |omega_wheel| exceeds the limit, both wheel
  speeds are scaled by the same factor (the curvature v/omega is kept);
* a non-finite command (singular law or i = 1) becomes a zero command and is counted;
* over each controller period the wheel speeds are held (ZOH) and the pose is integrated by
  classical RK4 with ``substeps`` equal substeps; the right-hand side is Eq. 8 with the *true*
  i_L, i_R, then Eq. 11 with the *true* sigma, slip evaluated at the RK4 stage times.

The slip model of `derivations.slip_model` generalises both steps: omega uses the effective
track chi b_w (``icr_expansion``: the vehicle's true chi in the plant, the controller's belief in
`wheel_commands`), i may be negative, and sigma may add heading and speed terms (``true_slip.heading``,
evaluated at each RK4 stage's heading and body speed). With chi = 1 and no heading terms every
function here computes exactly what it did before.
"""
from dataclasses import dataclass

import numpy as np
import sympy as sp

from derivations.kinematics import global_velocity_slip
from derivations.slip_model import body_to_wheel_eff, chi, wheel_to_body_eff
from derivations.symbols import R_c, b_w, i_L, i_R, omega_L, omega_R, omega_p, sigma, theta_p, v_p


@dataclass(frozen=True)
class Vehicle:
    """Geometry and actuator limit (defaults documented in the README and common brief).

    Attributes
    ----------
    wheel_radius : float
        R_c in m (0.3).
    track_width : float
        b_w in m (1.0).
    wheel_speed_limit : float
        Largest wheel surface speed R_c |omega_wheel| in m/s, per side (2.5; ``inf``: none).
    icr_expansion : float
        True ICR expansion factor chi: the plant turns with the effective track chi b_w
        (1.0: a rolling differential drive; skid-steer about 2).
    """

    wheel_radius: float = 0.3
    track_width: float = 1.0
    wheel_speed_limit: float = 2.5
    icr_expansion: float = 1.0


DEFAULT_VEHICLE = Vehicle()

_wheel_to_body = sp.lambdify((omega_L, omega_R, i_L, i_R, R_c, b_w, chi), wheel_to_body_eff(), "numpy")
_body_to_wheel = sp.lambdify((v_p, omega_p, i_L, i_R, R_c, b_w, chi), body_to_wheel_eff(), "numpy")
_global_velocity = sp.lambdify((theta_p, v_p, omega_p, sigma), tuple(global_velocity_slip()), "numpy")


def wheel_commands(v, omega, i_L_est, i_R_est, wheel_radius, track_width, icr_expansion=1.0):
    """Wheel angular speeds (omega_L, omega_R) giving (v, omega) under the estimated slip and chi."""
    with np.errstate(divide="ignore", invalid="ignore"):
        wl, wr = _body_to_wheel(v, omega, i_L_est, i_R_est, wheel_radius, track_width, icr_expansion)
    return np.asarray(wl, dtype=float), np.asarray(wr, dtype=float)


def saturate(w_left, w_right, wheel_radius, limit):
    """Scale both wheel speeds by one factor so neither surface speed exceeds ``limit``.

    Returns
    -------
    w_left, w_right : ndarray
    saturated : ndarray of bool
        Where the scaling was active.
    """
    peak = wheel_radius * np.maximum(np.abs(w_left), np.abs(w_right))
    saturated = peak > limit
    with np.errstate(divide="ignore", invalid="ignore"):
        factor = np.where(saturated, limit / peak, 1.0)
    return w_left * factor, w_right * factor, saturated


def body_speed(w_left, w_right, slip_left, slip_right, wheel_radius, track_width, icr_expansion=1.0):
    """(v_p, omega_p) actually produced by the wheels under the true longitudinal slip (Eq. 8, b_eff)."""
    return _wheel_to_body(w_left, w_right, slip_left, slip_right, wheel_radius, track_width, icr_expansion)


def pose_rate(theta, w_left, w_right, slip, wheel_radius, track_width, icr_expansion=1.0, heading=None):
    """(X', Y', theta') of the robot: Eq. 8 then Eq. 11. ``slip`` = (sigma, i_L, i_R), true values.

    ``heading(theta, v)``, if given, is the heading/speed share of sigma added to ``slip[0]``.
    """
    s, il, ir = slip
    v, w = _wheel_to_body(w_left, w_right, il, ir, wheel_radius, track_width, icr_expansion)
    if heading is not None:
        s = s + heading(theta, v)
    return _global_velocity(theta, v, w, s)


def integrate_period(pose, w_left, w_right, t0, period, substeps, true_slip, wheel_radius, track_width,
                     icr_expansion=1.0):
    """Advance ``pose`` = (X, Y, theta) arrays over one controller period with ZOH wheel speeds.

    Parameters
    ----------
    pose : tuple of ndarray
        (X, Y, theta), each of shape (N,).
    w_left, w_right : ndarray
        Held wheel angular speeds (rad/s).
    t0, period : float
        Period start and length (s).
    substeps : int
        Equal RK4 substeps per period.
    true_slip : callable
        ``true_slip(t) -> (sigma, i_L, i_R)`` arrays (or scalars) at time t; if it has a true
        attribute ``constant``, it is evaluated once per period. An attribute ``heading``
        (callable ``(theta, v) -> sigma share``, or None) adds the heading and speed terms of
        sigma, evaluated at each RK4 stage.
    wheel_radius, track_width : float or ndarray
    icr_expansion : float or ndarray
        True chi (effective track chi b_w).

    Returns
    -------
    tuple of ndarray
        The pose at t0 + period.
    """
    x, y, th = pose
    h = period / substeps
    constant = getattr(true_slip, "constant", False)
    heading = getattr(true_slip, "heading", None)
    if constant:  # Eq. 8 does not depend on the pose: one evaluation serves every stage
        s = true_slip(t0)
        body = (s[0], *body_speed(w_left, w_right, s[1], s[2], wheel_radius, track_width, icr_expansion))
    for j in range(substeps):
        t = t0 + j * h
        if constant:
            b0 = b_half = b1 = body
        else:
            b0, b_half, b1 = (_stage_speed(true_slip(tt), w_left, w_right, wheel_radius, track_width,
                                           icr_expansion) for tt in (t, t + h / 2, t + h))
        k1 = _stage_rate(th, b0, heading)
        k2 = _stage_rate(th + h / 2 * k1[2], b_half, heading)
        k3 = _stage_rate(th + h / 2 * k2[2], b_half, heading)
        k4 = _stage_rate(th + h * k3[2], b1, heading)
        # The rates depend on theta only, so X and Y never enter the stages.
        x = x + h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        y = y + h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        th = th + h / 6 * (k1[2] + 2 * k2[2] + 2 * k3[2] + k4[2])
    return x, y, th


def _stage_speed(slip, w_left, w_right, wheel_radius, track_width, icr_expansion=1.0):
    """(sigma, v_p, omega_p) at one RK4 stage time."""
    return (slip[0], *body_speed(w_left, w_right, slip[1], slip[2], wheel_radius, track_width, icr_expansion))


def _stage_rate(theta, body, heading):
    """Eq. 11 at a stage: body = (sigma_0, v, omega); heading terms of sigma at the stage heading."""
    s = body[0] if heading is None else body[0] + heading(theta, body[1])
    return _global_velocity(theta, body[1], body[2], s)
