"""NumPy reference of the slope-model estimator (`derivations.slope_estimator`), batched over runs.

The staged update is lambdified once into one function that evaluates the stages in order (the
same assignments CasADi and C evaluate). Every function broadcasts over a leading run axis.

Conventions (those of `derivations.estimator_numeric` and the C estimator): `OK`; `ERR_NONFINITE`
for a NaN/Inf input or a result that overflowed; `ERR_ARGUMENT` for a missing input (the C NULL),
dt <= 0, invalid parameters or vehicle, or a state without a successful init; `ERR_GRAVITY` for a
gravity vector whose length is more than ``gravity_tolerance`` from 1. On an error the state is left
unchanged and the estimate returned is the last good one (the prior model before any).

Priors: `PHYSICS_PRIOR` / `PHYSICS_PRIOR_STD` are the project physics robot's, fitted on its
open-loop calibration drives only (constant wheel speeds from rest, 0/10/15 deg, 0.5-1.5 m/s,
0-0.75 rad/s, by least squares on the per-period motion); sigma_0 and a_s are held at 0
there (std 0: that robot's soft contact creeps, it has no cornering stiffness or built-in drift).
`NAIVE_PRIOR` is what a user knows without a log: no slip, a skid-steer track of 1.5 b
(a Clearpath-like multiplier), with `NAIVE_PRIOR_STD`, which lets a_s (cornering stiffness) adapt too
but holds sigma_0: on a circle -sigma_0 v and the yaw share's a_c v omega are one direction, so a free
sigma_0 moves x_eff, which the look-ahead schedule uses (physics plant, 10 deg circle: 69 mm a lap
with sigma_0 free, 6 mm held). Free it only for a robot known to drift on level ground, with paths
that change speed and turn rate.
"""
import math
from dataclasses import dataclass, replace
from functools import cache

import numpy as np

from common.errors import UserError

from . import slope_estimator as se
from .numeric import evaluate_staged, staged_functions
from .parameters import ParameterSet
from .slip_model import CHI_MAX, CHI_MIN, CREEP_V0, SIGMA_MAX
from .slope_model import COEFFICIENT_NAMES, I_BOUND, V_FLOOR, evaluate_numeric

OK, ERR_NONFINITE, ERR_ARGUMENT, ERR_GRAVITY = 0, -1, -4, -5

PHYSICS_PRIOR = {"sigma_0": 0.0, "a_s": 0.0, "a_g": 0.14515588838000826, "a_c": -0.08696006672826084,
                 "a_x": -0.8969944606328534, "a_w": 2.484328813521176, "a_cc": -0.1422074908343447,
                 "k_0": 0.557726572119863, "k_y": -0.4397644697173555, "k_w": -0.11026813998705165,
                 "k_yw": -0.3113986338292982, "i_0": -0.0011, "i_x": -0.15}
PHYSICS_PRIOR_STD = {"sigma_0": 0.0, "a_s": 0.0, "a_g": 0.05, "a_c": 0.05, "a_x": 0.3, "a_w": 1.0, "a_cc": 0.1,
                     "k_0": 0.1, "k_y": 0.2, "k_w": 0.1, "k_yw": 0.3, "i_0": 0.02, "i_x": 0.1}
NAIVE_PRIOR = {k: 0.0 for k in COEFFICIENT_NAMES} | {"k_0": 1 / 1.5}
NAIVE_PRIOR_STD = PHYSICS_PRIOR_STD | {"a_s": 0.05}


def _ordered(mapping, where):
    extra = sorted(set(mapping) - set(COEFFICIENT_NAMES))
    missing = [k for k in COEFFICIENT_NAMES if k not in mapping]
    if extra or missing:
        raise UserError(f"{where}: " + (f"unknown coefficient {extra[0]}" if extra else f"missing {missing[0]}")
                        + f" (coefficients: {', '.join(COEFFICIENT_NAMES)})")
    return tuple(float(mapping[k]) for k in COEFFICIENT_NAMES)


