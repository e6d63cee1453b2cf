"""CasADi functions built from the SymPy expressions (for tuning and for C code generation).

The one place where the law, the plant (Eq. 8 then Eq. 11) and the wheel-speed inverse
(Eq. 8 solved) become CasADi functions: the tuner's loop, the generated firmware C and the
C closed-loop check all call these builders. The slip model's plant (effective track, heading
and speed terms of sigma, `derivations.slip_model`) and its sigma terms have their builders here
too (`slip_model_plant_casadi`, `heading_slip_casadi`); its wheel inverse is `wheel_inverse_casadi`
with the effective track chi b_w in place of b_w (the same expression, `body_to_wheel_eff`).
"""
from functools import cache

import casadi as ca
import sympy as sp
from sympy.printing.lambdarepr import LambdaPrinter

from . import actuator
from .command_limits import LIMITS
from .kinematics import body_to_wheel, global_velocity_slip, wheel_to_body
from .numeric import LAW_ARGS, RECOVERY_ARGS, BranchPrinting, pose_law_expressions
from .slip_estimator import PARAMS, STATE, UPDATE_ARGS, estimator_update
from .symbols import R_c, b_w, i_L, i_R, omega_L, omega_p, omega_R, sigma, theta_p, v_p

CASADI_NAMESPACE = {
    "sin": ca.sin, "cos": ca.cos, "tan": ca.tan, "atan": ca.atan, "atan2": ca.atan2,
    "tanh": ca.tanh, "exp": ca.exp, "log": ca.log, "sqrt": ca.sqrt, "abs": ca.fabs,
    "Abs": ca.fabs, "sign": ca.sign, "pi": ca.pi,
    "if_else": ca.if_else, "logic_and": ca.logic_and, "logic_or": ca.logic_or, "logic_not": ca.logic_not,
    "fmin": ca.fmin, "fmax": ca.fmax,
}


class _CasadiPrinter(BranchPrinting, LambdaPrinter):
    """Prints sign(x), branches, logic, Min and Max as CasADi calls: the default printer emits a
    Python branch on x == 0 (or ``and``/``or``, the builtins min/max), which have no truth value
    for a symbolic CasADi argument."""

    WHERE, NAN, MIN, MAX = "if_else", "nan", "fmin", "fmax"

    def _print_sign(self, expr):
        return f"sign({self._print(expr.args[0])})"

    def _print_And(self, expr):
        return self._fold("logic_and", expr.args)

    def _print_Or(self, expr):
        return self._fold("logic_or", expr.args)

    def _print_Not(self, expr):
        return f"logic_not({self._print(expr.args[0])})"


def lambdify_casadi(args, exprs):
    """A Python callable that builds the CasADi graph of ``exprs`` from SX/MX arguments."""
    printer = _CasadiPrinter({"fully_qualified_modules": False, "allow_unknown_functions": True})
    return sp.lambdify(args, exprs, modules=[CASADI_NAMESPACE], printer=printer, cse=True)


def control_casadi(variant="exact", reaching="tanh", name="asmc_law"):
    """``casadi.Function`` (pose[3], reference[5], sigma, gains[7]) -> (v, omega, omega_denominator)."""
    pose = ca.SX.sym("pose", 3)
    reference = ca.SX.sym("reference", 5)
    slip = ca.SX.sym("sigma")
    gains = ca.SX.sym("gains", 7)
    f = lambdify_casadi(LAW_ARGS, pose_law_expressions(variant, reaching))
    v, omega, den = f(*ca.vertsplit(pose), *ca.vertsplit(reference), slip, *ca.vertsplit(gains))
    return ca.Function(name, [pose, reference, slip, gains], [v, omega, den],
                       ["pose", "reference", "sigma", "gains"], ["v", "omega", "omega_denominator"])


