"""Identification of the slip model with inputs (`derivations.slope_model`) from a log: the offline fitter of
the model the online estimator (`derivations.slope_estimator`) adapts and the kinematic plant steps on a
sloped ground (`verify.sim.ground_slip`). One model, two fitters.

Per log sample j (zero-order-hold wheel speeds over dt_j, heading theta_j and body gravity g_j at the
sample's middle) the model predicts the motion ``(X', Y', theta') dt_j`` (`derivations.slope_model.
plant_rates_numeric`, never retyped; chord factor as `tuning.slip_identification`), summed over strides of
samples and fitted to the measured stride displacements, heading weighted by b_w / 2. The gravity comes
from the log's IMU columns g_x, g_y (body frame, unit: x forward, y left, z up) or, without them, from the
plane of the ground at the logged heading (`derivations.slope_model.plane_gravity`).

Which coefficients a log can tell apart depends on its path (`derivations.slope_excitation` tabulates it
for a contour line, a circle and a figure-eight: at one speed a_s and a_g are one direction, on a contour
line sigma_0 joins them, at one turn rate k_w is k_0). The fit takes the candidates in `PRIORITY` order
and keeps one only where the log separates it from those kept before: its column of the fit's Jacobian
(scaled by a typical size, `SCALE`), less its projection on the kept ones, must keep `SEPARATION` of its
length and be larger than `PRESENT` times the largest column. The others stay at the start value (the
prior, `verify.sim.ground_slip.KINEMATIC_PRIOR`, or the template's ``[slip.model]``). Bootstrap standard
errors as `tuning.slip_identification` (moving blocks of strides); ``fit="robust"`` uses SciPy's Huber loss
(scale from the median absolute residual of the least-squares fit) so GNSS outliers weigh little.

Examples
--------
>>> import numpy as np
>>> from derivations.slope_model import plant_rates_numeric
>>> dt = 0.05; t = np.arange(0, 20, dt); wr = np.where(t % 10 < 5, 6.0, 4.0)  # straight, then a right arc
>>> coef = dict(KINEMATIC_PRIOR, k_0=0.6, i_0=0.02); f = plant_rates_numeric()
>>> def rates(th, k):   # level ground: g = (0, 0, -1)
...     return [float(np.asarray(e)) for e in f(th, 6.0, wr[k], 0.0, 0.0, 0.15, 0.55, *coef.values(), 0.05)]
>>> pose = np.zeros((len(t), 3))
>>> for k in range(len(t) - 1):   # each period's exact arc: the rates at the mid heading, the chord factor
...     wz = rates(0.0, k)[2]
...     X, Y, _ = rates(pose[k, 2] + wz * dt / 2, k)
...     pose[k + 1] = pose[k] + dt * np.array([X * np.sinc(wz * dt / 2 / np.pi), Y * np.sinc(wz * dt / 2 / np.pi), wz])
>>> fit = identify_slope(t, *pose.T, np.full_like(t, 6.0), wr, 0.15, 0.55, bootstrap=0, stride=1)
>>> fit.fitted, fit.held, round(fit.values["k_0"], 6), round(fit.values["i_0"], 6)   # level: no a_g, a_s
(('k_0', 'i_0', 'sigma_0'), ('a_s', 'a_g'), 0.6, 0.02)
"""
import math
from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import least_squares

from common.errors import UserError
from derivations.slip_model import CREEP_V0
from derivations.slope_model import COEFFICIENT_NAMES, plane_gravity_numeric, plant_rates_numeric
from derivations.slope_model_coefficients import SlopeModelCoefficients
from verify.sim.ground_slip import KINEMATIC_PRIOR, PLANE_TERMS

from .slip_identification import FITS, _resamples, _samples

PRIORITY = ("a_g", "k_0", "i_0", "sigma_0", "a_s", "a_c", "a_x", "a_w", "a_cc", "k_y", "k_w", "k_yw", "i_x")
"""Order in which candidates are taken (the first of a collinear group is fitted, the rest held)."""
SCALE = {"sigma_0": 0.05, "a_s": 0.05, "a_g": 0.05, "a_c": 0.05, "a_x": 0.3, "a_w": 1.0, "a_cc": 0.1, "k_0": 0.1,
         "k_y": 0.2, "k_w": 0.1, "k_yw": 0.3, "i_0": 0.02, "i_x": 0.1}
"""Typical size of each coefficient (the physics prior's std; 0.05 for sigma_0 and a_s, held there)."""
SEPARATION = 0.1
PRESENT = 1e-3
BOUNDS = SlopeModelCoefficients.bounds()
"""Bounds of the coefficients' schema (`derivations.slope_model_coefficients`; the others are unbounded)."""