@dataclass(frozen=True)
class SlopeEstimatorParams(ParameterSet):
    """Parameters of the estimator (the future C struct; `derivations.slope_estimator.PARAM_NAMES` order).

    Attributes
    ----------
    prior, prior_std : tuple of 13 float
        Prior means and std of the coefficients (`COEFFICIENT_NAMES` order); std 0 holds one.
    tau_body : float
        Body lag (s) applied to the wheels before prediction (0: none).
    window : float
        Periods per update (an integer >= 2).
    tau_revert : float
        Time constant (s) of the covariance's reversion to the prior's.
    nis_gate, spin_gate : float
        A window is rejected above this NIS, or when |r_fwd| > spin_gate x wheel distance (wheelspin).
    unfit_windows, unfit_memory, refit_windows : float
        Unfit after unfit_windows rejections among the last unfit_memory windows (<= HISTORY) or
        on wheelspin; fit again after refit_windows accepted windows.
    tau_fallback, tau_return : float
        Blend time constants (s) towards the prior (unfit) and back.
    v_min, start_hold : float
        No update below v_min (m/s, reference and wheels), nor in the first start_hold s.
    pos_std, head_std : float
        Pose noise the caller expects (m, rad per measurement).
    lat_floor, fwd_floor, head_floor : float
        Model-error allowance per window (m, m, rad).
    bound_std : float
        Coefficients stay within bound_std prior std of the prior.
    sigma_max, chi_min, chi_max, i_max : float
        Output clamps.
    v_floor, creep_v0 : float
        The model's speed floor and creep speed (m/s).
    instrumental : float
        Instruments of the IV update: 0 none (a plain Kalman step); 1 every record's regressor rebuilt
        from the previous period's wheels, covariance step sym(K J'P); 2 the
        regressors of the wheels that give the reference's motion (v_d, omega_d) under the current
        model, covariance step the regressor's Kalman step (the default: the reference is independent
        of the measurement noise, the previous period's wheels are not).
    gravity_tolerance : float
        A gravity vector whose length is off 1 by more than this is an error.
    """

    WHERE = "slope estimator"

    prior: tuple = _ordered(PHYSICS_PRIOR, "prior")
    prior_std: tuple = _ordered(PHYSICS_PRIOR_STD, "prior_std")
    tau_body: float = 0.04
    window: float = 20.0
    tau_revert: float = 2000.0
    nis_gate: float = 16.0
    spin_gate: float = 0.10
    unfit_windows: float = 3.0
    unfit_memory: float = 5.0
    refit_windows: float = 10.0
    tau_fallback: float = 0.5
    tau_return: float = 2.0
    v_min: float = 0.2
    start_hold: float = 1.0
    pos_std: float = 0.0
    head_std: float = 0.0
    lat_floor: float = 1.0e-3
    fwd_floor: float = 2.0e-3
    head_floor: float = 0.5e-3
    bound_std: float = 6.0
    sigma_max: float = SIGMA_MAX
    chi_min: float = CHI_MIN
    chi_max: float = CHI_MAX
    i_max: float = I_BOUND
    v_floor: float = V_FLOOR
    creep_v0: float = CREEP_V0
    instrumental: float = 2.0
    gravity_tolerance: float = 0.1

    def as_tuple(self):
        """The values in `PARAM_NAMES` order."""
        return tuple(self.prior) + tuple(self.prior_std) + tuple(getattr(self, k) for k in se.SCALAR_PARAMS)

    def with_prior(self, prior=None, prior_std=None):
        """A copy with the prior means and/or std given as mappings name -> value."""
        out = self
        if prior is not None:
            out = replace(out, prior=_ordered(prior, "prior"))
        if prior_std is not None:
            out = replace(out, prior_std=_ordered(prior_std, "prior_std"))
        return out

    def problems(self):
        """List of what is invalid (empty when the parameters are usable)."""
        if len(self.prior) != len(COEFFICIENT_NAMES) or len(self.prior_std) != len(COEFFICIENT_NAMES):
            return [f"prior and prior_std need {len(COEFFICIENT_NAMES)} values"]
        values = dict(zip(se.PARAM_NAMES, self.as_tuple()))
        out = [f"{k}={v} is not finite" for k, v in values.items() if not math.isfinite(v)]
        if out:
            return out
        out += [f"std_{k}={v:g} must be >= 0" for k, v in zip(COEFFICIENT_NAMES, self.prior_std) if v < 0]
        positive = ("tau_revert", "nis_gate", "spin_gate", "tau_fallback", "tau_return", "v_min", "lat_floor",
                    "fwd_floor", "head_floor", "bound_std", "sigma_max", "chi_min", "i_max", "v_floor",
                    "creep_v0", "gravity_tolerance")
        out += [f"{k}={values[k]:g} must be > 0" for k in positive if not values[k] > 0]
        out += [f"{k}={values[k]:g} must be >= 0" for k in ("tau_body", "start_hold", "pos_std", "head_std")
                if values[k] < 0]
        integers = {"window": (2, None), "unfit_windows": (1, None), "unfit_memory": (1, se.HISTORY),
                    "refit_windows": (1, None), "instrumental": (0, 2)}
        for k, (low, high) in integers.items():
            v = values[k]
            if v != round(v) or v < low or (high is not None and v > high):
                out.append(f"{k}={v:g} must be an integer in [{low}, {high if high is not None else 'inf'}]")
        if not self.chi_min < self.chi_max:
            out.append(f"need chi_min < chi_max, got {self.chi_min:g}, {self.chi_max:g}")
        if not self.i_max < 1:
            out.append(f"i_max={self.i_max:g} must be < 1")
        if self.unfit_windows > self.unfit_memory:
            out.append("unfit_windows must not exceed unfit_memory")
        return out



