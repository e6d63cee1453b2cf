"""Slip identification from a logged run: bounded nonlinear least squares, or Huber regression, on the slip model.

Model: `derivations.slip_model` (lambdified `plant_rates_numeric`, never retyped). Per log sample
j (zero-order-hold wheel speeds omega_L, omega_R over dt_j, heading theta_j at the sample's
middle) the model predicts

    dX_j = X'(theta_j) dt_j chord_j,   dY_j = Y'(theta_j) dt_j chord_j,   dtheta_j = theta' dt_j

with X', Y', theta' the slip model's rates: signed longitudinal slip i_L, i_R, effective track
chi b_w in omega, and sigma(theta, v) = sigma_0 + sigma_cos cos + sigma_sin sin
+ (creep_cos cos + creep_sin sin) v / (v^2 + v_0^2); chord_j = sinc(dtheta_j / 2) makes the sum
exact for a constant turn rate over the sample. The predictions are summed over strides of
several samples (differences over a stride keep the position noise from dominating) and fitted
to the measured stride displacements, heading residuals weighted by b_w / 2 (one radian counts
like the wheel travel it implies).

Unknowns: i_L, i_R, chi (unless fixed), sigma_0 and the heading / creep coefficients of the
chosen ``sigma_model`` (`SIGMA_MODELS`). Bounds are the physical ones of the slip model
(I_MIN <= i < I_MAX: signed, a skid-steer inner wheel slips backwards; CHI_MIN <= chi <= CHI_MAX;
|sigma terms| <= SIGMA_MAX; |creep| <= 1 m/s); they are there to keep the solver in the physical
range, not to pull the fit: an estimate that ends on a bound is flagged (`WindowEstimate.at_bound`)
and its standard error is not reported as a certainty.

What a log can tell apart: sigma_0 needs forward motion; the heading terms need the heading to
sweep (a straight run cannot tell sigma_cos/sin from sigma_0); the creep terms need speed
changes (at one speed creep and the speed-independent terms are the same); chi and the
individual i need the ratio of the wheel speeds to vary (on one circle only two of the three are
determined). A moving-block bootstrap of the strides gives the standard errors.

Robust fit (``fit="robust"``, cvxpy + Clarabel): a GNSS outlier displaces a pose by metres and two
stride residuals with it, which least squares spreads over every parameter. First the linear part:
the stride predictions are linear in z = (a_L, a_L beta_k, a_L / chi; a_R, a_R beta_k, a_R / chi;
u_c, u_s), a = 1 - i, beta_k the speed-independent sigma terms, u the creep velocities (regressor
at i = 0; chi held: a / chi is a scaled), each column the model's own prediction for a unit
parameter (`_Model.predict`, never retyped). Huber regression of it,
sum_j huber(r_j / s_j, M) (`cp.huber`, M = `HUBER_M`), the scale s_j per kind of row (positions, weighted
heading) from the median absolute residual of a least-absolute-deviation fit, gives a start
(i = 1 - a, beta_k = (a_L (a_L beta_k) + a_R (a_R beta_k)) / (a_L^2 + a_R^2), chi = a.g / g.g with
g = a / chi). Gauss-Newton steps on the model itself then finish it, each a Huber regression of the
model linearised at the estimate, within the physical bounds (the lift alone ties nothing between
its products and loses half the efficiency in i). The bootstrap takes one such step from the
estimate per resample, the resample counts as weights (a cvxpy Parameter: one compilation).
"""
from dataclasses import dataclass, field

import cvxpy as cp
import numpy as np
from scipy.optimize import least_squares

from common.errors import UserError
from derivations.slip_model import CHI_MAX, CHI_MIN, CREEP_V0, I_MAX, I_MIN, SIGMA_MAX, plant_rates_numeric

HEADING_NAMES = ("sigma_cos", "sigma_sin", "creep_cos", "creep_sin")
PARAMETERS = ("i_L", "i_R", "chi", "sigma") + HEADING_NAMES
"""Every fitted quantity, in the order of the internal parameter vector (sigma is sigma_0)."""
SIGMA_MODELS = {"constant": (), "heading": ("sigma_cos", "sigma_sin"), "creep": ("creep_cos", "creep_sin"),
                "full": HEADING_NAMES}
"""Which heading/speed terms of sigma are fitted (the others are held at zero)."""
CREEP_BOUND = 1.0
BOUNDS = {"i_L": (I_MIN, I_MAX - 1e-9), "i_R": (I_MIN, I_MAX - 1e-9), "chi": (CHI_MIN, CHI_MAX),
          "sigma": (-SIGMA_MAX, SIGMA_MAX), "sigma_cos": (-SIGMA_MAX, SIGMA_MAX),
          "sigma_sin": (-SIGMA_MAX, SIGMA_MAX), "creep_cos": (-CREEP_BOUND, CREEP_BOUND),
          "creep_sin": (-CREEP_BOUND, CREEP_BOUND)}
