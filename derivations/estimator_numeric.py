"""NumPy reference of the online slip estimator, lambdified from `derivations.slip_estimator`.

Same contract as the generated C (``asmc_estimator_init`` / ``asmc_estimator_update``), on
batches: every function broadcasts over a leading run axis, so N simulated runs update in one
call. The state is an array of `STATE_FIELDS`; the first update only stores the pose.

Error codes (the C header's values): `OK`, `ERR_NONFINITE` (a NaN/Inf input, or a result that
overflowed), `ERR_ARGUMENT` (dt <= 0, or invalid parameters or vehicle). On an error the state
is left unchanged and the estimate returned is the last good one (zero slip before any).
"""
from functools import cache

import numpy as np
import sympy as sp

from . import slip_estimator
from .estimator_params import DEFAULT_ESTIMATOR, EstimatorParams
from .slip_estimator import PARAM_NAMES, STATE_NAMES, UPDATE_ARGS

OK, ERR_NONFINITE, ERR_ARGUMENT = 0, -1, -4
STATE_FIELDS = STATE_NAMES + ("x_prev", "y_prev", "theta_prev", "has_prev")
"""Columns of the estimator state (the C struct's fields in this order)."""


@cache
def _stage_functions():
    """[(symbol name, argument names, f)] evaluating the update stage by stage."""
    stages, outputs = slip_estimator.estimator_update()
    out = []
    for sym, expr in stages:
        syms = sorted(expr.free_symbols, key=str)
        out.append((str(sym), tuple(str(s) for s in syms), sp.lambdify(syms, expr, "numpy")))
    return out, tuple(str(o) for o in outputs)


def _params_array(params, n):
    """(n, len(fields)) array of parameters from one `EstimatorParams` or a sequence of them."""
    if isinstance(params, EstimatorParams):
        return np.broadcast_to(np.array(params.as_tuple(), dtype=float), (n, len(EstimatorParams.model_fields)))
    return np.array([p.as_tuple() for p in params], dtype=float).reshape(n, -1)


def _params_valid(params):
    """Per-run validity of a parameter array (the checks of `EstimatorParams.problems`)."""
    names = list(EstimatorParams.model_fields)
    q = {k: params[:, j] for j, k in enumerate(names)}
    ok = np.all(np.isfinite(params), axis=1)
    with np.errstate(invalid="ignore"):
        ok &= (q["lambda_sigma"] > 0) & (q["lambda_sigma"] <= 1) & (q["lambda_p"] > 0) & (q["lambda_p"] <= 1)
        for k in ("v_min", "gate_position", "gate_heading", "cov_max", "sigma_max", "P0_sigma", "P0_p"):
            ok &= q[k] > 0
        ok &= (q["i_min"] < q["i_max"]) & (q["i_max"] < 1)
        ok &= (q["P0_sigma"] <= q["cov_max"]) & (q["P0_p"] <= q["cov_max"]) & (np.abs(q["sigma0"]) <= q["sigma_max"])
        for k in ("i_left0", "i_right0"):
            ok &= (q[k] >= q["i_min"]) & (q[k] <= q["i_max"])
    return ok


def _vehicle_valid(vehicle):
    r, b = vehicle
    with np.errstate(invalid="ignore"):
        return np.isfinite(r) & np.isfinite(b) & (r > 0) & (b > 0)


def estimate_of(state):
    """(sigma, i_L, i_R) arrays held in a state array."""
    state = np.asarray(state, dtype=float)
    return state[..., 0], 1 - state[..., 2], 1 - state[..., 3]


def estimator_init(params=DEFAULT_ESTIMATOR, vehicle=(0.3, 1.0), n=1):
    """Initial state of ``n`` estimators.

    Parameters
    ----------
    params : EstimatorParams or sequence of them (one per run)
    vehicle : (wheel_radius, track_width), floats or arrays of shape (n,)
    n : int

    Returns
    -------
    code : ndarray of int, shape (n,)
        `OK`, or `ERR_ARGUMENT` for invalid parameters or vehicle (state then all zero: zero slip).
    state : ndarray, shape (n, len(STATE_FIELDS))

    Examples
    --------
    >>> code, state = estimator_init()
    >>> int(code[0]), estimate_of(state)[0].tolist()
    (0, [0.0])
    """
    q = _params_array(params, n)
    names = list(EstimatorParams.model_fields)
    p = {k: q[:, j] for j, k in enumerate(names)}
    ok = _params_valid(q) & np.broadcast_to(_vehicle_valid(tuple(np.asarray(v, float) for v in vehicle)), (n,))
    state = np.zeros((n, len(STATE_FIELDS)))
    state[:, 0] = p["sigma0"]
    state[:, 1] = p["P0_sigma"]
    state[:, 2] = 1 - p["i_left0"]
    state[:, 3] = 1 - p["i_right0"]
    state[:, 4] = p["P0_p"]
    state[:, 6] = p["P0_p"]
    state[~ok] = 0.0
    state[~ok, 2:4] = 1.0
    return np.where(ok, OK, ERR_ARGUMENT), state


