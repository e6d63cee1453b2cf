"""Two pieces of the per-period field loop: the look-ahead gain schedule and
the start-up aid rule, as SymPy expressions with their NumPy reference.

Look-ahead schedule (stage ``lookahead`` of `derivations.period_loop`)
----------------------------------------------------------------------
The surface s_2 = theta_e + c Y_e steers the point 1/c ahead of the pose point. The slip model's yaw
share x_eff (`derivations.slope_model.yaw_share`) moves the pose point sideways by x_eff omega, so
the point that a yaw correction moves the right way first is 1/c + x_eff ahead. Where x_eff < 0
(a skid-steer whose ICR lies ahead of the pose point, nose downhill) that look-ahead shrinks and
can turn negative: a yaw correction then first pushes the pose point the wrong way (a
non-minimum-phase lateral response; the 0.6 Hz bursts on the sloped circle). Each period::

    c_k = 1 / max(1/c0 - x_eff, 1/c0)

so 1/c_k + x_eff >= 1/c0 and 0 < c_k <= c0 (`check_lookahead`: proved); the firmware's
``asmc_lookahead_gain`` is generated from `lookahead_gain` (`derivations.to_casadi.lookahead_casadi`).
What is *not* proved: the Lyapunov results of the derivation report assume a constant c; with c_k varying the surface
changes each period (s_2 gains (c_k - c_{k-1}) Y_e), and no Lyapunov statement covers that. It
is a measured fix (on the physics plant the oscillation is gone at the shipped k2).

Aid rule (stage ``aid_rule``, before the law)
---------------------------------------------
The start-up aids (turn limit, ramp: `derivations.command_limits`) help a standing start on a slope
and break a rolling circle. A two-state machine (engaged / released) decides, per period::

    first call   : engaged = both applied wheel surface speeds below v_rest (a standing start)
    engaged      : held += dt while the position error < e_track and no aid clipped the command
                   last period (otherwise held = 0); released once held >= t_hold
    released     : stays released for the rest of the run

They are start-up aids only, never engaged again on a large position error: engaged there, a turn
limit that clips every correction keeps itself engaged and the robot leaves the path (measured on the
physics plant, peak off-path in the steady state: a 60 kg robot with a 0.55 m track on a 12 deg slope,
20 Hz, naive prior, re-engaged beyond 0.3 m: 6.7 m; start-up only: 0.21 m; uncompensated 0.37 m).

While engaged: turn limit (turn_rate, turn_per_speed) and ramp accel_limit = max(accel,
ref_margin a_ref), a_ref the reference's own wheel-surface acceleration |dv_d| + |d omega_d| b_eff/2
per dt, so the ramp never out-runs a reference that itself starts from rest.
"""
import math
from dataclasses import dataclass
from functools import cache

import numpy as np
import sympy as sp

from .numeric import evaluate_staged, staged_functions
from .parameters import ParameterSet
from .symbols import R_c, X_d, X_p, Y_d, Y_p, omega_d, omega_L, omega_R, v_d

x_eff, c_0 = sp.symbols("x_eff c_0", real=True)
LOOKAHEAD_ARGS = (c_0, x_eff)
"""Argument order of the look-ahead schedule (`lookahead_gain_numeric`, the generated ``asmc_lookahead_gain``)."""


def lookahead_gain(c0=c_0, yaw_share=x_eff):
    """c_k = 1 / max(1/c0 - x_eff, 1/c0): the surface gain that keeps 1/c_k + x_eff >= 1/c0.

    Examples
    --------
    >>> float(lookahead_gain(5, -0.2)), float(lookahead_gain(5, 0.3))
    (2.5, 5.0)
    """
    return 1 / sp.Max(1 / c0 - yaw_share, 1 / c0)


def check_lookahead():
    """{claim: residual} of the schedule, by the two cases of the max (each residual 0 when it holds)."""
    c0 = sp.Symbol("c_0", positive=True)
    neg, pos = sp.Symbol("q", positive=True), sp.Symbol("q", nonnegative=True)
    ahead = lambda x: 1 / lookahead_gain(c0, x) + x  # the controlled point's look-ahead
    return {
        "x_eff = -q < 0: c_k = 1/(1/c0 + q) and 1/c_k + x_eff = 1/c0":
            sp.simplify(lookahead_gain(c0, -neg) - 1 / (1 / c0 + neg)) + sp.simplify(ahead(-neg) - 1 / c0),
        "x_eff = q >= 0: c_k = c0 and 1/c_k + x_eff = 1/c0 + q >= 1/c0":
            sp.simplify(lookahead_gain(c0, pos) - c0) + sp.simplify(ahead(pos) - 1 / c0 - pos),
        "0 < c_k <= c0 (c_k = c0 / (1 + c0 max(-x_eff, 0)))":
            sp.simplify(lookahead_gain(c0, -neg) - c0 / (1 + c0 * neg)),
    }