FITS = {"least_squares": "bounded nonlinear least squares (SciPy), every stride alike",
        "robust": "Huber regression of the lifted linear model (cvxpy), outlier strides weighted down"}
HUBER_M = 3.0
"""Huber threshold in residual scales (1.345 moved sigma 1 SE on a clean log; a 0.5 m outlier is ~100)."""
SCALE_FLOOR = 1e-6
"""Smallest residual scale (m): a noise-free log would otherwise scale its residuals by zero."""
BETA_TERMS = ("sigma", "sigma_cos", "sigma_sin")
"""The sigma terms whose lateral velocity is linear in a_L, a_R (the lift's a beta_k products)."""


@dataclass(frozen=True)
class WindowEstimate:
    """Slip estimated over one time window.

    Attributes
    ----------
    t_start, t_end : float
        Window bounds (s).
    sigma, i_L, i_R, chi : float
        Estimates (sigma is the heading-independent sigma_0; chi the ICR expansion factor).
    sigma_se, i_L_se, i_R_se, chi_se : float
        Bootstrap standard errors (0 for a quantity held fixed, nan without bootstrap).
    heading : dict
        sigma_cos, sigma_sin, creep_cos, creep_sin estimates (0 when not fitted).
    heading_se : dict
        Their standard errors.
    at_bound : tuple of str
        Fitted quantities that ended on a physical bound (their error bars mean little).
    residual_rms : float
        RMS of the stride residuals (m for positions, heading weighted by b_w / 2, pooled).
    strides : int
        Number of stride equations (each gives three residuals).
    """

    t_start: float
    t_end: float
    sigma: float
    i_L: float
    i_R: float
    sigma_se: float
    i_L_se: float
    i_R_se: float
    residual_rms: float
    strides: int
    chi: float = 1.0
    chi_se: float = 0.0
    heading: dict = field(default_factory=lambda: dict.fromkeys(HEADING_NAMES, 0.0))
    heading_se: dict = field(default_factory=lambda: dict.fromkeys(HEADING_NAMES, 0.0))
    at_bound: tuple = ()

    def value(self, name):
        """Estimate of any `PARAMETERS` name."""
        return self.heading[name] if name in HEADING_NAMES else getattr(self, name)

    def se(self, name):
        """Standard error of any `PARAMETERS` name."""
        return self.heading_se[name] if name in HEADING_NAMES else getattr(self, f"{name}_se")


@dataclass(frozen=True)
class Identification:
    """Result of `identify_slip`: one `WindowEstimate` per window, plus the settings used."""

    windows: list
    stride: int
    bootstrap: int
    wheel_radius: float
    track_width: float
    settings: dict = field(default_factory=dict)

    @property
    def fitted(self):
        """Names of the quantities fitted (the rest were held fixed)."""
        return self.settings.get("fitted", ())