def recovery_casadi(variant="exact", reaching="tanh", name="asmc_recover"):
    """``casadi.Function`` (pose[3], reference[5], sigma, gains[7], recovery[9]) -> (v, omega, D, lambda).

    The blended law of `derivations.recovery.recovery_law`; ``recovery`` is
    `derivations.recovery.RECOVERY_PARAMS` (K_x, K_y, K_theta, then the three bands).
    """
    from .recovery import recovery_law

    pose = ca.SX.sym("pose", 3)
    reference = ca.SX.sym("reference", 5)
    slip = ca.SX.sym("sigma")
    gains = ca.SX.sym("gains", 7)
    params = ca.SX.sym("recovery", 9)
    f = lambdify_casadi(RECOVERY_ARGS, recovery_law(variant, reaching))
    v, omega, den, lam = f(*ca.vertsplit(pose), *ca.vertsplit(reference), slip, *ca.vertsplit(gains),
                           *ca.vertsplit(params))
    return ca.Function(name, [pose, reference, slip, gains, params], [v, omega, den, lam],
                       ["pose", "reference", "sigma", "gains", "recovery"],
                       ["v", "omega", "omega_denominator", "blend"])


@cache
def plant_casadi(name="plant"):
    """``casadi.Function`` (state[3], wheels[2], slip[3], vehicle[2]) -> rate[3]: Eq. 8, then Eq. 11.

    state = (X, Y, theta), wheels = (omega_L, omega_R) in rad/s, slip = (sigma, i_L, i_R) true
    values, vehicle = (R_c, b_w) in m. The rate depends on theta only.
    """
    v, w = wheel_to_body(omega_L, omega_R, i_L, i_R)
    rate = tuple(global_velocity_slip(theta_p, v, w, sigma))
    f = lambdify_casadi((theta_p, omega_L, omega_R, sigma, i_L, i_R, R_c, b_w), rate)
    state, wheels = ca.SX.sym("state", 3), ca.SX.sym("wheels", 2)
    slip, vehicle = ca.SX.sym("slip", 3), ca.SX.sym("vehicle", 2)
    out = f(state[2], wheels[0], wheels[1], slip[0], slip[1], slip[2], vehicle[0], vehicle[1])
    return ca.Function(name, [state, wheels, slip, vehicle], [ca.vertcat(*out)],
                       ["state", "wheels", "slip", "vehicle"], ["rate"])


@cache
def wheel_inverse_casadi(name="wheel_command"):
    """``casadi.Function`` (command[2], slip[2], vehicle[2]) -> wheels[2]: Eq. 8 solved for the wheels.

    command = (v, omega) in m/s, rad/s; slip = (i_L, i_R) as the controller estimates them;
    vehicle = (R_c, b_w) in m; wheels = (omega_L, omega_R) in rad/s.
    """
    f = lambdify_casadi((v_p, omega_p, i_L, i_R, R_c, b_w), body_to_wheel(v_p, omega_p, i_L, i_R))
    command, slip, vehicle = ca.SX.sym("command", 2), ca.SX.sym("slip", 2), ca.SX.sym("vehicle", 2)
    out = f(command[0], command[1], slip[0], slip[1], vehicle[0], vehicle[1])
    return ca.Function(name, [command, slip, vehicle], [ca.vertcat(*out)],
                       ["command", "slip", "vehicle"], ["wheels"])