@dataclass(frozen=True)
class SlopeIdentification:
    """Result of `identify_slope`.

    Attributes
    ----------
    values, se : dict
        All 13 coefficients (held ones at their start value) and their bootstrap standard errors (0 held,
        nan without bootstrap).
    fitted, held : tuple of str
        Coefficients fitted, and candidates the log does not separate (held).
    at_bound : tuple of str
        Fitted coefficients that ended on a bound.
    residual_rms : float
    strides, stride, bootstrap : int
    gravity : str
        "imu" (the log's g_x, g_y) or "plane" (the ground's plane at the logged heading).
    wheel_radius, track_width : float
    ground : dict, optional
        The ``[ground]`` table the scenario written from the fit gets (``tuning/identify.py`` sets it).
    """

    values: dict
    se: dict
    fitted: tuple
    held: tuple
    at_bound: tuple
    residual_rms: float
    strides: int
    stride: int
    bootstrap: int
    gravity: str
    wheel_radius: float = 0.0
    track_width: float = 0.0
    ground: dict = None


class _Model:
    def __init__(self, radius, track, free, start, v0):
        self.R, self.b, self.free, self.start, self.v0 = radius, track, list(free), dict(start), v0
        self.rates = plant_rates_numeric()
        self.weights = np.array([1.0, 1.0, track / 2])

    def full(self, x):
        p = dict(self.start)
        p.update(zip(self.free, x))
        return p

    def predict(self, x, s):
        p = self.full(x)
        out = self.rates(s["theta"], s["wl"], s["wr"], s["gx"], s["gy"], self.R, self.b,
                         *(p[k] for k in COEFFICIENT_NAMES), self.v0)
        X, Y, T = (np.broadcast_to(np.asarray(e, dtype=float), s["dt"].shape) for e in out)
        move = s["dt"] * s["chord"]
        return np.stack([np.sum(X * move, axis=1), np.sum(Y * move, axis=1), np.sum(T * s["dt"], axis=1)], axis=1)

    def residuals(self, x, s, b):
        return ((self.predict(x, s) - b) * self.weights).ravel()


def separated(model, s, b, candidates):
    """The candidates the log separates (module docstring), in `PRIORITY` order; the rest."""
    x0 = np.array([model.start[k] for k in candidates])
    probe = _Model(model.R, model.b, candidates, model.start, model.v0)
    base = probe.residuals(x0, s, b)
    cols = []
    for j, k in enumerate(candidates):
        step = np.zeros(len(candidates))
        step[j] = 1e-4 * SCALE[k]
        cols.append((probe.residuals(x0 + step, s, b) - base) / 1e-4)  # column per typical size SCALE[k]
    largest = max(float(np.linalg.norm(c)) for c in cols)
    kept, basis = [], []
    for k in sorted(candidates, key=PRIORITY.index):
        c = cols[candidates.index(k)]
        r = c - sum(np.dot(c, q) * q for q in basis)
        norm = float(np.linalg.norm(r))
        if norm > SEPARATION * float(np.linalg.norm(c)) and norm > PRESENT * largest:
            kept.append(k)
            basis.append(r / norm)
    return tuple(kept), tuple(k for k in candidates if k not in kept)


def _solve(model, s, b, x0, fit, scale):
    lower = np.array([BOUNDS.get(k, (-np.inf, np.inf))[0] for k in model.free])
    upper = np.array([BOUNDS.get(k, (-np.inf, np.inf))[1] for k in model.free])
    try:
        res = least_squares(model.residuals, np.clip(x0, lower, upper), bounds=(lower, upper), args=(s, b),
                            method="trf", x_scale=np.array([SCALE[k] for k in model.free]), xtol=1e-12,
                            ftol=1e-12, gtol=1e-12, max_nfev=200,
                            **({"loss": "huber", "f_scale": scale} if fit == "robust" else {}))
    except (ValueError, np.linalg.LinAlgError) as err:
        raise UserError(f"slip identification: the least-squares solve failed ({err})") from None
    if not np.all(np.isfinite(res.x)):
        raise UserError("slip identification: the least-squares solve returned non-finite values")
    at_bound = tuple(k for k, xi, lo, hi in zip(model.free, res.x, lower, upper)
                     if np.isfinite(lo) and min(xi - lo, hi - xi) < 1e-6 * (hi - lo))
    return res.x, at_bound