def _samples(t, theta, w_left, w_right, stride):
    """Per-sample model inputs grouped by stride: dict of (strides, stride) arrays."""
    dt = np.diff(t)
    th_mid = (theta[:-1] + theta[1:]) / 2
    chord = np.sinc(np.diff(theta) / (2 * np.pi))  # numpy sinc(u) = sin(pi u)/(pi u): sin(d/2)/(d/2)
    n = (len(dt) // stride) * stride
    if n == 0:
        raise UserError(f"log too short for a stride of {stride} samples")
    shape = (n // stride, stride)
    return {"dt": dt[:n].reshape(shape), "theta": th_mid[:n].reshape(shape), "chord": chord[:n].reshape(shape),
            "wl": w_left[:-1][:n].reshape(shape), "wr": w_right[:-1][:n].reshape(shape)}, n


class _Model:
    """Stride predictions of the slip model for a parameter vector over the free quantities."""

    def __init__(self, wheel_radius, track_width, free, fixed, v0):
        self.R, self.b, self.free, self.fixed, self.v0 = wheel_radius, track_width, free, fixed, v0
        self.rates = plant_rates_numeric()
        self.weights = np.array([1.0, 1.0, track_width / 2])

    def full(self, x):
        p = dict(self.fixed)
        p.update(zip(self.free, x))
        return p

    def predict(self, x, s):
        """(strides, 3) predicted stride displacements (dX, dY, dtheta)."""
        p = self.full(x)
        X, Y, T = self.rates(s["theta"], s["wl"], s["wr"], p["sigma"], p["i_L"], p["i_R"], self.R, self.b, p["chi"],
                             p["sigma_cos"], p["sigma_sin"], p["creep_cos"], p["creep_sin"], self.v0)
        move = s["dt"] * s["chord"]
        T = np.broadcast_to(T, s["dt"].shape)
        return np.stack([np.sum(X * move, axis=1), np.sum(Y * move, axis=1), np.sum(T * s["dt"], axis=1)], axis=1)

    def residuals(self, x, s, b):
        return ((self.predict(x, s) - b) * self.weights).ravel()


def _solve(model, s, b, x0, lower, upper):
    try:
        res = least_squares(model.residuals, x0, bounds=(lower, upper), args=(s, b), method="trf", x_scale="jac",
                            xtol=1e-12, ftol=1e-12, gtol=1e-12, max_nfev=400)
    except (ValueError, np.linalg.LinAlgError) as err:
        raise UserError(f"slip identification: the least-squares solve failed ({err})") from None
    if not np.all(np.isfinite(res.x)):
        raise UserError("slip identification: the least-squares solve returned non-finite values")
    return res.x, res.fun


def _window_estimate(s, b, t0, t1, model, x0, lower, upper, bootstrap, block, rng):
    rows = b.shape[0]
    x, resid = _solve(model, s, b, x0, lower, upper)
    samples = [_solve(model, {k: v[idx] for k, v in s.items()}, b[idx], x, lower, upper)[0]
               for idx in _resamples(rows, block, bootstrap, rng)]
    return _estimate(model, x, samples, resid, rows, t0, t1)


def _resamples(rows, block, count, rng):
    """``count`` moving-block bootstrap resamples of ``rows`` strides (index arrays)."""
    nblocks = int(np.ceil(rows / block))
    for _ in range(count):
        starts = rng.integers(0, max(rows - block, 0) + 1, size=nblocks)
        yield np.resize(np.concatenate([np.arange(st, min(st + block, rows)) for st in starts]), rows)


def _bounds(free):
    """(lower, upper) arrays of the physical bounds of the ``free`` quantities."""
    return tuple(np.array([BOUNDS[k][i] for k in free]) for i in (0, 1))


def _estimate(model, x, samples, resid, rows, t0, t1):
    lower, upper = _bounds(model.free)
    at_bound = tuple(n for n, xi, lo, hi in zip(model.free, x, lower, upper)
                     if min(xi - lo, hi - xi) < 1e-6 * max(hi - lo, 1e-12))
    se = np.std(np.array(samples), axis=0, ddof=1) if len(samples) > 1 else np.full(len(x), np.nan)
    p, pse = model.full(x), dict.fromkeys(PARAMETERS, 0.0)
    pse.update(zip(model.free, se))
    return WindowEstimate(float(t0), float(t1), float(p["sigma"]), float(p["i_L"]), float(p["i_R"]),
                          float(pse["sigma"]), float(pse["i_L"]), float(pse["i_R"]),
                          float(np.sqrt(np.mean(resid ** 2))), rows, float(p["chi"]), float(pse["chi"]),
                          {k: float(p[k]) for k in HEADING_NAMES}, {k: float(pse[k]) for k in HEADING_NAMES},
                          at_bound)


class _Lift:
    """The stride predictions as A z (module docstring): columns from the model's own predictions."""

    def __init__(self, model, s, b):
        self.model, self.s = model, s
        self.full = _Model(model.R, model.b, list(PARAMETERS), {}, model.v0)
        self.beta = [k for k in BETA_TERMS if k in model.free]
        self.creep = [k for k in ("creep_cos", "creep_sin") if k in model.free]
        self.chi_free = "chi" in model.free
        self.y = (b * model.weights).ravel()
        self.rows = b.shape[0]
        self.per_side = 1 + len(self.beta) + self.chi_free  # columns of a_L (then as many of a_R, then creep)

    def _predict(self, **values):
        p = dict.fromkeys(PARAMETERS, 0.0)
        p.update(chi=1.0, **values)
        return self.full.predict(np.array([p[k] for k in PARAMETERS]), self.s) * self.model.weights

    def matrix(self, i_L, i_R):
        """A (3 rows per stride, flattened like the residuals) with the creep columns at these i."""
        pos, head = np.array([1.0, 1.0, 0.0]), np.array([0.0, 0.0, 1.0])
        chi = 1.0 if self.chi_free else self.model.fixed["chi"]
        cols = []
        for side in ({"i_L": 0.0, "i_R": 1.0}, {"i_L": 1.0, "i_R": 0.0}):  # a_L, a_R: one wheel rolling
            base = self._predict(**side)
            cols.append(base * (pos if self.chi_free else pos + head / chi))
            cols += [(self._predict(**side, **{k: 1.0}) - base) * pos for k in self.beta]
            if self.chi_free:
                cols.append(base * head)
        zero = self._predict(i_L=i_L, i_R=i_R)
        cols += [(self._predict(i_L=i_L, i_R=i_R, **{k: 1.0}) - zero) * pos for k in self.creep]
        return np.stack([c.ravel() for c in cols], axis=1)

    def parameters(self, z):
        """The model's free parameters from the lifted z, clipped to their bounds."""
        per_side = self.per_side
        aL, aR = z[0], z[per_side]
        p = {"i_L": 1 - aL, "i_R": 1 - aR}
        for j, k in enumerate(self.beta):
            p[k] = (aL * z[1 + j] + aR * z[per_side + 1 + j]) / (aL * aL + aR * aR)
        if self.chi_free:
            g = np.array([z[per_side - 1], z[2 * per_side - 1]])
            p["chi"] = float(np.dot([aL, aR], g) / np.dot(g, g))
        p.update(zip(self.creep, z[2 * per_side:]))
        return np.clip([p[k] for k in self.model.free], *_bounds(self.model.free))


def _robust_window(s, b, t0, t1, model, bootstrap, block, rng):
    lift = _Lift(model, s, b)
    kinds = np.tile([0, 0, 1], lift.rows)  # positions, heading
    A = lift.matrix(0.0, 0.0)
    z = cp.Variable(A.shape[1])
    _cvx_solve(cp.Problem(cp.Minimize(cp.norm1(A @ z - lift.y))))  # least absolute deviations: the scale
    r = np.abs(A @ z.value - lift.y)
    scale = np.maximum([1.4826 * np.median(r[kinds == k]) for k in (0, 1)], SCALE_FLOOR)[kinds]
    problem, z, _ = _huber_problem(A, lift.y, scale, [0, lift.per_side], 1 - I_MAX, 1 - I_MIN)  # a_L, a_R
    _cvx_solve(problem)
    x = lift.parameters(z.value)
    # Gauss-Newton on the model itself: Huber regressions of it linearised at x (central differences)
    lower, upper = _bounds(model.free)
    for _ in range(30):
        e = np.diag(1e-6 * np.maximum(1.0, np.abs(x)))
        J = np.stack([model.residuals(x + d, s, b) - model.residuals(x - d, s, b) for d in e], axis=1) / (2 * e.sum(0))
        problem, step, weight = _huber_problem(J, -model.residuals(x, s, b), scale, np.arange(x.size), lower - x,
                                               upper - x)
        _cvx_solve(problem)
        x_lin, x = x, np.clip(x + step.value, lower, upper)
        if np.max(np.abs(step.value)) < 1e-10:
            break
    samples = []
    for idx in _resamples(lift.rows, block, bootstrap, rng):  # resample counts as weights: no recompilation
        weight.value = np.repeat(np.bincount(idx, minlength=lift.rows), 3).astype(float)
        _cvx_solve(problem)  # one Gauss-Newton step per resample: the one-step bootstrap
        samples.append(x_lin + step.value)
    return _estimate(model, x, samples, model.residuals(x, s, b), lift.rows, t0, t1)


def _huber_problem(A, y, scale, bounded, lower, upper):
    """min sum_j w_j huber((A z - y)_j / scale_j), lower <= z[bounded] <= upper (w: a Parameter, 1 to start)."""
    z, weight = cp.Variable(A.shape[1]), cp.Parameter(A.shape[0], nonneg=True, value=np.ones(A.shape[0]))
    loss = cp.sum(cp.multiply(weight, cp.huber(cp.multiply(1 / scale, A @ z - y), HUBER_M)))
    return cp.Problem(cp.Minimize(loss), [z[bounded] >= lower, z[bounded] <= upper]), z, weight


def _cvx_solve(problem):
    try:
        problem.solve(solver=cp.CLARABEL)
    except cp.error.SolverError as err:
        raise UserError(f"slip identification: the robust fit failed (Clarabel: {err})") from None
    if problem.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
        raise UserError(f"slip identification: the robust fit failed (Clarabel status {problem.status})")


def identify_slip(t, x, y, theta, w_left, w_right, wheel_radius=0.3, track_width=1.0, stride=None,
                  windows=1, sigma_model="heading", icr_expansion=None, creep_v0=CREEP_V0, bootstrap=100, block=5,
                  seed=0, fit="least_squares"):
    """Estimate the slip model (signed i_L, i_R, chi, sigma(theta, v)) from a log.

    Parameters
    ----------
    t, x, y, theta, w_left, w_right : array_like
        The log: time (s, strictly increasing), pose (m, m, rad; theta may be wrapped), wheel
        angular speeds (rad/s) commanded over each sample period.
    wheel_radius, track_width : float
        R_c and the geometric b_w (m).
    stride : int, optional
        Samples per difference equation; default: about 0.1 s of samples.
    windows : int
        Number of equal time windows, each with its own estimate.
    sigma_model : str
        Heading/speed terms of sigma to fit, a key of `SIGMA_MODELS`.
    icr_expansion : float, optional
        Hold chi at this value instead of fitting it (None: fit).
    creep_v0 : float
        The creep regularisation speed v_0 (m/s) of the model (not fitted).
    bootstrap : int
        Moving-block bootstrap resamples for the standard errors (0: none).
    block : int
        Strides per bootstrap block (adjacent strides share an endpoint, so they correlate).
    seed : int
        Bootstrap seed.
    fit : str
        A key of `FITS`: ``"least_squares"`` or ``"robust"`` (Huber, module docstring).

    Returns
    -------
    Identification

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(0, 4, 0.01); w = np.full_like(t, 10 / 3)   # straight at 1 m/s, i = 0
    >>> ident = identify_slip(t, t, 0 * t, 0 * t, w, w, sigma_model="constant", icr_expansion=1.0, bootstrap=0)
    >>> round(ident.windows[0].i_L, 9), round(ident.windows[0].sigma, 9)
    (0.0, 0.0)
    >>> y = 0.05 * t; y[100] += 0.5                  # sigma = -0.05 (drift to the left), one 0.5 m outlier
    >>> robust = identify_slip(t, t, y, 0 * t, w, w, sigma_model="constant", icr_expansion=1.0, bootstrap=0,
    ...                        fit="robust")
    >>> round(robust.windows[0].sigma, 6), round(robust.windows[0].i_L, 6) + 0.0
    (-0.05, 0.0)
    """
    t, x, y, theta, w_left, w_right = (np.asarray(a, dtype=float) for a in (t, x, y, theta, w_left, w_right))
    theta = np.unwrap(theta)
    if sigma_model not in SIGMA_MODELS:
        raise UserError(f"sigma model {sigma_model!r}: choose one of {', '.join(SIGMA_MODELS)}")
    if fit not in FITS:
        raise UserError(f"fit {fit!r}: choose one of {', '.join(FITS)}")
    if stride is None:
        stride = max(1, int(round(0.1 / float(np.median(np.diff(t))))))
    if not isinstance(windows, int) or windows < 1:
        raise UserError(f"windows: expected a positive integer, got {windows!r}")
    s, n = _samples(t, theta, w_left, w_right, stride)
    idx = np.arange(0, n + 1, stride)
    b = np.stack([np.diff(x[idx]), np.diff(y[idx]), np.diff(theta[idx])], axis=1)
    t_rows = t[idx[:-1]]
    free = ["i_L", "i_R"] + (["chi"] if icr_expansion is None else []) + ["sigma"] + list(SIGMA_MODELS[sigma_model])
    fixed = {**dict.fromkeys(HEADING_NAMES, 0.0), "chi": 1.0 if icr_expansion is None else float(icr_expansion)}
    model = _Model(float(wheel_radius), float(track_width), free, fixed, float(creep_v0))
    lower, upper = _bounds(free)
    x0 = np.clip(np.array([fixed.get(k, 0.0) for k in free]), lower, upper)
    edges = np.linspace(t[0], t[-1], windows + 1)
    rng = np.random.default_rng(seed)
    out = []
    for w in range(windows):
        sel = (t_rows >= edges[w]) & ((t_rows < edges[w + 1]) if w < windows - 1 else True)
        if np.count_nonzero(sel) < max(4, len(free)):
            raise UserError(f"window {w + 1} of {windows} has only {np.count_nonzero(sel)} strides for "
                            f"{len(free)} unknowns; use fewer windows or a longer log")
        sw = {k: v[sel] for k, v in s.items()}
        out.append(_robust_window(sw, b[sel], edges[w], edges[w + 1], model, bootstrap, block, rng) if fit == "robust"
                   else _window_estimate(sw, b[sel], edges[w], edges[w + 1], model, x0, lower, upper, bootstrap,
                                         block, rng))
    return Identification(out, stride, bootstrap, float(wheel_radius), float(track_width),
                          {"sigma_model": sigma_model, "fitted": tuple(free), "icr_expansion": icr_expansion,
                           "creep_v0": float(creep_v0), "block": block, "seed": seed, "fit": fit})