@cache
def slip_model_plant_casadi(name="slip_model_plant"):
    """``casadi.Function`` (state[3], wheels[2], slip[3], vehicle[2], model[6]) -> rate[3].

    The plant of `derivations.slip_model.plant_rates`: signed i, effective track chi b_w and sigma
    with heading and speed terms. slip = (sigma_0, i_L, i_R) (the time part), vehicle = (R_c, b_w),
    model = (chi, sigma_cos, sigma_sin, creep_cos, creep_sin, creep_v0). With model =
    (1, 0, 0, 0, 0, v_0) it equals `plant_casadi` (Eq. 8 then Eq. 11).
    """
    from .slip_model import PLANT_ARGS, plant_rates

    f = lambdify_casadi(PLANT_ARGS, plant_rates())
    state, wheels = ca.SX.sym("state", 3), ca.SX.sym("wheels", 2)
    slip, vehicle, model = ca.SX.sym("slip", 3), ca.SX.sym("vehicle", 2), ca.SX.sym("model", 6)
    out = f(state[2], wheels[0], wheels[1], slip[0], slip[1], slip[2], vehicle[0], vehicle[1], *ca.vertsplit(model))
    return ca.Function(name, [state, wheels, slip, vehicle, model], [ca.vertcat(*out)],
                       ["state", "wheels", "slip", "vehicle", "model"], ["rate"])


@cache
def heading_slip_casadi(name="heading_slip"):
    """``casadi.Function`` (theta, v, coefficients[5]) -> the heading/speed share of sigma.

    coefficients = (sigma_cos, sigma_sin, creep_cos, creep_sin, creep_v0)
    (`derivations.slip_model.lateral_slip` with sigma_0 = 0).
    """
    from .slip_model import COEFFICIENTS, lateral_slip, v_0

    f = lambdify_casadi((theta_p, v_p) + COEFFICIENTS[1:] + (v_0,), lateral_slip(theta_p, v_p, (0,) + COEFFICIENTS[1:]))
    theta, v, coef = ca.SX.sym("theta"), ca.SX.sym("v"), ca.SX.sym("coefficients", 5)
    return ca.Function(name, [theta, v, coef], [f(theta, v, *ca.vertsplit(coef))],
                       ["theta", "v", "coefficients"], ["sigma"])


def estimator_casadi(name="asmc_estimator_step"):
    """``casadi.Function`` of one online-estimator period (`derivations.slip_estimator.estimator_update`).

    Inputs ``state[7]`` (`STATE` order), ``measurement[9]`` (X_0, Y_0, theta_0, X_1, Y_1, theta_1,
    omega_L, omega_R, T), ``vehicle[2]`` (R_c, b_w), ``params[9]`` (`PARAM_NAMES`); output
    ``out[10]``: the new state and the flags accepted_p, accepted_sigma, outlier (0/1). The stages
    are built in order, as `derivations.estimator_numeric` evaluates them.
    """
    stages, outputs = estimator_update()
    state = ca.SX.sym("state", len(STATE))
    meas = ca.SX.sym("measurement", 9)
    vehicle = ca.SX.sym("vehicle", 2)
    params = ca.SX.sym("params", len(PARAMS))
    inputs = [*ca.vertsplit(state), *ca.vertsplit(meas), *ca.vertsplit(vehicle), *ca.vertsplit(params)]
    values = {str(s): x for s, x in zip(UPDATE_ARGS, inputs)}
    for sym, expr in stages:
        syms = sorted(expr.free_symbols, key=str)
        values[str(sym)] = lambdify_casadi(syms, expr)(*(values[str(s)] for s in syms))
    out = ca.vertcat(*(values[str(o)] for o in outputs))
    return ca.Function(name, [state, meas, vehicle, params], [out], ["state", "measurement", "vehicle", "params"],
                       ["out"])


def command_limit_casadi(limit, name=None):
    """``casadi.Function`` in[n] -> out[m] of a command limit of `derivations.command_limits`.

    The inputs in one flat array in the limit's argument order, the outputs (the limited command
    and the 0/1 flag) in one: the form the C wrapper (``asmc_wheel_speeds``, ``asmc_ramp``,
    ``asmc_turn_limit``) fills and reads.

    Examples
    --------
    >>> f = command_limit_casadi("turn_limit")   # omega, omega_ref, v_applied, rate, per_speed
    >>> [float(x) for x in f([0.3, 0.0, 0.5, 0.0, 0.05]).full().ravel()]
    [0.025, 1.0]
    """
    args, outputs = LIMITS[limit]()
    x = ca.SX.sym("in", len(args))
    out = lambdify_casadi(args, outputs)(*ca.vertsplit(x))
    return ca.Function(name or f"asmc_limit_{limit}", [x], [ca.vertcat(*out)], ["in"], ["out"])