# ---------------------------------------------------------------------------------------------
# Aid rule

AID_STATE_NAMES = ("started", "engaged", "held", "vd_prev", "wd_prev")
"""State of the aid rule (the future C struct's fields, in order)."""
AID_PARAM_NAMES = ("turn_rate", "turn_per_speed", "accel", "ref_margin", "v_rest", "e_track", "t_hold")
AID_OUTPUT_NAMES = ("engaged", "turn_rate", "turn_per_speed", "accel_limit")
b_eff, binding, dt = sp.symbols("b_eff binding dt", real=True)
AID_STATE = tuple(sp.Symbol(n, real=True) for n in AID_STATE_NAMES)
AID_PARAMS = tuple(sp.Symbol(n, real=True) for n in AID_PARAM_NAMES)
AID_INPUTS = (X_p, Y_p, X_d, Y_d, v_d, omega_d, omega_L, omega_R, R_c, b_eff, binding, dt)
AID_ARGS = AID_STATE + AID_INPUTS + AID_PARAMS
"""Argument order of the staged aid rule: state, inputs (measured X, Y; reference X_d, Y_d, v_d,
omega_d; the wheels applied over the last period; R_c; the effective track b chi; binding = 1 when
an aid clipped the command last period; dt), parameters."""


def aid_rule_update():
    """One period of the aid rule as ordered assignments and outputs (new state, then `AID_OUTPUT_NAMES`)."""
    st, p = dict(zip(AID_STATE_NAMES, AID_STATE)), dict(zip(AID_PARAM_NAMES, AID_PARAMS))
    stages = []

    def let(name, expr):
        sym = sp.Symbol(name, real=True)
        stages.append((sym, expr))
        return sym

    def pw(cond, a, b):
        return sp.Piecewise((a, cond), (b, True))

    first = st["started"] < 0.5
    rest = sp.And(sp.Abs(R_c * omega_L) < p["v_rest"], sp.Abs(R_c * omega_R) < p["v_rest"])
    eng0 = let("engaged_0", pw(first, pw(rest, 1, 0), st["engaged"])) > 0.5
    err = let("position_error", sp.sqrt((X_d - X_p) ** 2 + (Y_d - Y_p) ** 2))
    tracking = sp.And(err < p["e_track"], binding < 0.5)
    held1 = let("held_1", pw(eng0, pw(tracking, st["held"] + dt, 0), st["held"]))
    let("engaged_new", pw(eng0, pw(sp.And(tracking, held1 >= p["t_hold"]), 0, 1), 0))
    let("held_new", held1)
    a_ref = let("a_ref", pw(first, 0, (sp.Abs(v_d - st["vd_prev"]) + sp.Abs(omega_d - st["wd_prev"]) * b_eff / 2) / dt))
    let("accel_limit", sp.Max(p["accel"], p["ref_margin"] * a_ref))
    let("started_new", sp.Integer(1))
    let("vd_prev_new", v_d)
    let("wd_prev_new", omega_d)
    new = [sp.Symbol(f"{k}_new", real=True) for k in AID_STATE_NAMES]
    return stages, new + [new[1], p["turn_rate"], p["turn_per_speed"], sp.Symbol("accel_limit", real=True)]


@dataclass(frozen=True)
class AidRuleParams(ParameterSet):
    """Parameters of the aid rule (`AID_PARAM_NAMES` order).

    Attributes
    ----------
    turn_rate, turn_per_speed : float
        Turn limit while engaged: |omega - omega_d| <= turn_rate + turn_per_speed |v| (rad/s, rad/m).
    accel, ref_margin : float
        Ramp while engaged: accel_limit = max(accel, ref_margin x the reference's wheel acceleration).
    v_rest : float
        A first call with both wheel surface speeds below this (m/s) is a standing start.
    e_track : float
        Release only below this position error (m) ...
    t_hold : float
        ... held for t_hold (s) with neither aid clipping the command.
    """

    WHERE = "aid rule"

    turn_rate: float = 0.0
    turn_per_speed: float = 0.05
    accel: float = 0.5
    ref_margin: float = 2.0
    v_rest: float = 0.05
    e_track: float = 0.05
    t_hold: float = 2.0

    def problems(self):
        """List of what is invalid (empty when usable)."""
        v = dict(zip(AID_PARAM_NAMES, self.as_tuple()))
        out = [f"{k}={x} is not finite" for k, x in v.items() if not math.isfinite(x)]
        if out:
            return out
        out += [f"{k}={v[k]:g} must be >= 0" for k in ("turn_rate", "turn_per_speed", "t_hold") if v[k] < 0]
        out += [f"{k}={v[k]:g} must be > 0" for k in ("accel", "ref_margin", "v_rest", "e_track")
                if not v[k] > 0]
        return out



DEFAULT_AIDS = AidRuleParams()


@cache
def _aid_functions():
    stages, outputs = aid_rule_update()
    return staged_functions(AID_ARGS, stages, outputs)


