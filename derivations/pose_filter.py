"""The pose filter of the field loop: odometry on the slip estimate, corrected by a share of each measured pose.

Why: on the physics plant a 10 deg circle with 2 mm / 0.2 deg pose noise is 16.4 mm off its path with the
field loop, and 7.8 mm when the law alone is handed the true pose (the estimator still fed the noisy one);
with the true pose fed to the estimator and the noisy one to the law it is 17.5 mm. The noise reaches the
path through the law, so the law gets a filtered pose, and the estimator keeps the raw one.

Each period (stage ``pose_filter``, after the slip estimate, before the law)::

    predict : (v, omega) = Eq. 8 with this period's i_L, i_R on the effective track b_eff = chi b_w, from the
              wheels applied over the period that just ended; the pose moved by Eq. 11 integrated over dt
              with v, omega, sigma held (`derivations.slip_estimator.closed_form_displacement`, sinc form)
    correct : x = x_pred + L_p (X_m - x_pred),  y likewise,  theta = theta_pred + L_h wrap(theta_m - theta_pred)
    first call (ready = 0): the measured pose

so with L_p = L_h = 1 the filter hands the law the measured pose (`check_pose_filter`: proved), and with the
model exact and white measurement noise of variance r each channel's error e_k = (1 - L) e_{k-1} + L n_k has
the stationary variance L r / (2 - L) (proved): L = 0.2 keeps a third of the noise's standard deviation. What
the gains cost is the model's error: a prediction error d per period leaves a steady offset d (1 - L) / L.
"""
import math
from dataclasses import dataclass
from functools import cache

import numpy as np
import sympy as sp

from .kinematics import wheel_to_body
from .numeric import evaluate_staged, staged_functions
from .parameters import ParameterSet
from .slip_estimator import T, closed_form_displacement, sinc, theta_0
from .symbols import R_c, b_w, i_L, i_R, omega_L, omega_R, sigma

POSE_FILTER_STATE_NAMES = ("x", "y", "theta", "ready")
"""State of the pose filter (the C struct ``asmc_pose_filter_state``'s fields, in order)."""
POSE_FILTER_PARAM_NAMES = ("position_gain", "heading_gain")
POSE_FILTER_OUTPUT_NAMES = ("x", "y", "theta")
X_m, Y_m, theta_m = sp.symbols("X_m Y_m theta_m", real=True)
b_eff, dt = sp.symbols("b_eff dt", real=True)
POSE_FILTER_STATE = tuple(sp.Symbol(n + "_hat", real=True) for n in POSE_FILTER_STATE_NAMES)
POSE_FILTER_PARAMS = tuple(sp.Symbol(n, real=True) for n in POSE_FILTER_PARAM_NAMES)
POSE_FILTER_INPUTS = (X_m, Y_m, theta_m, omega_L, omega_R, sigma, i_L, i_R, R_c, b_eff, dt)
POSE_FILTER_ARGS = POSE_FILTER_STATE + POSE_FILTER_INPUTS + POSE_FILTER_PARAMS
"""Argument order of the staged filter: state, inputs (the pose measured now; the wheels applied over the last
period; this period's sigma, i_L, i_R; R_c; the effective track b chi; dt), parameters."""


def wrap(angle):
    """The angle in (-pi, pi] (atan2 form, which NumPy, CasADi and C evaluate alike)."""
    return sp.atan2(sp.sin(angle), sp.cos(angle))


def predicted_pose(state=POSE_FILTER_STATE[:3]):
    """(x, y, theta) one period on from ``state``: Eq. 8 on b_eff, then Eq. 11 integrated with v, omega, sigma held."""
    v, w = (e.subs(b_w, b_eff) for e in wheel_to_body(omega_L, omega_R, i_L, i_R))
    dx, dy, dth = closed_form_displacement(v, w, sigma, chord=sinc(w * T / 2))
    at = {theta_0: state[2], T: dt}
    return state[0] + dx.subs(at), state[1] + dy.subs(at), state[2] + dth.subs(at)


