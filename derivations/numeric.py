"""NumPy reference of every control law, lambdified from the SymPy expressions (never retyped).

All functions broadcast over arrays, so a batch of states is one call.
"""
import hashlib
from functools import cache

import numpy as np
import sympy as sp
from sympy.printing.numpy import NumPyPrinter

from . import actuator
from .command_limits import LIMITS
from .control_law import control_law, in_pose_coordinates
from .gains import Gains
from .kanayama import KANAYAMA_GAINS
from .recovery import RECOVERY_PARAMS, kanayama_pose_law, recovery_law
from .symbols import GAINS, POSE, REFERENCE, sigma

LAW_ARGS = POSE + REFERENCE + (sigma,) + GAINS
"""Argument order of every lambdified law: pose (3), reference (5), sigma, gains (7)."""
RECOVERY_ARGS = LAW_ARGS + RECOVERY_PARAMS
"""Argument order of the recovery law: `LAW_ARGS`, then `derivations.recovery.RECOVERY_PARAMS`."""
KANAYAMA_ARGS = POSE + REFERENCE + KANAYAMA_GAINS
"""Argument order of Kanayama's law: pose (3), reference (5), K_x, K_y, K_theta."""

SINGULAR_EPS = 1e-6
"""Double-precision threshold on omega's denominator 1 + c X_e (the C code's ASMC_SINGULAR_EPS)."""


def outside_domain(omega_denominator, eps=SINGULAR_EPS):
    """True where the law must not be used: 1 + c X_e < eps, or not a number.

    Signed on purpose: beyond the singular set (1 + c X_e < 0) |X_e| still shrinks, so the
    loop must cross 1 + c X_e = 0 and omega passes through infinity (derivation report).
    """
    return ~(np.asarray(omega_denominator) >= eps)


def pose_law_expressions(variant, reaching):
    """(v, omega, omega_denominator) of a law in pose coordinates, theta_e wrapped."""
    law = control_law(variant, reaching)
    return tuple(in_pose_coordinates(e, law.frame_slip) for e in (law.v, law.omega, law.omega_denominator))


@cache
def law_sha256(variant, reaching):
    """SHA-256 (hex) of a law's expressions in pose coordinates: what a set of gains was tuned for.

    A gains file records it; code generation refuses gains whose law no longer has this hash
    (the derivation changed since tuning), so firmware never ships gains tuned for another law.

    Examples
    --------
    >>> law_sha256("exact", "tanh") == law_sha256("exact", "tanh") != law_sha256("exact", "sgn")
    True
    """
    text = "\n".join(sp.srepr(e) for e in pose_law_expressions(variant, reaching))
    return hashlib.sha256(text.encode()).hexdigest()


@cache
def control_function(variant="exact", reaching="tanh"):
    """Vectorised f(*LAW_ARGS) -> (v, omega, omega_denominator) for one law."""
    exprs = pose_law_expressions(variant, reaching)
    return sp.lambdify(LAW_ARGS, exprs, modules="numpy", cse=True)


def control(pose, reference, slip, gains, variant="exact", reaching="tanh"):
    """Evaluate a control law on a batch.

    Parameters
    ----------
    pose : array_like, shape (..., 3)
        (X_p, Y_p, theta_p).
    reference : array_like, shape (..., 5)
        (X_d, Y_d, theta_d, v_d, omega_d).
    slip : array_like, shape (...)
        Lateral slip ratio sigma the controller assumes (0 for none).
    gains : Gains or dict
        A dict is read by `Gains.from_mapping` (`UserError` on a broken constraint); to probe the
        law outside the paper's constraints, call `control_function` with the numbers.
    variant, reaching : str

    Returns
    -------
    v, omega, omega_denominator : ndarray
        Body speed command and the value omega was divided by (singular where ~0).
    """
    if not isinstance(gains, Gains):
        gains = Gains.from_mapping(gains)
    pose = np.asarray(pose, dtype=float)
    reference = np.asarray(reference, dtype=float)
    f = control_function(variant, reaching)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = f(*np.moveaxis(pose, -1, 0), *np.moveaxis(reference, -1, 0), np.asarray(slip, dtype=float),
                *gains.as_tuple())
    shape = np.broadcast_shapes(pose.shape[:-1], reference.shape[:-1], np.shape(slip))
    return tuple(np.broadcast_to(np.asarray(o, dtype=float), shape) for o in out)


@cache
def recovery_function(variant="exact", reaching="tanh"):
    """Vectorised f(*RECOVERY_ARGS) -> (v, omega, omega_denominator, blend weight lambda).

    The law of `derivations.recovery`: the sliding-mode law near the reference, Kanayama's
    near or beyond the singular set and far away, blended between; finite for every finite input.

    Examples
    --------
    >>> f = recovery_function("exact", "tanh")
    >>> bands = (0.2, 0.5, 0.25, 0.5, 1.0, 1.5)
    >>> v, w, d, lam = f(0, 0, 0, -1, 0, 0, 1, 0, 0, 1.5, 1.5, 3, 3, 1.5, 0.5, 2, 10, 64, 16, *bands)
    >>> float(d), float(lam), float(v)   # reference 1 m behind: Kanayama alone, v = 1 + 10 * (-1)
    (-1.0, 0.0, -9.0)
    """
    return sp.lambdify(RECOVERY_ARGS, recovery_law(variant, reaching), modules="numpy", cse=True)


