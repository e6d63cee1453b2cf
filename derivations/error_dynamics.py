"""Tracking error (Eqs. 12, 20) and its dynamics (Eqs. 14, 21), derived from the kinematics.

`error_dynamics` differentiates the error along the robot's motion and the reference's
motion, each given its own lateral slip, and writes the result back in error coordinates.
"""
from functools import cache

import sympy as sp

from .kinematics import global_velocity_slip
from .symbols import X_d, X_e, X_p, Y_d, Y_e, Y_p, omega_d, omega_p, sigma, theta_d, theta_e, theta_p, v_d, v_p


def error_transform(theta=theta_p, slip=sigma):
    """The matrix of Eq. 20 mapping (X_d - X_p, Y_d - Y_p, theta_d - theta_p) to e.

    ``slip = 0`` gives Eq. 12. For slip != 0 it equals sqrt(1 + sigma^2) times the rotation
    into the frame of the slipping robot's actual velocity direction theta - atan(sigma).
    """
    a = sp.cos(theta) + slip * sp.sin(theta)
    b = sp.sin(theta) - slip * sp.cos(theta)
    return sp.Matrix([[a, b, 0], [-b, a, 0], [0, 0, 1]])


def tracking_error(slip=sigma):
    """(X_e, Y_e, theta_e) as functions of robot and reference pose (Eq. 20; Eq. 12 at slip 0)."""
    return error_transform(theta_p, slip) * sp.Matrix([X_d - X_p, Y_d - Y_p, theta_d - theta_p])


def _reference_in_error_coordinates(slip):
    """Substitution {X_d, Y_d, theta_d} -> expressions of (X_e, Y_e, theta_e) and the robot pose."""
    M = error_transform(theta_p, slip)[:2, :2]
    dX, dY = M.inv() * sp.Matrix([X_e, Y_e])
    return {X_d: X_p + dX, Y_d: Y_p + dY, theta_d: theta_p + theta_e}


def tidy(expr):
    """Canonical form used for derived expressions: trig-simplified, collected in the inputs."""
    expr = sp.trigsimp(sp.simplify(sp.expand_trig(sp.expand(expr))))
    return sp.collect(sp.expand(expr), [v_p, omega_p, v_d, omega_d], evaluate=True)


@cache
def error_dynamics(robot_slip=sigma, reference_slip=0, frame_slip=sigma):
    """Time derivative of the tracking error, in error coordinates.

    Parameters
    ----------
    robot_slip : sympy expression
        Lateral slip ratio of the robot (Eq. 11; 0 gives Eq. 5).
    reference_slip : sympy expression
        Lateral slip ratio the reference moves with (0 is Eq. 13, a path that does not slip).
    frame_slip : sympy expression
        The sigma used in the error transform (Eq. 20; 0 gives Eq. 12).

    Returns
    -------
    sympy.Matrix
        (X_e', Y_e', theta_e') in X_e, Y_e, theta_e, v_p, omega_p, v_d, omega_d, sigma.
    """
    e = tracking_error(frame_slip)
    robot = global_velocity_slip(theta_p, v_p, omega_p, robot_slip)
    reference = global_velocity_slip(theta_d, v_d, omega_d, reference_slip)
    states = (X_p, Y_p, theta_p, X_d, Y_d, theta_d)
    rates = tuple(robot) + tuple(reference)
    e_dot = sp.Matrix([sum(sp.diff(ei, q) * r for q, r in zip(states, rates)) for ei in e])
    e_dot = e_dot.subs(_reference_in_error_coordinates(frame_slip))
    result = e_dot.applyfunc(tidy)
    leftover = result.free_symbols & {X_p, Y_p, theta_p}
    if leftover:
        raise AssertionError(f"error dynamics still depend on the absolute pose: {leftover}")
    return result