def pose_filter_update():
    """One period as ordered assignments and outputs (new state, then `POSE_FILTER_OUTPUT_NAMES`)."""
    st, p = dict(zip(POSE_FILTER_STATE_NAMES, POSE_FILTER_STATE)), dict(zip(POSE_FILTER_PARAM_NAMES,
                                                                            POSE_FILTER_PARAMS))
    stages = []

    def let(name, expr):
        sym = sp.Symbol(name, real=True)
        stages.append((sym, expr))
        return sym

    first = st["ready"] < 0.5
    xp, yp, hp = (let(f"{n}_pred", e) for n, e in zip(("x", "y", "theta"), predicted_pose()))
    gain_p, gain_h = p["position_gain"], p["heading_gain"]
    # gain 1 is the measured pose exactly, not x_pred + (X_m - x_pred) rounded
    measured_p, measured_h = sp.Or(first, gain_p >= 1), sp.Or(first, gain_h >= 1)
    new = (let("x_new", sp.Piecewise((X_m, measured_p), (xp + gain_p * (X_m - xp), True))),
           let("y_new", sp.Piecewise((Y_m, measured_p), (yp + gain_p * (Y_m - yp), True))),
           let("theta_new", sp.Piecewise((theta_m, measured_h), (hp + gain_h * wrap(theta_m - hp), True))))
    return stages, [*new, sp.Integer(1), *new]


def check_pose_filter():
    """{claim: residual} of the filter (each residual 0 when the claim holds)."""
    stages, outputs = pose_filter_update()
    ready = {POSE_FILTER_STATE[3]: 1}

    def expand(expr, subs):
        for sym, e in reversed(stages):
            expr = expr.subs(sym, e)
        return expr.subs(subs)

    gp, gh = POSE_FILTER_PARAMS
    delta = sp.Symbol("delta", real=True)  # theta_m - theta_pred, in (-pi, pi)
    x_new, y_new, th_new = (expand(outputs[i], {**ready}) for i in range(3))
    pred = predicted_pose()
    correction = lambda e: e.args[1][0] if isinstance(e, sp.Piecewise) else e  # the gain < 1 branch
    heading_at_one = (correction(th_new).subs({gh: 1, theta_m: pred[2] + delta}).replace(sp.atan2, lambda s, c: delta)
                      - (pred[2] + delta))
    L, r, V = sp.symbols("L r V", positive=True)
    stationary = sp.solve(sp.Eq(V, (1 - L) ** 2 * V + L ** 2 * r), V)[0]
    return {
        "L_p = L_h = 1: the law gets the measured pose (exactly; the correction branch at 1 is it too, theta "
        "while abs(theta_m - theta_pred) < pi)":
            sp.simplify(x_new.subs(gp, 1) - X_m) + sp.simplify(y_new.subs(gp, 1) - Y_m)
            + sp.simplify(th_new.subs(gh, 1) - theta_m)
            + sp.simplify(correction(x_new).subs(gp, 1) - X_m) + sp.simplify(heading_at_one),
        "a measurement equal to the prediction is passed through unchanged, for any gains":
            sp.simplify(x_new.subs(X_m, pred[0]) - pred[0]) + sp.simplify(y_new.subs(Y_m, pred[1]) - pred[1]),
        "first call: the measured pose": sum(sp.simplify(expand(outputs[i], {POSE_FILTER_STATE[3]: 0}) - m)
                                             for i, m in enumerate((X_m, Y_m, theta_m))),
        "white noise of variance r, exact model: stationary error variance L r / (2 - L)":
            sp.simplify(stationary - L * r / (2 - L)),
    }


@dataclass(frozen=True)
class PoseFilterParams(ParameterSet):
    """Gains of the pose filter (`POSE_FILTER_PARAM_NAMES` order).

    Attributes
    ----------
    position_gain, heading_gain : float
        Share of each period's measured position / heading error the filtered pose takes, in (0, 1]
        (1: the measured pose, no filtering).
    """

    WHERE = "pose filter"

    position_gain: float = 1.0
    heading_gain: float = 1.0

    def problems(self):
        """List of what is invalid (empty when usable)."""
        return [f"{k}={x:g} must be in (0, 1]" for k, x in zip(POSE_FILTER_PARAM_NAMES, self.as_tuple())
                if not (math.isfinite(x) and 0 < x <= 1)]