@cache
def lookahead_gain_numeric():
    """NumPy f(c0, x_eff) -> c_k (broadcasting)."""
    from .numeric import _WherePrinter

    return sp.lambdify(LOOKAHEAD_ARGS, lookahead_gain(), "numpy", printer=_WherePrinter)


def aid_init(n=1):
    """Initial state of ``n`` aid rules (not started)."""
    return np.zeros((n, len(AID_STATE_NAMES)))


def aid_update(state, measured, reference, wheels, wheel_radius, track, binding_last, dt, params=DEFAULT_AIDS):
    """One period of ``n`` aid rules.

    Parameters
    ----------
    state : ndarray (n, 5)
    measured : array_like (n, 2 or 3)
        Measured pose (X, Y[, theta]).
    reference : array_like (n, 5)
        (X_d, Y_d, theta_d, v_d, omega_d).
    wheels : array_like (n, 2)
        Wheel angular speeds applied over the last period (rad/s).
    wheel_radius, track : float or (n,)
        R_c and the effective track b chi (m).
    binding_last : array_like (n,)
        1 where the turn limit or the ramp clipped the command last period.
    dt : float or (n,)

    Returns
    -------
    code : ndarray of int
        0, -1 (non-finite input) or -4 (dt <= 0 or invalid parameters); state unchanged on an error.
    state : ndarray
    out : dict of ndarray
        ``engaged`` (0/1), ``turn_rate``, ``turn_per_speed``, ``accel_limit`` (the aids to apply when engaged).

    Examples
    --------
    >>> s = aid_init()
    >>> code, s, out = aid_update(s, [[0, 0]], [[0, 0, 0, 0.0, 0.0]], [[0.0, 0.0]], 0.3, 2.0, [0], 0.01)
    >>> int(code[0]), int(out["engaged"][0])   # a standing start engages the aids
    (0, 1)
    """
    state = np.asarray(state, dtype=float)
    n = state.shape[0]
    cols = lambda x, w: np.broadcast_to(np.asarray(x, dtype=float), (n, w)).T
    measured = np.broadcast_to(np.asarray(measured, dtype=float), (n, np.shape(measured)[-1]))[:, :2]
    reference = np.broadcast_to(np.asarray(reference, dtype=float), (n, 5))
    inputs = [*measured.T, reference[:, 0], reference[:, 1], reference[:, 3], reference[:, 4], *cols(wheels, 2),
              *cols(wheel_radius, 1), *cols(track, 1), *cols(binding_last, 1), *cols(dt, 1)]
    ok_params = not params.problems()
    with np.errstate(invalid="ignore"):
        finite = np.all(np.isfinite(np.stack(inputs, axis=1)), axis=1)
        argument = (inputs[-1] > 0) & ok_params & (inputs[8] > 0)
    code = np.where(~finite, -1, np.where(~argument, -4, 0))
    columns = [*state.T, *inputs, *(np.full(n, v) for v in params.as_tuple())]
    ns = len(AID_STATE_NAMES)
    rows, fine = evaluate_staged(_aid_functions(), columns, code == 0, ns + len(AID_OUTPUT_NAMES))
    code = np.where((code == 0) & ~fine, -1, code)
    good = code == 0
    new = state.copy()
    new[good] = rows[good, :ns]
    last = {"engaged": state[:, 1], "turn_rate": np.full(n, params.turn_rate),
            "turn_per_speed": np.full(n, params.turn_per_speed), "accel_limit": np.full(n, params.accel)}
    out = {k: np.where(good, rows[:, ns + j], last[k]) for j, k in enumerate(AID_OUTPUT_NAMES)}
    return code, new, out


def lookahead_lines():
    """Report lines of the look-ahead schedule (claims and residuals)."""
    L = ["### Look-ahead gain schedule (`derivations/field_loop.py`)\n",
         f"$$\nc_k = {sp.latex(lookahead_gain())}\n$$\n",
         "$x_{eff}$ is the slip model's yaw share (the pose point moves sideways by $x_{eff}\\omega$), so the point "
         "a yaw correction moves the right way first lies $1/c + x_{eff}$ ahead; where $x_{eff} < 0$ (the ICR ahead "
         "of the pose point) that look-ahead shrinks, and below zero the lateral response is non-minimum-phase. The "
         "schedule keeps $1/c_k + x_{eff} \\ge 1/c_0$; $c$ only ever decreases.\n",
         "| claim | residual |", "|---|---|"]
    L += [f"| {k} | ${sp.latex(v)}$ |" for k, v in check_lookahead().items()]
    L += ["", "**Not proved:** the Lyapunov results above assume a constant $c$. With $c_k$ varying, $s_2$ changes "
          "by $(c_k - c_{k-1})Y_e$ each period, which no statement here covers; the schedule is a measured fix "
          "(on the physics plant it removes the 0.6 Hz oscillation on the sloped circle at the shipped $k_2$).\n"]
    return L

