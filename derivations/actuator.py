"""The wheel drive between the applied command and the wheel speed, as SymPy expressions.

Per side, the drive of the kinematic plant follows the applied wheel command u (held over the
period, zero-order hold) as a first-order lag whose rate is bounded (a torque-limited speed servo)::

    ds/dt = clip((u - s) / lag, -accel, accel)

with s the wheel speed, ``lag`` the time constant (s) and ``accel`` the largest rate of the wheel
speed (the drive's acceleration limit, in the units of s per second). lag -> 0 leaves a pure rate
limit, accel -> inf a pure lag. `drive_response` is the exact solution at a time ``offset`` into
the period (no integration error): first the limited phase, where s moves at ``accel`` towards u
until the gap |u - s| is down to ``accel lag``, then the exponential tail of the lag.

One source for the simulator (`derivations.numeric.drive_function`, NumPy, exact) and the tuner's
CasADi loop (`derivations.to_casadi.drive_casadi`; its smoothed copy in `tuning.smoothing`). The
expression is written for lag > 0 and finite accel: `drive_parameters` maps "no lag" and "no
limit" to stand-ins (`LAG_FLOOR`, `ACCEL_CAP`) with which it is exact to 1e-12 of the speed, and
without nan or overflow. No dynamics at all (lag 0 and accel inf) is not a drive: the plant then
applies each command at once, as before (the formula would hold the old speed at offset 0).

Why a first-order lag and not a two-path body model: on the MuJoCo plant (`verify.physics`) the
wheel follows a step of its command in 2-5 ms, the body in about 40 ms, in the forward speed
(36-57 ms) and the yaw rate (35-45 ms) alike, which a per-side lag of one time constant gives to
both. A two-path fit (a fast share, a 1.45 Hz suspension pitch mode in v, a 0.1 s tail in omega)
changed no kinematic prediction by more than a few mm, and a first-order lag has one state per
side, an exact closed form and a derivative everywhere for the tuner.

Examples
--------
>>> args, s = drive_response()
>>> u, s0, a, T, t = args
>>> float(s.subs({u: 1.0, s0: 0.0, a: 2.0, T: 0.1, t: 0.3}))   # ramp 0.4 s at 2 /s: 0.6 after 0.3 s
0.6
>>> round(float(s.subs({u: 0.1, s0: 0.0, a: 2.0, T: 0.1, t: 0.1})), 6)   # a small step: the lag alone, 0.1 (1 - 1/e)
0.063212
"""
import numpy as np
import sympy as sp

COMMAND, SPEED = sp.symbols("drive_command drive_speed", real=True)
"""The applied wheel command u held over the period, and the wheel speed s at the period start."""
ACCEL, LAG, OFFSET = sp.symbols("drive_accel drive_lag drive_offset", real=True)
"""The largest rate of s (per second), the lag's time constant (s), the time into the period (s)."""
ARGS = (COMMAND, SPEED, ACCEL, LAG, OFFSET)
"""Argument order of `drive_response` and of its NumPy and CasADi forms."""
LAG_FLOOR = 1e-12
"""Stand-in (s) for no lag: the tail then lasts picoseconds (error <= accel * 1e-12)."""
ACCEL_CAP = 1e12
"""Stand-in for no rate limit: exact while the gap stays below accel * lag (1e10 for a 10 ms lag)."""


def drive_response():
    """(args, s): the wheel speed ``offset`` s into the period, exact for lag > 0 and finite accel.

    With the gap D = |u - s_0|: the limited phase closes D - accel lag (if positive) at ``accel``,
    which takes tau_1 = max(D - accel lag, 0) / accel; then the gap min(D, accel lag) decays as
    exp(-(t - tau_1) / lag). Written with speeds only inside max and min (``accel * t`` rather
    than t), so one smoothing width in the speed's unit fits every kink.
    """
    delta = COMMAND - SPEED
    gap = sp.Abs(delta)
    reach = ACCEL * LAG                      # the gap below which the lag is not rate limited
    limited = sp.Max(gap - reach, 0)         # closed by the limited phase
    moved = ACCEL * OFFSET                   # what the limited phase can close by this time
    tail = sp.Min(gap, reach) * sp.exp(-sp.Max(moved - limited, 0) / reach)
    left = sp.Max(gap - moved, tail)
    return ARGS, COMMAND - sp.sign(delta) * left


def drive_parameters(lag, accel):
    """(lag, accel) as `drive_response` takes them: 0 -> `LAG_FLOOR`, inf -> `ACCEL_CAP`.

    Examples
    --------
    >>> [v.tolist() for v in drive_parameters(np.array([0.0, 0.04]), np.array([np.inf, 6.0]))]
    [[1e-12, 0.04], [1000000000000.0, 6.0]]
    """
    lag = np.maximum(np.asarray(lag, dtype=float), LAG_FLOOR)
    accel = np.minimum(np.asarray(accel, dtype=float), ACCEL_CAP)
    return lag, accel


def has_dynamics(lag, accel):
    """True where the drive lags or limits (lag > 0 or a finite accel): elsewhere the command acts at once.

    Examples
    --------
    >>> has_dynamics(np.array([0.0, 0.0, 0.04]), np.array([np.inf, 6.0, np.inf])).tolist()
    [False, True, True]
    """
    return (np.asarray(lag) > 0) | np.isfinite(accel)