NO_FILTER = PoseFilterParams()


@cache
def _functions():
    stages, outputs = pose_filter_update()
    return staged_functions(POSE_FILTER_ARGS, stages, outputs)


def pose_filter_init(n=1):
    """Initial state of ``n`` pose filters (not ready: the first update returns the measured pose)."""
    return np.zeros((n, len(POSE_FILTER_STATE_NAMES)))


def pose_filter_step(state, measured, wheels, slip, wheel_radius, track, dt, params=NO_FILTER):
    """One period of ``n`` pose filters (the NumPy reference of ``asmc_pose_filter_update``).

    Parameters
    ----------
    state : ndarray (n, 4)
    measured : array_like (n, 3)
        The pose measured now (X, Y, theta).
    wheels : array_like (n, 2)
        Wheel angular speeds applied over the last period (rad/s).
    slip : array_like (n, 3)
        This period's (sigma, i_L, i_R).
    wheel_radius, track : float or (n,)
        R_c and the effective track b chi (m).
    dt : float or (n,)
    params : PoseFilterParams

    Returns
    -------
    code : ndarray of int
        0, -1 (non-finite input) or -4 (dt, wheel radius or track <= 0, or invalid gains); state unchanged
        and the last filtered pose out on an error.
    state : ndarray (n, 4)
    pose : ndarray (n, 3)
        The filtered pose the law gets.

    Examples
    --------
    >>> s = pose_filter_init()
    >>> code, s, pose = pose_filter_step(s, [[1.0, 2.0, 0.5]], [[0, 0]], [[0, 0, 0]], 0.3, 1.0, 0.01)
    >>> int(code[0]), pose.tolist()   # the first call takes the measured pose
    (0, [[1.0, 2.0, 0.5]])
    >>> half = PoseFilterParams(0.5, 0.5)
    >>> code, s, pose = pose_filter_step(s, [[1.02, 2.0, 0.5]], [[0, 0]], [[0, 0, 0]], 0.3, 1.0, 0.01, half)
    >>> [round(float(v), 12) for v in pose[0]]   # at rest the prediction stays: half of the 2 cm step
    [1.01, 2.0, 0.5]
    """
    state = np.asarray(state, dtype=float)
    n = state.shape[0]
    cols = lambda x, w: np.broadcast_to(np.asarray(x, dtype=float), (n, w)).T
    inputs = [*cols(measured, 3), *cols(wheels, 2), *cols(slip, 3), *cols(wheel_radius, 1), *cols(track, 1),
              *cols(dt, 1)]
    with np.errstate(invalid="ignore"):
        finite = np.all(np.isfinite(np.stack(inputs, axis=1)), axis=1)
        argument = (inputs[8] > 0) & (inputs[9] > 0) & (inputs[10] > 0) & (not params.problems())
    code = np.where(~finite, -1, np.where(~argument, -4, 0))
    columns = [*state.T, *inputs, *(np.full(n, v) for v in params.as_tuple())]
    ns = len(POSE_FILTER_STATE_NAMES)
    rows, fine = evaluate_staged(_functions(), columns, code == 0, ns + len(POSE_FILTER_OUTPUT_NAMES))
    code = np.where((code == 0) & ~fine, -1, code)
    good = code == 0
    new = np.where(good[:, None], rows[:, :ns], state)
    return code, new, np.where(good[:, None], rows[:, ns:], state[:, :3])


def report_lines():
    """Report lines of the pose filter (claims and residuals)."""
    L = ["### Pose filter (`derivations/pose_filter.py`)\n",
         "Odometry on this period's slip estimate (Eq. 8 on the effective track, Eq. 11 integrated over the "
         "period), corrected by the shares $L_p$, $L_h$ of the measured pose's error; the law gets the filtered "
         "pose, the estimator the measured one.\n",
         "| claim | residual |", "|---|---|"]
    L += [f"| {k} | ${sp.latex(v)}$ |" for k, v in check_pose_filter().items()]
    return L + [""]