def sample_gravity(t, theta, gravity=None, slope=0.0, downhill=0.0):
    """(g_x, g_y) at each sample's middle: the mean of the log's IMU rows ``gravity`` (n, 2 or 3), or the
    plane's at the mid heading (slope, downhill in rad)."""
    if gravity is not None:
        g = np.asarray(gravity, dtype=float)
        return (g[:-1, 0] + g[1:, 0]) / 2, (g[:-1, 1] + g[1:, 1]) / 2
    mid = (theta[:-1] + theta[1:]) / 2
    gx, gy, _ = plane_gravity_numeric()(slope, downhill, mid)
    return np.broadcast_to(gx, mid.shape), np.broadcast_to(gy, mid.shape)


def identify_slope(t, x, y, theta, w_left, w_right, wheel_radius, track_width, gravity=None, slope=0.0,
                   downhill=0.0, candidates=PLANE_TERMS, start=None, stride=None, bootstrap=100, block=5, seed=0,
                   fit="least_squares", creep_v0=CREEP_V0):
    """Fit the coefficients of `derivations.slope_model` a log excites (module docstring).

    Parameters
    ----------
    t, x, y, theta, w_left, w_right : array_like
        The log (s, m, m, rad, rad/s, rad/s), time strictly increasing.
    wheel_radius, track_width : float
        R_c and the geometric b_w (m).
    gravity : array_like, optional
        The IMU's body gravity per row, shape (n, 2) or (n, 3) (unit; x forward, y left).
    slope, downhill : float
        The ground's plane (rad) when ``gravity`` is None.
    candidates : tuple of str
        Coefficients that may be fitted (default: those the kinematic plant steps).
    start : dict, optional
        Start (and held) values of all 13 (default `KINEMATIC_PRIOR`).
    stride, bootstrap, block, seed, fit
        As `tuning.slip_identification.identify_slip` (``fit``: "least_squares" or "robust").

    Returns
    -------
    SlopeIdentification
    """
    t, x, y, theta, w_left, w_right = (np.asarray(a, dtype=float) for a in (t, x, y, theta, w_left, w_right))
    theta = np.unwrap(theta)
    unknown = [k for k in candidates if k not in COEFFICIENT_NAMES]
    if unknown:
        raise UserError(f"coefficients {', '.join(unknown)}: not in the slip model ({', '.join(COEFFICIENT_NAMES)})")
    if fit not in FITS:
        raise UserError(f"fit {fit!r}: choose one of {', '.join(FITS)}")
    start = dict(KINEMATIC_PRIOR if start is None else start)
    if stride is None:
        stride = max(1, int(round(0.1 / float(np.median(np.diff(t))))))
    s, n = _samples(t, theta, w_left, w_right, stride)
    gx, gy = sample_gravity(t, theta, gravity, slope, downhill)
    s.update(gx=gx[:n].reshape(s["dt"].shape), gy=gy[:n].reshape(s["dt"].shape))
    idx = np.arange(0, n + 1, stride)
    b = np.stack([np.diff(x[idx]), np.diff(y[idx]), np.diff(theta[idx])], axis=1)
    probe = _Model(float(wheel_radius), float(track_width), [], start, float(creep_v0))
    free, held = separated(probe, s, b, list(candidates))
    if len(b) < max(4, len(free)):
        raise UserError(f"the log has {len(b)} strides for {len(free)} unknowns; give a longer log")
    model = _Model(float(wheel_radius), float(track_width), free, start, float(creep_v0))
    x0 = np.array([start[k] for k in free])
    xf, at_bound = _solve(model, s, b, x0, "least_squares", 1.0)
    scale = max(1.4826 * float(np.median(np.abs(model.residuals(xf, s, b)))), 1e-9)  # the Huber loss's
    if fit == "robust":
        xf, at_bound = _solve(model, s, b, xf, fit, scale)
    rng = np.random.default_rng(seed)
    samples = [_solve(model, {k: v[i] for k, v in s.items()}, b[i], xf, fit, scale)[0]
               for i in _resamples(len(b), block, bootstrap, rng)]
    se_free = np.std(samples, axis=0, ddof=1) if len(samples) > 1 else np.full(len(free), np.nan)
    se = dict.fromkeys(COEFFICIENT_NAMES, 0.0) | dict(zip(free, (float(e) for e in se_free)))
    values = {k: float(v) for k, v in model.full(xf).items()}
    rms = float(np.sqrt(np.mean(model.residuals(xf, s, b) ** 2)))
    return SlopeIdentification(values, se, tuple(free), tuple(held), at_bound, rms, len(b), stride, bootstrap,
                               "plane" if gravity is None else "imu", float(wheel_radius), float(track_width))


