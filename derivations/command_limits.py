"""The limits the controller puts on the law's command, as SymPy expressions.

One source for the simulator (`derivations.numeric.command_limit_function`, lambdified for NumPy,
behind `verify.sim.plant.saturate`, `ramp` and `turn_limit`) and the generated C
(`derivations.to_casadi.command_limit_casadi`, called by ``asmc_wheel_speeds``, ``asmc_ramp``,
``asmc_ramp_turn_first`` and ``asmc_turn_limit``, whose hand-written part checks the inputs and picks
the return code). Each returns its outputs and a flag (1 where the limit acted, else 0); where it
does not act the command passes through unchanged, bit for bit.

* `saturation` -- both wheel speeds scaled by one factor so neither surface speed exceeds the
  limit (the curvature is kept);
* `ramp` -- the change of both wheel commands from the ones applied over the last period scaled
  by one factor so the larger surface-speed change is at most accel_limit dt (the turn ratio of
  the change is kept): a standing start does not spin the wheels;
* `ramp_turn_first` -- the same limit, the turn given the budget first (the field loop's start-up ramp);
* `turn_limit` -- the turn correction bounded, |omega - omega_d| <= rate + per_speed |v_applied|:
  the robot does not turn on the spot to correct a small error (a skid-steer turns by sliding its
  tyres sideways, and a sliding tyre no longer holds the robot against a side slope).

Examples
--------
>>> left, right, scale, flag = saturation()[1]
>>> w_L, w_R, R, limit = saturation()[0]
>>> [float(e.subs({w_L: 10, w_R: 5, R: 0.3, limit: 1.5})) for e in (left, right, flag)]
[5.0, 2.5, 1.0]
"""
import sympy as sp

W_LEFT, W_RIGHT = sp.symbols("w_left w_right", real=True)
"""Wheel angular speed commands (rad/s)."""
PREV_LEFT, PREV_RIGHT = sp.symbols("prev_left prev_right", real=True)
"""The wheel commands applied over the period that just ended (rad/s)."""
# Real only, no sign assumptions: nothing may be simplified on a property the C wrapper checks at run time.
WHEEL_RADIUS, SPEED_LIMIT = sp.symbols("wheel_radius wheel_speed_limit", real=True)
ACCEL_LIMIT, PERIOD = sp.symbols("accel_limit dt", real=True)
OMEGA, OMEGA_REF, V_APPLIED = sp.symbols("omega omega_ref v_applied", real=True)
TURN_RATE, TURN_PER_SPEED = sp.symbols("turn_rate turn_per_speed", real=True)


def _flag(condition):
    return sp.Piecewise((1, condition), (0, True))


def saturation():
    """(args, (left, right, scale, saturated)): one factor on both wheels, surface speed <= limit."""
    peak = WHEEL_RADIUS * sp.Max(sp.Abs(W_LEFT), sp.Abs(W_RIGHT))
    over = peak > SPEED_LIMIT
    scale = sp.Piecewise((SPEED_LIMIT / peak, over), (1, True))
    left = sp.Piecewise((W_LEFT * SPEED_LIMIT / peak, over), (W_LEFT, True))
    right = sp.Piecewise((W_RIGHT * SPEED_LIMIT / peak, over), (W_RIGHT, True))
    return (W_LEFT, W_RIGHT, WHEEL_RADIUS, SPEED_LIMIT), (left, right, scale, _flag(over))


def _ramp_bound():
    """(larger wheel surface-speed change, the allowed accel_limit dt, the condition that it binds)."""
    change = WHEEL_RADIUS * sp.Max(sp.Abs(W_LEFT - PREV_LEFT), sp.Abs(W_RIGHT - PREV_RIGHT))
    allowed = ACCEL_LIMIT * PERIOD
    return change, allowed, change > allowed


def ramp():
    """(args, (left, right, ramped)): the change from the applied command, surface speed <= accel_limit dt."""
    change, allowed, over = _ramp_bound()
    left = sp.Piecewise((PREV_LEFT + allowed / change * (W_LEFT - PREV_LEFT), over), (W_LEFT, True))
    right = sp.Piecewise((PREV_RIGHT + allowed / change * (W_RIGHT - PREV_RIGHT), over), (W_RIGHT, True))
    return (W_LEFT, W_RIGHT, PREV_LEFT, PREV_RIGHT, WHEEL_RADIUS, ACCEL_LIMIT, PERIOD), (left, right, _flag(over))


def ramp_turn_first():
    """(args, (left, right, ramped)): `ramp`'s limit, but a binding change gives the wheels' difference (the turn)
    its budget first and the common speed what is left; where `ramp` does not bind, the command unchanged.

    The budget is accel_limit dt of surface speed per wheel: the difference is clipped to it, the common part
    to the rest, so each wheel's change stays within it. The field loop's aid rule ramps this way. `ramp` moves
    both wheels toward the law's command by one factor; when the law asks much more speed and a little more
    turn, that starves the turn.

    Examples
    --------
    >>> args, (left, right, flag) = ramp_turn_first()
    >>> at = dict(zip(args, (40.0, 34.0, 3.0, 2.5, 0.3, 0.5, 0.01)))   # much more speed and more turn asked
    >>> [round(float(e.subs(at)), 6) for e in (left, right, flag)]     # budget 1/60 rad/s: all of it turns
    [3.016667, 2.483333, 1.0]
    """
    _, allowed, over = _ramp_bound()
    budget = allowed / WHEEL_RADIUS
    diff = ((W_RIGHT - PREV_RIGHT) - (W_LEFT - PREV_LEFT)) / 2
    common = ((W_RIGHT - PREV_RIGHT) + (W_LEFT - PREV_LEFT)) / 2
    turn = sp.Max(-budget, sp.Min(budget, diff))
    rest = budget - sp.Abs(turn)
    speed = sp.Max(-rest, sp.Min(rest, common))
    left = sp.Piecewise((PREV_LEFT + speed - turn, over), (W_LEFT, True))
    right = sp.Piecewise((PREV_RIGHT + speed + turn, over), (W_RIGHT, True))
    return (W_LEFT, W_RIGHT, PREV_LEFT, PREV_RIGHT, WHEEL_RADIUS, ACCEL_LIMIT, PERIOD), (left, right, _flag(over))


def turn_limit():
    """(args, (omega, limited)): |omega - omega_ref| <= turn_rate + turn_per_speed |v_applied|."""
    allowed = TURN_RATE + TURN_PER_SPEED * sp.Abs(V_APPLIED)
    low, high = OMEGA_REF - allowed, OMEGA_REF + allowed
    omega = sp.Piecewise((low, OMEGA < low), (high, OMEGA > high), (OMEGA, True))
    return (OMEGA, OMEGA_REF, V_APPLIED, TURN_RATE, TURN_PER_SPEED), (omega, _flag((OMEGA < low) | (OMEGA > high)))


LIMITS = {"saturation": saturation, "ramp": ramp, "ramp_turn_first": ramp_turn_first, "turn_limit": turn_limit}
"""Name -> builder of each limit's (args, outputs)."""