def staged_casadi(args, stages, outputs, name):
    """``casadi.Function`` in[len(args)] -> out[len(outputs)] of a staged program ``[(symbol, expr), ...]``.

    The stages are printed in order as the function's body (lambdify with the stages as its common
    subexpressions), as `derivations.numeric.staged_functions` prints them for NumPy.

    Examples
    --------
    >>> x, y = sp.symbols("x y", real=True)
    >>> f = staged_casadi((x,), [(y, sp.Piecewise((x, x > 0), (0, True)))], [y + 1], "demo")
    >>> [float(f(v)) for v in (-2.0, 3.0)]
    [1.0, 4.0]
    """
    printer = _CasadiPrinter({"fully_qualified_modules": False, "allow_unknown_functions": True})
    f = sp.lambdify(args, list(outputs), modules=[CASADI_NAMESPACE], printer=printer,
                    cse=lambda _: (stages, list(outputs)))
    x = ca.SX.sym("in", len(args))
    return ca.Function(name, [x], [ca.vertcat(*f(*ca.vertsplit(x)))], ["in"], ["out"])


@cache
def slope_estimator_casadi(name="asmc_slope_estimator_step"):
    """``casadi.Function`` in -> out of one period of `derivations.slope_estimator.estimator_update`:
    in = `UPDATE_ARGS` (state, measurement, vehicle, parameters), out = new state, output, flags."""
    from . import slope_estimator as se

    stages, outputs = se.estimator_update()
    return staged_casadi(se.UPDATE_ARGS, stages, outputs, name)


@cache
def aid_rule_casadi(name="asmc_aid_rule_step"):
    """``casadi.Function`` in -> out of one period of `derivations.field_loop.aid_rule_update`."""
    from . import field_loop

    stages, outputs = field_loop.aid_rule_update()
    return staged_casadi(field_loop.AID_ARGS, stages, outputs, name)


@cache
def pose_filter_casadi(name="asmc_pose_filter_step"):
    """``casadi.Function`` in -> out of one period of `derivations.pose_filter.pose_filter_update`."""
    from . import pose_filter

    stages, outputs = pose_filter.pose_filter_update()
    return staged_casadi(pose_filter.POSE_FILTER_ARGS, stages, outputs, name)


@cache
def lookahead_casadi(name="asmc_lookahead_step"):
    """``casadi.Function`` in[2] = `derivations.field_loop.LOOKAHEAD_ARGS` (c0, x_eff) -> c_k of
    `derivations.field_loop.lookahead_gain` (the look-ahead schedule, one period).

    Examples
    --------
    >>> f = lookahead_casadi()
    >>> [float(f([5.0, x])) for x in (-0.2, 0.3)]
    [2.5, 5.0]
    """
    from . import field_loop

    x = ca.SX.sym("in", len(field_loop.LOOKAHEAD_ARGS))
    gain = lambdify_casadi(field_loop.LOOKAHEAD_ARGS, field_loop.lookahead_gain())(*ca.vertsplit(x))
    return ca.Function(name, [x], [gain], ["in"], ["out"])


@cache
def drive_casadi(name="drive"):
    """``casadi.Function`` (command, speed, accel, lag, offset) -> the drive's wheel speed
    (`derivations.actuator.drive_response`, exact; lag and accel as `actuator.drive_parameters` gives them).

    Examples
    --------
    >>> float(drive_casadi()(1.0, 0.0, 2.0, 0.1, 0.3))
    0.6
    """
    args, speed = actuator.drive_response()
    x = [ca.SX.sym(str(a)) for a in args]
    return ca.Function(name, x, [lambdify_casadi(args, speed)(*x)], [str(a) for a in args], ["speed"])
