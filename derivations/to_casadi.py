"""CasADi functions built from the SymPy expressions (for tuning and for C code generation)."""
import casadi as ca
import sympy as sp
from sympy.printing.lambdarepr import LambdaPrinter

from .numeric import LAW_ARGS, pose_law_expressions

CASADI_NAMESPACE = {
    "sin": ca.sin, "cos": ca.cos, "tan": ca.tan, "atan": ca.atan, "atan2": ca.atan2,
    "tanh": ca.tanh, "exp": ca.exp, "log": ca.log, "sqrt": ca.sqrt, "abs": ca.fabs,
    "Abs": ca.fabs, "sign": ca.sign, "pi": ca.pi,
    "if_else": ca.if_else, "logic_and": ca.logic_and, "logic_or": ca.logic_or, "logic_not": ca.logic_not,
    "fmin": ca.fmin, "fmax": ca.fmax,
}


class _CasadiPrinter(LambdaPrinter):
    """Prints sign(x) as a call: the default printer emits a Python branch on x == 0,
    which has no truth value for a symbolic CasADi argument."""

    def _print_sign(self, expr):
        return f"sign({self._print(expr.args[0])})"

    # Branches and logic as CasADi calls (a Python `if`/`and` needs a truth value SX does not have).
    def _print_Piecewise(self, expr):
        (value, cond), rest = expr.args[0], expr.args[1:]
        if cond == sp.true:
            return self._print(value)
        other = self._print(sp.Piecewise(*rest)) if rest else "nan"
        return f"if_else({self._print(cond)}, {self._print(value)}, {other})"

    def _fold(self, name, args):
        out = self._print(args[0])
        for a in args[1:]:
            out = f"{name}({out}, {self._print(a)})"
        return out

    def _print_And(self, expr):
        return self._fold("logic_and", expr.args)

    def _print_Or(self, expr):
        return self._fold("logic_or", expr.args)

    def _print_Not(self, expr):
        return f"logic_not({self._print(expr.args[0])})"

    def _print_Min(self, expr):
        return self._fold("fmin", expr.args)

    def _print_Max(self, expr):
        return self._fold("fmax", expr.args)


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


def estimator_casadi(name="asmc_estimator_step"):
    """``casadi.Function`` of one online-estimator period (`derivations.slip_estimator.estimator_update`).

    Inputs ``state[7]`` (`STATE` order), ``measurement[9]`` (X_0, Y_0, theta_0, X_1, Y_1, theta_1,
    omega_L, omega_R, T), ``vehicle[2]`` (R_c, b_w), ``params[9]`` (`PARAM_NAMES`); output
    ``out[10]``: the new state and the flags accepted_p, accepted_sigma, outlier (0/1). The stages
    are built in order, as `derivations.estimator_numeric` evaluates them.
    """
    from .slip_estimator import PARAMS, STATE, UPDATE_ARGS, estimator_update  # noqa: PLC0415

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