DEFAULT_PARAMS = SlopeEstimatorParams()
"""Defaults with the physics robot's calibrated prior."""
NAIVE_PARAMS = DEFAULT_PARAMS.with_prior(NAIVE_PRIOR, NAIVE_PRIOR_STD)
"""Defaults with the naive prior (no log of the robot)."""


def model_prior(coefficients):
    """The defaults with a robot's own slip model (e.g. identified from its log) as the prior means.

    The std stay the calibrated prior's: the coefficients it holds (std 0) stay at the model's values,
    the others adapt as they do from the calibrated prior.

    Examples
    --------
    >>> p = model_prior(dict(zip(COEFFICIENT_NAMES, [0.0] * 7 + [0.6] + [0.0] * 5)))
    >>> p.prior[COEFFICIENT_NAMES.index("k_0")], p.prior_std == DEFAULT_PARAMS.prior_std
    (0.6, True)
    """
    return DEFAULT_PARAMS.with_prior(coefficients)


@cache
def _valid(params):
    return not params.problems()


def _params(params, n):
    """(n, len(PARAM_NAMES)) values and (n,) validity from one parameter set or a sequence of them."""
    plist = [params] * n if isinstance(params, SlopeEstimatorParams) else list(params)
    if len(plist) != n:
        raise ValueError(f"{len(plist)} parameter sets for {n} runs")
    return (np.array([p.as_tuple() for p in plist], dtype=float),
            np.array([isinstance(p, SlopeEstimatorParams) and _valid(p) for p in plist]))


def _vehicle(vehicle, n):
    r, b = (np.broadcast_to(np.asarray(v, dtype=float), (n,)) for v in vehicle)
    with np.errstate(invalid="ignore"):
        return r, b, np.isfinite(r) & np.isfinite(b) & (r > 0) & (b > 0)


@cache
def update_functions():
    """(vectorised, scalar) f(*UPDATE_ARGS) -> new state, output, flags: the stages in order."""
    stages, outputs = se.estimator_update()
    return staged_functions(se.UPDATE_ARGS, stages, outputs)


IDX = {k: j for j, k in enumerate(se.STATE_NAMES)}


def coefficients_of(state):
    """(n, 13) coefficient means held in a state array."""
    return np.asarray(state, dtype=float)[..., [IDX["c_" + k] for k in COEFFICIENT_NAMES]]


def blended_coefficients(state, params=DEFAULT_PARAMS):
    """(n, 13) coefficients the output uses: prior + blend (mean - prior)."""
    state = np.asarray(state, dtype=float)
    q, _ = _params(params, state.shape[0])
    prior = q[:, :len(COEFFICIENT_NAMES)]
    return prior + state[:, [IDX["blend"]]] * (coefficients_of(state) - prior)


def estimate_of(state):
    """(sigma, i_left, i_right, chi, x_eff) arrays of the last good output held in a state."""
    state = np.asarray(state, dtype=float)
    return tuple(state[..., IDX["out_" + k]] for k in se.OUTPUT_NAMES)


def estimator_init(params=DEFAULT_PARAMS, vehicle=(0.3, 1.0), n=1):
    """Initial state of ``n`` estimators: the prior, P0 = diag(std^2), output = the prior model at rest, level.

    Returns
    -------
    code : ndarray of int, shape (n,)
        `OK`, or `ERR_ARGUMENT` for invalid parameters or vehicle (the state is then not ready).
    state : ndarray, shape (n, len(STATE_NAMES))

    Examples
    --------
    >>> code, state = estimator_init()
    >>> int(code[0]), round(float(estimate_of(state)[3][0]), 4)   # chi = 1 / k_0
    (0, 1.793)
    """
    q, ok = _params(params, n)
    _, _, vok = _vehicle(vehicle, n)
    ok = ok & vok
    nc = len(COEFFICIENT_NAMES)
    prior, std = q[:, :nc], q[:, nc:2 * nc]
    state = np.zeros((n, len(se.STATE_NAMES)))
    for j, k in enumerate(COEFFICIENT_NAMES):
        state[:, IDX["c_" + k]] = prior[:, j]
    for b, names in (("lat", se.LATERAL), ("trk", se.TRACK), ("lon", se.LONGITUDINAL)):
        for i, c in enumerate(names):
            state[:, IDX[f"P_{b}_{i}{i}"]] = std[:, COEFFICIENT_NAMES.index(str(c))] ** 2
    state[:, IDX["blend"]] = 1.0
    p = {k: q[:, j] for j, k in enumerate(se.PARAM_NAMES)}
    with np.errstate(all="ignore"):
        out = evaluate_numeric()(0.0, 0.0, 0.0, 0.0, *prior.T, p["sigma_max"], p["chi_min"], p["chi_max"],
                                 p["i_max"], p["creep_v0"], p["v_floor"])
    for k, x in zip(("out_sigma", "out_i_left", "out_chi", "out_x_eff"), (out[0], out[1], out[2], out[3])):
        state[:, IDX[k]] = np.broadcast_to(np.asarray(x, dtype=float), (n,))
    state[:, IDX["out_i_right"]] = state[:, IDX["out_i_left"]]
    state[:, IDX["ready"]] = np.where(ok, 1.0, 0.0)
    state[~ok] = np.where(np.isfinite(state[~ok]), state[~ok], 0.0)
    return np.where(ok, OK, ERR_ARGUMENT), state