def estimator_update(state, pose, wheels, dt, params=DEFAULT_ESTIMATOR, vehicle=(0.3, 1.0)):
    """One period of ``n`` estimators (the C ``asmc_estimator_update``), vectorised.

    Parameters
    ----------
    state : ndarray, shape (n, len(STATE_FIELDS))
        From `estimator_init` or a previous update (not modified).
    pose : array_like, shape (n, 3)
        Pose measured now (x, y, theta).
    wheels : array_like, shape (n, 2)
        Wheel angular speeds (left, right, rad/s) held during the period that just ended.
    dt : float or array_like, shape (n,)
        Length of that period (s).
    params : EstimatorParams or sequence of them
    vehicle : (wheel_radius, track_width)

    Returns
    -------
    code : ndarray of int, shape (n,)
    state : ndarray
        The new state (rows with an error: the old one).
    estimate : tuple of ndarray
        (sigma, i_L, i_R) after the update (the last good estimate on an error).
    flags : dict of ndarray
        ``accepted_p``, ``accepted_sigma``, ``outlier`` (0/1) of this period.

    Examples
    --------
    >>> _, s = estimator_init()
    >>> code, s, est, _ = estimator_update(s, [[0.0, 0.0, 0.0]], [[3.0, 3.0]], 0.01)
    >>> int(code[0])  # the first call stores the pose
    0
    """
    state = np.asarray(state, dtype=float)
    n = state.shape[0]
    pose = np.broadcast_to(np.asarray(pose, dtype=float), (n, 3))
    wheels = np.broadcast_to(np.asarray(wheels, dtype=float), (n, 2))
    dt = np.broadcast_to(np.asarray(dt, dtype=float), (n,))
    radius, track = (np.broadcast_to(np.asarray(v, dtype=float), (n,)) for v in vehicle)
    q = _params_array(params, n)
    with np.errstate(invalid="ignore"):
        finite = np.all(np.isfinite(pose), axis=1) & np.all(np.isfinite(wheels), axis=1) & np.isfinite(dt)
        argument_ok = (dt > 0) & _params_valid(q) & _vehicle_valid((radius, track))
    code = np.where(~finite, ERR_NONFINITE, np.where(~argument_ok, ERR_ARGUMENT, OK))
    first = state[:, 10] == 0
    values = {str(s): state[:, j] for j, s in enumerate(UPDATE_ARGS[:7])}
    values.update({"X_0": state[:, 7], "Y_0": state[:, 8], "theta_0": state[:, 9],
                   "X_1": pose[:, 0], "Y_1": pose[:, 1], "theta_1": pose[:, 2],
                   "omega_L": wheels[:, 0], "omega_R": wheels[:, 1], "T": dt, "R_c": radius, "b_w": track})
    values.update({name: q[:, j] for j, name in enumerate(PARAM_NAMES)})
    stages, outputs = _stage_functions()
    with np.errstate(all="ignore"):
        for name, args, f in stages:
            values[name] = np.broadcast_to(np.asarray(f(*(values[a] for a in args)), dtype=float), (n,))
    new = state.copy()
    upd = np.stack([values[o] for o in outputs[:7]], axis=1)
    code = np.where((code == OK) & ~first & ~np.all(np.isfinite(upd), axis=1), ERR_NONFINITE, code)
    good = code == OK
    step = good & ~first
    new[step, :7] = upd[step]
    new[good, 7:10] = pose[good]
    new[good, 10] = 1.0
    flags = {k: np.where(step, values[k], 0.0) for k in outputs[7:]}
    return code, new, estimate_of(new), flags
