"""The command limits and the wheel drive of the tuner's CasADi loop, smoothed for IPOPT.

The same SymPy expressions as the simulator and the generated C: ``asmc_turn_limit`` and
``asmc_ramp`` from `derivations.command_limits`, the drive from `derivations.actuator`, each
through `tuning.smoothing.smooth_kinks` (the limits: every kink; the drive: only |.| and sgn,
since with a lag its response is continuously differentiable already) and
`derivations.to_casadi.lambdify_casadi`. With widths -> 0 they are the exact functions.

Examples
--------
>>> from tuning.smoothing import Smoothing
>>> turn = turn_limit_function(Smoothing(sat_eps=1e-9))   # omega, omega_ref, v_applied, rate, per_speed
>>> round(float(turn(0.3, 0.0, 0.5, 0.0, 0.05)), 9)   # 0.05 rad/m at 0.5 m/s
0.025
"""
from functools import cache

import casadi as ca
import sympy as sp

from derivations.actuator import drive_response
from derivations.command_limits import ramp, turn_limit
from derivations.to_casadi import lambdify_casadi

from .smoothing import smooth_kinks


def _function(name, args, outputs):
    x = [ca.SX.sym(str(a)) for a in args]
    out = lambdify_casadi(args, outputs)(*x)
    out = list(out) if isinstance(out, (tuple, list)) else [out]
    return ca.Function(name, x, out, [str(a) for a in args], [f"out{i}" for i in range(len(out))])


@cache
def turn_limit_function(smoothing):
    """``casadi.Function`` (omega, omega_ref, v_applied, turn_rate, turn_per_speed) -> omega, smoothed."""
    args, (omega, _) = turn_limit()
    return _function("tuning_turn_limit", args, smooth_kinks(omega, smoothing.sat_eps))


@cache
def ramp_function(smoothing):
    """``casadi.Function`` (w_left, w_right, prev_left, prev_right, R_c, accel_limit, dt) -> (left, right), smoothed."""
    args, (left, right, _) = ramp()
    return _function("tuning_ramp", args, [smooth_kinks(e, smoothing.sat_eps) for e in (left, right)])


@cache
def drive_function(smoothing):
    """``casadi.Function`` (command, speed, accel, lag, offset) -> the wheel speed, |.| and sgn smoothed."""
    args, speed = drive_response()
    return _function("tuning_drive", args, smooth_kinks(speed, smoothing.sat_eps, only=(sp.Abs, sp.sign)))