def plane_from_gravity(theta, gravity):
    """(slope_deg, downhill_deg) of the plane an IMU's body gravity rows (n, 3) say the robot drove on.

    On a plane g = (sin phi cos(theta - psi), sin phi sin(psi - theta), -cos phi)
    (`derivations.slope_model.plane_gravity`): phi from the mean g_z, psi = theta - atan2(-g_y, g_x)
    averaged on the circle.

    Examples
    --------
    >>> th = np.linspace(0, 6, 50)
    >>> g = np.stack(np.broadcast_arrays(*plane_gravity_numeric()(np.radians(12.0), np.radians(-90.0), th)), axis=1)
    >>> [round(float(a), 6) for a in plane_from_gravity(th, g)]
    [12.0, -90.0]
    """
    g = np.asarray(gravity, dtype=float)
    slope = float(np.degrees(np.arccos(np.clip(-np.mean(g[:, 2]), -1.0, 1.0))))
    psi = np.asarray(theta, dtype=float) - np.arctan2(-g[:, 1], g[:, 0])
    return slope, float(np.degrees(np.arctan2(np.mean(np.sin(psi)), np.mean(np.cos(psi)))))


def slope_report(fit, truth=None):
    """The printed table of a fit: every candidate (fitted or held), its estimate and standard error, the
    start value; with ``truth`` (a dict) the truth and the error in standard errors."""
    header = ["coefficient", "estimate", "std err", "prior"] + (["truth", "error (SE)"] if truth else [])
    rows = []
    for k in fit.fitted + fit.held:
        fitted = k in fit.fitted
        row = [k, f"{fit.values[k]:.5f}", (f"{fit.se[k]:.5f}" + (" at bound" if k in fit.at_bound else ""))
               if fitted else "held", f"{KINEMATIC_PRIOR[k]:.5f}"]
        if truth:
            err = (fit.values[k] - truth[k]) / fit.se[k] if fitted and fit.se[k] > 0 else float("nan")
            row += [f"{truth[k]:.5f}", f"{err:+.2f}"]
        rows.append(row)
    widths = [max(len(r[i]) for r in [header] + rows) for i in range(len(header))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths)) for r in [header, ["-" * w for w in widths]] + rows]
    lines.append(f"slip model, gravity from the {'IMU columns' if fit.gravity == 'imu' else 'ground plane'}; "
                 f"stride {fit.stride} samples, {fit.strides} strides, {fit.bootstrap} bootstrap resamples, "
                 f"residual RMS {fit.residual_rms:.3g}")
    return "\n".join(lines)


def fit_log(log, template, wheel_radius, track_width, slope_deg=None, downhill_deg=None, candidates=PLANE_TERMS,
            report=print, **options):
    """`identify_slope` of a log (the dict of `verify.sim.run_log.read_log`) for ``tuning/identify.py``.

    The gravity is the log's IMU columns when it has them, else the ground's plane at the logged heading;
    the ground written with the fit is ``slope_deg``/``downhill_deg`` where given, else the template's
    ``[ground]``, else (an IMU log on a template without a slope) the plane its gravity says
    (`plane_from_gravity`). ``report(line)`` says which; ``options`` go to `identify_slope`.
    """
    ground = template.ground.model_dump()
    imu = np.stack([log["g_x"], log["g_y"], log["g_z"]], axis=1) if "g_x" in log else None
    if slope_deg is not None:
        ground["slope_deg"] = slope_deg
    if downhill_deg is not None:
        ground["downhill_deg"] = downhill_deg
    if imu is not None and slope_deg is None and template.ground.slope_deg == 0:
        ground["slope_deg"], ground["downhill_deg"] = plane_from_gravity(np.unwrap(log["theta"]), imu)
        report(f"ground from the log's IMU columns: slope_deg {ground['slope_deg']:.4g}, downhill_deg "
               f"{ground['downhill_deg']:.4g}")
    report(f"identifying the slip model ({options.get('fit', 'least_squares')}), gravity from the "
           f"{'IMU columns' if imu is not None else 'ground plane'}; candidates {', '.join(candidates)}")
    fit = identify_slope(log["t"], log["x"], log["y"], log["theta"], log["omega_L"], log["omega_R"], wheel_radius,
                         track_width, imu, math.radians(ground["slope_deg"]), math.radians(ground["downhill_deg"]),
                         tuple(candidates), **options)
    return replace(fit, ground=ground)
