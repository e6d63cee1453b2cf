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
`wheel_commands`), i may be negative, and sigma may add heading and speed terms (``heading``,
evaluated at each RK4 stage's heading and body speed). With chi = 1 and no heading terms every
function here computes exactly what it did before.
"""
import math
from typing import Literal

import numpy as np
import sympy as sp
from pydantic import Field

from common.schema import Limit, Number, Record
from derivations.kinematics import global_velocity_slip
from derivations.numeric import command_limit_function as _limit
from derivations.slip_model import CHI_MAX, CHI_MIN, body_to_wheel_eff, chi, wheel_to_body_eff
from derivations.symbols import R_c, b_w, i_L, i_R, omega_L, omega_p, omega_R, sigma, theta_p, v_p

DRIVES = ("skid_steer", "differential")
_POSITIVE = {"gt": 0}


class Vehicle(Record):
    """Geometry, actuator limits and (physics plant only) mass properties of the robot."""

    wheel_radius: Number = Field(0.3, **_POSITIVE, description="R_c (m)")
    track_width: Number = Field(1.0, **_POSITIVE, description="b_w, the geometric track (m)")
    wheel_speed_limit: Limit = Field(2.5, **_POSITIVE, description="largest wheel surface speed R_c "
                                     "|omega_wheel| per side (m/s; inf: none); both sides are scaled by the "
                                     "same factor above it (the curvature is kept)")
    mass: Number = Field(300.0, **_POSITIVE, description="total mass (kg); physics plant only")
    com_height: Number = Field(0.72, **_POSITIVE, description="height of the centre of mass above the ground (m); "
                               "physics plant only")
    wheelbase: Number = Field(1.0, **_POSITIVE, description="distance between the front and rear axles (m); "
                              "physics plant only (differential drive: from the drive axle back to the caster)")
    drive: Literal[DRIVES] = Field("skid_steer", description='"skid_steer" (four driven wheels, the paper\'s '
                                   'robot) or "differential" (two driven wheels and a caster); physics plant only')
    traction_accel: Limit = Field(math.inf, **_POSITIVE, description="largest rate of change of each side's "
                                  "ground speed (m/s^2; inf: none, the paper's kinematic model): the ground under "
                                  "each side follows the wheels' surface speed R_c omega (1 - i) only this fast, "
                                  "the difference is wheelspin (`traction_step`; `traction_accel_limit` gives it "
                                  "from friction and side slope)")
    icr_expansion: Number = Field(1.0, ge=CHI_MIN, le=CHI_MAX, description="true ICR expansion factor chi: the "
                                  "kinematic plant turns with the effective track chi b_w (1: a rolling "
                                  "differential drive; skid-steer about 2); the physics plant makes its own")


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
    with np.errstate(all="ignore"):  # every branch of the expression is evaluated
        left, right, _, saturated = _limit("saturation")(w_left, w_right, wheel_radius, limit)
    return left, right, saturated > 0


GRAVITY = 9.81
"""m/s^2."""


def traction_accel_limit(friction, slope_deg):
    """Longitudinal acceleration the ground can transmit on a side slope (m/s^2).

    Coulomb friction circle: the contact force is at most mu m g cos(phi); holding the robot
    against the cross-slope gravity component m g sin(phi) uses part of it, leaving
    g sqrt(mu^2 cos^2 phi - sin^2 phi) for acceleration along the heading (0 where the robot
    slides off the slope: mu < tan phi). An assumption of this model: the wheels share the
    load equally and the heading runs along the contour line.

    Examples
    --------
    >>> round(float(traction_accel_limit(0.4, 15.0)), 3)
    2.814
    """
    phi = np.radians(slope_deg)
    left = (friction * np.cos(phi)) ** 2 - np.sin(phi) ** 2
    return GRAVITY * np.sqrt(np.maximum(left, 0.0))


SPIN_MIN_SPEED = 0.05
"""Wheel surface speeds (m/s) below which the spin ratio is not computed (reported as 0)."""


def traction_step(ground, target, accel, dt):
    """Ground speed after ``dt`` when it follows ``target`` at most ``accel`` fast (rate limit).

    Parameters
    ----------
    ground, target : ndarray
        Ground speed under a side and the wheel surface speed R_c omega (1 - i), m/s.
    accel : ndarray
        `Vehicle.traction_accel` (inf: the ground follows at once).
    dt : float or ndarray
        Time since ``ground`` was taken (s).

    Examples
    --------
    >>> float(traction_step(np.array(0.0), np.array(2.0), np.array(1.0), 0.5))
    0.5
    """
    with np.errstate(invalid="ignore"):
        step = np.where(np.isfinite(accel), accel * dt, np.inf)
    return ground + np.clip(target - ground, -step, step)


def ramp(w_left, w_right, prev_left, prev_right, wheel_radius, accel, period):
    """Limit the change of the wheel commands to ``accel`` (m/s^2 of surface speed) per period.

    Both sides' changes are scaled by one factor (the direction of the change is kept), the
    controller-side counterpart of `traction_step`: with ``accel`` at or below the traction
    limit a standing start does not spin the wheels. ``inf`` leaves the commands unchanged.

    Returns
    -------
    w_left, w_right : ndarray
    limited : ndarray of bool
        Where the ramp was active.

    Examples
    --------
    >>> wl, wr, limited = ramp(np.array([10.0]), np.array([5.0]), np.zeros(1), np.zeros(1), 0.3, 3.0, 0.01)
    >>> float(0.3 * wl[0]), float(0.3 * wr[0]), bool(limited[0])   # 0.03 m/s per 10 ms step
    (0.03, 0.015, True)
    """
    with np.errstate(all="ignore"):
        left, right, limited = _limit("ramp")(w_left, w_right, prev_left, prev_right, wheel_radius, accel, period)
    return left, right, limited > 0


def turn_limit(w, w_ref, v_applied, rate, per_speed):
    """Limit the law's turn correction: |omega - omega_d| <= ``rate`` + ``per_speed`` |v_applied|.

    A skid-steer turns by sliding its tyres sideways, and a sliding tyre no longer holds the
    robot against a side slope: at rest on 15 deg with friction 0.4 the high-gain law answers the
    first millimetres of creep with a turn on the spot that slides the robot downhill (the physics
    report). Bounding the correction by the speed the wheels were commanded over the last period
    (``v_applied``, m/s) bounds the yaw-induced slip angle of the tyres, about
    atan(``per_speed`` L / 2) for wheelbase L; the reference's own turn rate ``w_ref`` passes.
    ``rate`` (rad/s, >= 0) is the correction allowed at rest; ``inf`` leaves omega unchanged.

    Returns
    -------
    w : ndarray
        The limited turn rate (rad/s).
    limited : ndarray of bool
        Where the limit was active.

    Examples
    --------
    >>> w, limited = turn_limit(np.array([0.3, 0.01]), 0.0, 0.5, 0.0, 0.05)
    >>> w.tolist(), limited.tolist()   # 0.05 rad/m at 0.5 m/s: 0.025 rad/s
    ([0.025, 0.01], [True, False])
    """
    with np.errstate(all="ignore"):
        out, limited = _limit("turn_limit")(w, w_ref, v_applied, rate, per_speed)
    return out, limited > 0


def body_speed(w_left, w_right, slip_left, slip_right, wheel_radius, track_width, icr_expansion=1.0):
    """(v_p, omega_p) actually produced by the wheels under the true longitudinal slip (Eq. 8, b_eff)."""
    return _wheel_to_body(w_left, w_right, slip_left, slip_right, wheel_radius, track_width, icr_expansion)



def rk4(rate, state, node, h, substeps):
    """Classical RK4 over ``substeps`` substeps of width ``h``: the one integrator of the toolkit.

    The simulator calls it on NumPy arrays, the tuner and the C closed-loop check on CasADi
    symbols (`tuning.closed_loop`, `verify.c.closed_loop`), so all three step the plant alike.

    Parameters
    ----------
    rate : callable
        ``rate(state, node_value) -> state'`` (same type and shape as ``state``).
    state : array-like
        NumPy array or CasADi expression supporting ``+`` and scalar ``*``.
    node : callable
        ``node(j)``: the time-varying input (true slip) at ``t0 + j h / 2``, j = 0 .. 2 substeps;
        substep i uses nodes 2i (start), 2i + 1 (middle) and 2i + 2 (end).
    h : float
        Substep width (s).
    substeps : int

    Examples
    --------
    >>> import numpy as np
    >>> float(rk4(lambda x, u: -x, np.array(1.0), lambda j: None, 0.1, 10))  # doctest: +ELLIPSIS
    0.36787...
    """
    for i in range(substeps):
        start, middle, end = node(2 * i), node(2 * i + 1), node(2 * i + 2)
        k1 = rate(state, start)
        k2 = rate(state + h / 2 * k1, middle)
        k3 = rate(state + h / 2 * k2, middle)
        k4 = rate(state + h * k3, end)
        state = state + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return state


def integrate_period(pose, w_left, w_right, period, substeps, node_slip, wheel_radius, track_width,
                     icr_expansion=1.0, heading=None, node_wheels=None):
    """Advance ``pose`` = (X, Y, theta) arrays over one controller period with ZOH wheel speeds.

    Parameters
    ----------
    pose : tuple of ndarray
        (X, Y, theta), each of shape (N,).
    w_left, w_right : ndarray
        Held wheel angular speeds (rad/s); unused with ``node_wheels``.
    period : float
        Period length (s).
    substeps : int
        Equal RK4 substeps per period.
    node_slip : callable
        ``node_slip(j) -> (sigma, i_L, i_R)`` true slip at node j of the period
        (`verify.sim.sampler.StepSampler.node_slip`).
    wheel_radius, track_width : float or ndarray
    icr_expansion : float or ndarray
        True chi (effective track chi b_w).
    heading : callable, optional
        ``heading(theta, v) -> sigma share`` (`verify.sim.slip_profiles.HeadingBatch`): the
        heading and speed terms of sigma, evaluated at each RK4 stage's heading.
    node_wheels : callable, optional
        ``node_wheels(j) -> (omega_L, omega_R)``: the wheel speeds at node j when they change within
        the period (the drive of `verify.sim.actuator`) instead of the held ``w_left``, ``w_right``.

    Returns
    -------
    tuple of ndarray
        The pose at the end of the period.
    """
    n = np.broadcast(*pose).shape
    speeds = {}

    def body(j):
        # Eq. 8 does not depend on the pose: one evaluation per distinct node value.
        slip = node_slip(j)
        key = id(slip) if node_wheels is None else j  # the cached entry keeps ``slip`` alive: its id is not reused
        if key not in speeds:
            wl, wr = (w_left, w_right) if node_wheels is None else node_wheels(j)
            speeds[key] = (slip, (slip[0], *body_speed(wl, wr, slip[1], slip[2], wheel_radius, track_width,
                                                       icr_expansion)))
        return speeds[key][1]

    def rate(state, b):
        s = b[0] if heading is None else b[0] + heading(state[2], b[1])
        velocity = np.empty((3, *n))  # each row broadcast over the runs (one assignment, no stack)
        velocity[0], velocity[1], velocity[2] = _global_velocity(state[2], b[1], b[2], s)
        return velocity

    state = rk4(rate, np.stack(np.broadcast_arrays(*pose)).astype(float), body, period / substeps, substeps)
    return state[0], state[1], state[2]


def traction_period(ground, wl, wr, offsets, node_slip, radius, traction):
    """Slip over one period under the traction limit, as an effective longitudinal slip.

    The ground speed under each side moves toward the wheel surface speed R omega (1 - i)
    at most ``traction`` m/s^2 (`plant.traction_step`); the plant of Eq. 8 then sees
    i_eff = 1 - ground / (R omega) at every RK4 node (``offsets`` from the period start), so
    the integrator is unchanged.

    Returns
    -------
    slip : callable
        ``slip(j) -> (sigma, i_L_eff, i_R_eff)`` at node j, for `integrate_period`.
    spin : ndarray
        Largest wheelspin ratio |1 - ground / (R omega (1 - i))| of both sides at the period's
        end, capped at 1 (the ground moving against the wheel).
    ground : ndarray, shape (2, N)
        Ground speeds at the end of the period.
    """
    surface = (radius * wl, radius * wr)

    def ground_at(j):
        s = node_slip(j)
        out = []
        for side in (0, 1):
            target = surface[side] * (1 - np.asarray(s[1 + side], dtype=float))
            out.append(traction_step(ground[side], target, traction, offsets[j]))
        return s, out

    def slip(j):
        s, g = ground_at(j)
        eff = []
        for side in (0, 1):
            with np.errstate(divide="ignore", invalid="ignore"):
                i_eff = 1 - g[side] / surface[side]
            eff.append(np.where(np.abs(surface[side]) > 0, i_eff, s[1 + side]))
        return s[0], eff[0], eff[1]

    s_end, g_end = ground_at(len(offsets) - 1)
    spin = np.zeros_like(np.asarray(wl, dtype=float))
    for side in (0, 1):
        # at the period's end: the wheel speed is held over the period (ZOH) and the ground
        # catches up within it when the command changes no faster than the traction limit
        target = surface[side] * (1 - np.asarray(s_end[1 + side], dtype=float))
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(np.abs(target) > SPIN_MIN_SPEED, np.abs(1 - g_end[side] / target), 0.0)
        spin = np.maximum(spin, np.minimum(ratio, 1.0))
    return slip, spin, np.stack(g_end)