def _rows(x, n, width):
    return np.broadcast_to(np.asarray(x, dtype=float), (n, width))


def estimator_update(state, pose, gravity, wheels, reference, dt, params=DEFAULT_PARAMS, vehicle=(0.3, 1.0)):
    """One period of ``n`` estimators (the future C ``asmc_estimator_update_imu``), vectorised.

    Parameters
    ----------
    state, pose, wheels, dt, params, vehicle
        As `derivations.estimator_numeric.estimator_update` (pose measured now, wheels applied over
        the period that just ended), with `SlopeEstimatorParams`.
    gravity : array_like, shape (n, 3)
        Unit gravity in the body frame now (x forward, y left, z up; (0, 0, -1) level).
    reference : array_like, shape (n, 2)
        This period's reference (v_d, omega_d): where the model is evaluated for the law.

    Returns
    -------
    code, state : ndarray
        The codes, and the new state (an error's row: the old one).
    estimate : tuple of ndarray
        (sigma, i_left, i_right, chi, x_eff) after the update (the last good one on an error).
    flags : dict of ndarray
        `derivations.slope_estimator.FLAG_NAMES` of this period (0 on an error).

    Examples
    --------
    >>> _, s = estimator_init()
    >>> code, s, est, _ = estimator_update(s, [[0, 0, 0]], [[0, 0, -1]], [[3.3, 3.3]], [[1.0, 0.0]], 0.01)
    >>> int(code[0]), round(float(est[0][0]), 6)   # level, straight: no lateral slip
    (0, 0.0)
    >>> int(estimator_update(s, [[0, 0, 0]], [[0, 0, -2]], [[3.3, 3.3]], [[1.0, 0.0]], 0.01)[0][0])
    -5
    """
    state = np.asarray(state, dtype=float)
    n = state.shape[0]
    zero_flags = {k: np.zeros(n) for k in se.FLAG_NAMES}
    if any(x is None for x in (pose, gravity, wheels, reference, dt, params, vehicle)):
        return np.full(n, ERR_ARGUMENT), state.copy(), estimate_of(state), zero_flags
    pose, gravity = _rows(pose, n, 3), _rows(gravity, n, 3)
    wheels, reference = _rows(wheels, n, 2), _rows(reference, n, 2)
    dt = np.broadcast_to(np.asarray(dt, dtype=float), (n,))
    q, pok = _params(params, n)
    radius, track, vok = _vehicle(vehicle, n)
    p = {k: q[:, j] for j, k in enumerate(se.PARAM_NAMES)}
    with np.errstate(invalid="ignore"):
        finite = (np.all(np.isfinite(pose), axis=1) & np.all(np.isfinite(gravity), axis=1)
                  & np.all(np.isfinite(wheels), axis=1) & np.all(np.isfinite(reference), axis=1) & np.isfinite(dt))
        argument_ok = (dt > 0) & pok & vok & (state[:, IDX["ready"]] > 0.5)
        gravity_ok = np.abs(np.linalg.norm(gravity, axis=1) - 1) <= p["gravity_tolerance"]
    code = np.where(~finite, ERR_NONFINITE, np.where(~argument_ok, ERR_ARGUMENT,
                                                      np.where(~gravity_ok, ERR_GRAVITY, OK)))
    columns = [*state.T, *pose.T, *gravity.T, *wheels.T, dt, *reference.T, radius, track, *q.T]
    ns, nf = len(se.STATE_NAMES), len(se.FLAG_NAMES)
    rows, fine = evaluate_staged(update_functions(), columns, code == OK, ns + len(se.OUTPUT_NAMES) + nf)
    code = np.where((code == OK) & ~fine, ERR_NONFINITE, code)
    good = code == OK
    new = state.copy()
    new[good] = rows[good, :ns]
    flag_rows = np.where(good[:, None], rows[:, ns + len(se.OUTPUT_NAMES):], 0.0)
    flags = dict(zip(se.FLAG_NAMES, flag_rows.T))
    return code, new, estimate_of(new), flags
