"""The smoothing of the tuner's copy of the loop: its widths, and the substitutions that make the
SymPy expressions of `derivations` differentiable where IPOPT needs it.

Only the tuning copy is smoothed; every reported number comes from the exact law and plant
(`verify.sim.simulate`). The law's kinks (|s|^beta, sgn s, 1 / (1 + c X_e)) go through
`smooth_expression`; the command limits (`derivations.command_limits`: ramp, turn limit) and the
wheel drive (`derivations.actuator`) through `smooth_kinks`, which replaces |x|, sgn x, max, min
and the branches of a Piecewise by smooth functions of one width.
"""
from dataclasses import dataclass

import sympy as sp


@dataclass(frozen=True)
class Smoothing:
    """Widths of the smoothing in the tuning copy (the exact law is used for every report).

    Attributes
    ----------
    abs_eps : float
        |s| -> sqrt(s^2 + eps^2) and sgn(s) -> s / sqrt(s^2 + eps^2): |s|^beta with beta < 1 has
        an infinite second derivative at s = 0, which IPOPT's exact Hessian would meet.
    den_eps : float
        1 / D -> D / (D^2 + eps^2) for D = 1 + c X_e: finite at trial points IPOPT may try inside
        the singular set; the constraint D >= den_min keeps accepted iterates well away from it.
    sat_eps : float
        Width (m/s, rad/s) of the smooth max/abs in the wheel-speed saturation, and of `smooth_kinks`
        in the ramp, the turn limit and the drive.
    drive_lag : float
        Smallest drive lag (s) of the tuning copy: a pure rate limit (``actuator.lag = 0``) gets this
        lag, which rounds its corner (with a lag the drive's response is continuously differentiable).
    """

    abs_eps: float = 1e-2
    den_eps: float = 1e-2
    sat_eps: float = 1e-2
    drive_lag: float = 1e-3


DEFAULT_SMOOTHING = Smoothing()
"""The default widths (the tuner's own are `tuning.problem.SMOOTHING`)."""


def smooth_expression(expr, denominator, smoothing):
    """``expr`` with sgn, |.| and 1/denominator replaced by their smooth versions (see `Smoothing`)."""
    eps = sp.Float(smoothing.abs_eps)
    deps = sp.Float(smoothing.den_eps)
    expr = expr.replace(sp.sign, lambda a: a / sp.sqrt(a ** 2 + eps ** 2))
    expr = expr.replace(sp.Abs, lambda a: sp.sqrt(a ** 2 + eps ** 2))
    return expr.replace(lambda e: e.is_Pow and e.base == denominator and e.exp == -1,
                        lambda e: denominator / (denominator ** 2 + deps ** 2))


def _margin(condition):
    """x with the condition true where x > 0 (a single strict or non-strict inequality)."""
    if isinstance(condition, (sp.StrictGreaterThan, sp.GreaterThan)):
        return condition.lhs - condition.rhs
    if isinstance(condition, (sp.StrictLessThan, sp.LessThan)):
        return condition.rhs - condition.lhs
    raise ValueError(f"smooth_kinks: cannot smooth the condition {condition}")


def smooth_kinks(expr, eps, only=(sp.Abs, sp.sign, sp.Max, sp.Min, sp.Piecewise)):
    """``expr`` with its kinks smoothed, width ``eps`` (in the unit of their arguments).

    |x| -> sqrt(x^2 + eps^2), sgn x -> x / sqrt(x^2 + eps^2), max(a, b) -> (a + b + |a - b|) / 2
    and min alike with that |.|, and Piecewise((A_1, c_1), ..., (B, True)) -> B + sum_i (A_i - B)
    H(c_i) with the smooth step H(x > 0) = (1 + x / sqrt(x^2 + eps^2)) / 2: exact away from the
    kinks (to O(eps^2 / x^2)), for branches that meet continuously (the command limits) and exclusive
    single-inequality conditions. ``only`` restricts the substitution to some of these kinds.

    Examples
    --------
    >>> x = sp.Symbol("x", real=True)
    >>> f = sp.lambdify(x, smooth_kinks(sp.Piecewise((1 - x, x > 1), (0, True)) + sp.Max(x, 0), 1e-6))
    >>> [round(float(f(v)), 6) for v in (-2.0, 0.5, 3.0)]   # max(x, 0) + min(0, 1 - x)
    [0.0, 0.5, 1.0]
    """
    eps = sp.Float(eps)

    def smooth_abs(a):
        return sp.sqrt(a ** 2 + eps ** 2)

    def step(margin):
        return (1 + margin / smooth_abs(margin)) / 2

    def fold(args, sign):
        out = args[0]
        for a in args[1:]:
            out = (out + a + sign * smooth_abs(out - a)) / 2
        return out

    def go(e):
        if isinstance(e, sp.Piecewise) and sp.Piecewise in only:
            *branches, (base, last) = e.args
            if last != sp.true:
                raise ValueError("smooth_kinks: a Piecewise needs a last branch for 'otherwise'")
            base = go(base)
            return base + sum(((go(v) - base) * step(go(_margin(c))) for v, c in branches), sp.Integer(0))
        if not e.args or isinstance(e, sp.Piecewise):
            return e
        args = [go(a) for a in e.args]
        kind = type(e)
        if kind not in only:
            return e.func(*args)
        if kind is sp.Abs:
            return smooth_abs(args[0])
        if kind is sp.sign:
            return args[0] / smooth_abs(args[0])
        return fold(args, 1 if kind is sp.Max else -1)

    return go(sp.sympify(expr))