@cache
def kanayama_function():
    """Vectorised f(*KANAYAMA_ARGS) -> (v, omega) of Kanayama's law (`derivations.kanayama`)."""
    return sp.lambdify(KANAYAMA_ARGS, kanayama_pose_law(), modules="numpy", cse=True)


@cache
def command_limit_function(name):
    """Vectorised f(*args) -> outputs of a command limit of `derivations.command_limits` (``LIMITS``).

    Every branch is evaluated (NumPy ``select``); call it under ``np.errstate(all="ignore")``.

    Examples
    --------
    >>> f = command_limit_function("turn_limit")   # omega, omega_ref, v_applied, rate, per_speed
    >>> [float(x) for x in f(0.3, 0.0, 0.5, 0.0, 0.05)]   # 0.05 rad/m at 0.5 m/s; limited
    [0.025, 1.0]
    """
    args, outputs = LIMITS[name]()
    return sp.lambdify(args, outputs, modules="numpy", printer=_WherePrinter, cse=True)


@cache
def drive_function():
    """Vectorised f(*`derivations.actuator.ARGS`) -> the wheel speed of the drive (`actuator.drive_response`).

    Examples
    --------
    >>> f = drive_function()   # command, speed, accel, lag, offset
    >>> float(f(1.0, 0.0, 2.0, 0.1, 0.3))   # rate limited: 2 /s for 0.3 s
    0.6
    """
    args, speed = actuator.drive_response()
    return sp.lambdify(args, speed, modules="numpy", printer=_WherePrinter, cse=True)


class BranchPrinting:
    """Printer mixin: Piecewise as nested ``WHERE(cond, a, b)`` calls, Min/Max as nested binary calls.

    For backends without a branch statement in an expression (NumPy's ``where``, CasADi's
    ``if_else``); the subclass names the calls.
    """

    WHERE, NAN, MIN, MAX = "numpy.where", "numpy.nan", "numpy.minimum", "numpy.maximum"

    def _print_Piecewise(self, expr):
        (value, cond), rest = expr.args[0], expr.args[1:]
        if cond == sp.true:
            return self._print(value)
        other = self._print(sp.Piecewise(*rest)) if rest else self.NAN
        return f"{self.WHERE}({self._print(cond)}, {self._print(value)}, {other})"

    def _fold(self, name, args):
        out = self._print(args[0])
        for a in args[1:]:
            out = f"{name}({out}, {self._print(a)})"
        return out

    def _print_Min(self, expr):
        return self._fold(self.MIN, expr.args)

    def _print_Max(self, expr):
        return self._fold(self.MAX, expr.args)


class _WherePrinter(BranchPrinting, NumPyPrinter):
    """``numpy.where`` for Piecewise: ``select`` costs ~50 us a call on the simulator's small
    arrays, and the command limits run once per run and step."""


SCALAR_RUNS_MAX = 32
"""Up to this many runs a staged program is evaluated run by run in plain Python floats (about 50x
faster than NumPy on one run); above, vectorised over the runs."""


def staged_functions(args, stages, outputs):
    """(vectorised, scalar) Python functions of a staged program ``[(symbol, expr), ...]`` -> outputs.

    Both print the same assignments in order (lambdify with the stages as its common
    subexpressions): the first with NumPy (``numpy.where`` for Piecewise, every branch evaluated),
    the second with ``math`` (Python conditional expressions, one branch evaluated).

    Examples
    --------
    >>> x, y = sp.symbols("x y", real=True)
    >>> vec, one = staged_functions((x,), [(y, sp.Piecewise((x, x > 0), (0, True)))], [y + 1])
    >>> [float(v) for v in vec(np.array([-2.0, 3.0]))[0]], one(3.0)[0]
    ([1.0, 4.0], 4.0)
    """
    program = lambda _: (stages, list(outputs))
    return (sp.lambdify(args, list(outputs), "numpy", printer=_WherePrinter, cse=program),
            sp.lambdify(args, list(outputs), "math", cse=program))


def _table(columns, n):
    """(n, len(columns)) floats: column j is ``columns[j]`` (a number or an (n,) array) broadcast over the
    runs (one assignment per column: a few hundred state columns a period, `numpy.stack` of broadcast views
    costs ten times more)."""
    table = np.empty((n, len(columns)))
    for j, c in enumerate(columns):
        table[:, j] = c
    return table


def evaluate_staged(functions, columns, run_ok, n_out):
    """Evaluate a staged program with ``n_out`` outputs on ``n`` runs: (outputs (n, n_out), ok (n,)).

    ``columns`` are the argument arrays of shape (n,) in argument order; only rows where ``run_ok``
    are evaluated (the others give NaN). A row whose evaluation raises an arithmetic error (the
    scalar path) or gives a non-finite output is not ok.
    """
    vectorised, scalar = functions
    n = len(run_ok)
    if n > SCALAR_RUNS_MAX:
        with np.errstate(all="ignore"):
            out = vectorised(*columns)
        rows = _table(out, n)
    else:
        rows = np.full((n, n_out), np.nan)
        table = _table(columns, n)
        for r in np.flatnonzero(run_ok):
            try:
                rows[r] = scalar(*table[r].tolist())
            except (ArithmeticError, ValueError):
                continue
    return rows, run_ok & np.all(np.isfinite(rows), axis=1)
