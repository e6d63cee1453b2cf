"""Tracking metrics, on sampled signals (time on the last axis, any batch shape).

* position error |p_d - p| and heading error |wrap(theta_d - theta)| at 0.6 s and 1 s
  (linear interpolation between samples);
* time to reach and stay within 2 mm: the last down-crossing of the tolerance (linearly
  interpolated), 0 if the error never exceeds it, inf ("never") if it ends outside or enters
  the band only in the last `SETTLE_HOLD` of the run (a run that ends just after passing through
  the band has not shown that it stays: a 20 s run 66 mm off in steady state reported 19.89 s);
* steady-state peak and RMS position error over the steady state, the last third of the run
  (`steady_mask`, the project's one definition), and the peak of each axis error (|X_d - X|,
  |Y_d - Y|: the "periodic amplitude" of the paper's Figs. 12, 15);
* peak wheel surface speed R_c max(|omega_L|, |omega_R|);
* control total variation sum |u_{k+1} - u_k| of v and of omega over the whole run ("TV v", "TV
  omega", in m/s and rad/s);
* chattering (`wheel_chattering`, the tuner's requirement metric): the wheel surface-speed total
  variation per second over the steady state (m/s per s); the only metric called chattering;
* number of singular and of saturated controller steps;
* oscillation (`oscillation`): the amplitude of the largest spectral peak of the off-path error
  (`off_path_error`, the offset normal to the reference heading) over the steady state (m);
* domain use (`domain_use`): c max |X_e| over the run, the largest along-track error (Eq. 20, in the
  frame of the controller's sigma) as a share of the law's domain radius 1/c (unitless; at 1 an
  error that size behind the robot lies on the singular set 1 + c X_e = 0).
"""
import numpy as np
import sympy as sp

from derivations.error_dynamics import tracking_error
from derivations.gains import GAIN_NAMES
from derivations.symbols import X_d, X_p, Y_d, Y_p, sigma, theta_p

TOLERANCE = 0.002
"""Position tolerance of the settling time (m): the paper's 0.002 m."""
SETTLE_HOLD = 0.1
"""Fraction of the run the error must stay within the tolerance, at the end, for a finite settling time."""

METRICS = {
    "pos_err_0.6": ("m", "position error at 0.6 s"),
    "pos_err_1.0": ("m", "position error at 1 s"),
    "head_err_0.6": ("deg", "heading error at 0.6 s"),
    "head_err_1.0": ("deg", "heading error at 1 s"),
    "settle_2mm": ("s", "time to reach and stay within 2 mm"),
    "ss_peak": ("m", "steady-state peak position error (last third)"),
    "ss_rms": ("m", "steady-state RMS position error (last third)"),
    "ss_peak_x": ("m", "steady-state peak |X_d - X| (last third)"),
    "ss_peak_y": ("m", "steady-state peak |Y_d - Y| (last third)"),
    "ss_head_peak": ("deg", "steady-state peak heading error (last third)"),
    "peak_wheel_speed": ("m/s", "peak wheel surface speed"),
    "tv_v": ("m/s", "total variation of v over the run"),
    "tv_w": ("rad/s", "total variation of omega over the run"),
    "singular_steps": ("", "singular (zeroed) controller steps"),
    "saturated_steps": ("", "saturated controller steps"),
    "domain_use": ("", "largest c |X_e| over the run: the along-track error as a share of the domain radius 1/c"),
}
_ALONG_TRACK = sp.lambdify((X_p, Y_p, theta_p, X_d, Y_d, sigma), tracking_error()[0], "numpy")


def wrap(angle):
    """Angle wrapped to (-pi, pi]."""
    return np.arctan2(np.sin(angle), np.cos(angle))


def value_at(t, signal, at):
    """Signal at time ``at`` by linear interpolation along the last axis (nan outside t)."""
    t = np.asarray(t, dtype=float)
    signal = np.asarray(signal, dtype=float)
    if not t[0] <= at <= t[-1]:
        return np.full(signal.shape[:-1], np.nan)
    i = int(np.clip(np.searchsorted(t, at, side="right") - 1, 0, len(t) - 2))
    f = (at - t[i]) / (t[i + 1] - t[i])
    return (1 - f) * signal[..., i] + f * signal[..., i + 1]


def settling_time(t, error, tol=TOLERANCE, hold=SETTLE_HOLD):
    """First time after which ``error`` stays <= ``tol``, crossing interpolated linearly; inf if never.

    Never: the error ends above ``tol``, or stays within it for less than the last ``hold`` of the
    run (a fraction of its length).

    Examples
    --------
    >>> t = np.linspace(0.0, 20.0, 401)
    >>> round(float(settling_time(t, np.where(t < 5.0, 0.01, 0.001))), 2)  # in the band from about 5 s on
    4.99
    >>> float(settling_time(t, np.where(t < 19.9, 0.066, 0.001)))  # passes through the band at the end
    inf
    """
    t = np.asarray(t, dtype=float)
    e = np.asarray(error, dtype=float)
    outside = ~(e <= tol)  # nan counts as outside
    any_out = outside.any(axis=-1)
    last = e.shape[-1] - 1 - np.argmax(outside[..., ::-1], axis=-1)  # index of last outside sample
    ends_outside = outside[..., -1]
    nxt = np.minimum(last + 1, e.shape[-1] - 1)
    e0 = np.take_along_axis(e, last[..., None], -1)[..., 0]
    e1 = np.take_along_axis(e, nxt[..., None], -1)[..., 0]
    with np.errstate(invalid="ignore", divide="ignore"):
        frac = np.where(np.isfinite(e0) & (e0 > e1), (e0 - tol) / (e0 - e1), 1.0)
    crossing = t[last] + frac * (t[nxt] - t[last])
    too_late = t[-1] - crossing < hold * (t[-1] - t[0])
    return np.where(~any_out, t[0], np.where(ends_outside | too_late, np.inf, crossing))


STEADY_STATE = "the last third of the run"
"""What "steady state" means everywhere in the project (`steady_mask`), in words for reports."""


def steady_mask(t):
    """The steady state: the samples in the last third of the run, t >= t_0 + 2 (t_end - t_0) / 3.

    The project's one definition: the ``ss_*`` metrics and `wheel_chattering` here, the tuner's
    steady term and requirements (`tuning.objective`, `tuning.requirements`), the physics plant's
    report (`verify.physics`), the paper reproduction (`verify.paper`) and the campaigns
    (`verify.campaign`) all take their window from it: a window that starts late keeps the
    transient out of the steady-state numbers.

    Examples
    --------
    >>> steady_mask(np.arange(7.0)).tolist()
    [False, False, False, False, True, True, True]
    """
    t = np.asarray(t, dtype=float)
    return t >= t[0] + 2 * (t[-1] - t[0]) / 3


def steady_peak(t, error):
    """Peak |error| over the steady state (`steady_mask`), along the last axis."""
    return np.max(np.abs(np.asarray(error)[..., steady_mask(t)]), axis=-1)


def steady_rms(t, error):
    """RMS of ``error`` over the steady state (`steady_mask`), along the last axis."""
    e = np.asarray(error)[..., steady_mask(t)]
    with np.errstate(over="ignore"):  # a diverged run's RMS is inf, not a warning
        return np.sqrt(np.mean(e * e, axis=-1))


def total_variation(u):
    """sum_k |u_{k+1} - u_k| along the last axis."""
    return np.sum(np.abs(np.diff(np.asarray(u, dtype=float), axis=-1)), axis=-1)


def position_error(result):
    """|p_d - p| of a `verify.sim.simulate.BatchResult`, shape (N, n_t)."""
    return np.hypot(result.xd - result.x, result.yd - result.y)


def off_path_error(result):
    """Signed offset of the robot normal to the reference heading (m, + left of the path), shape (N, n_t).

    The part of the position error that leaves the path: the along-track part is the robot running
    early or late on it.
    """
    th = result.thetad
    return -(result.x - result.xd) * np.sin(th) + (result.y - result.yd) * np.cos(th)


OSCILLATION_PAD = 8
"""Zero-padding factor of `oscillation`'s spectrum (a peak between two bins loses at most ~1 %, not 15 %)."""


def oscillation(t, error):
    """Amplitude of the largest spectral peak of ``error`` over the steady state (`steady_mask`), along the last axis.

    The mean (the steady offset) and the linear trend are removed, a Hann window applied and the
    spectrum zero-padded (`OSCILLATION_PAD`); the amplitude is 2 |X_k| / sum(window) at the largest
    bin above zero frequency: a sine's own amplitude (in the error's unit). A steady offset or a
    slow drift scores 0; a limit cycle (e.g. a 0.6 Hz oscillation of a loop with too little margin)
    its amplitude. nan or inf anywhere in the window gives inf.

    Examples
    --------
    >>> t = np.arange(0.0, 30.0, 0.01)
    >>> e = 0.004 + 0.002 * np.sin(2 * np.pi * 0.6 * t)  # a 2 mm, 0.6 Hz oscillation about a 4 mm offset
    >>> round(float(oscillation(t, e)), 4), float(oscillation(t, np.full_like(t, 0.004)))
    (0.002, 0.0)
    """
    t = np.asarray(t, dtype=float)
    window = steady_mask(t)
    e = np.asarray(error, dtype=float)[..., window]
    s = t[window] - t[window].mean()
    finite = np.all(np.isfinite(e), axis=-1)
    if e.shape[-1] < 3:  # no spectrum in a window of two samples
        return np.where(finite, 0.0, np.inf)
    e = np.where(np.isfinite(e), e, 0.0)
    e = e - e.mean(axis=-1, keepdims=True)
    e = e - (e @ s / (s @ s))[..., None] * s  # the trend: a drift is not an oscillation
    w = np.hanning(e.shape[-1])
    spectrum = np.abs(np.fft.rfft(e * w, n=OSCILLATION_PAD * e.shape[-1], axis=-1))[..., 1:]
    peak = 2 * np.max(spectrum, axis=-1) / np.sum(w)
    return np.where(finite, np.where(peak < 1e-15, 0.0, peak), np.inf)


def heading_error(result):
    """wrap(theta_d - theta) in radians, shape (N, n_t)."""
    return wrap(result.thetad - result.theta)


def batch_metrics(result):
    """Every metric of `METRICS` for each run of a `BatchResult`: dict name -> (N,) array."""
    t = result.t
    e = position_error(result)
    h = np.degrees(np.abs(heading_error(result)))
    wheel = result.wheel_radius[:, None] * np.maximum(np.abs(result.wl), np.abs(result.wr))
    return {
        "pos_err_0.6": value_at(t, e, 0.6),
        "pos_err_1.0": value_at(t, e, 1.0),
        "head_err_0.6": value_at(t, h, 0.6),
        "head_err_1.0": value_at(t, h, 1.0),
        "settle_2mm": settling_time(t, e),
        "ss_peak": steady_peak(t, e),
        "ss_rms": steady_rms(t, e),
        "ss_peak_x": steady_peak(t, result.xd - result.x),
        "ss_peak_y": steady_peak(t, result.yd - result.y),
        "ss_head_peak": steady_peak(t, h),
        "peak_wheel_speed": np.max(wheel, axis=-1),
        "tv_v": total_variation(result.v),
        "tv_w": total_variation(result.w),
        "singular_steps": np.sum(result.singular, axis=-1).astype(float),
        "saturated_steps": np.sum(result.saturated, axis=-1).astype(float),
        "domain_use": domain_use(result),
    }


def run_gains(result):
    """The gains (N, 7) each run of a `BatchResult` ran with: its ``gains`` when given, else its scenarios'."""
    if getattr(result, "gains", None) is not None:
        return np.asarray(result.gains, dtype=float)
    return np.array([s.controller.gains.as_tuple() for s in result.scenarios], dtype=float)


def domain_use(result, index=slice(None)):
    """c max_k |X_e,k| of runs ``index``: the along-track error X_e (Eq. 20 at the true pose, in the frame of
    the controller's sigma) as a share of the law's domain radius 1/c, largest over the run (unitless).

    The law divides by 1 + c X_e: at 1 an error that size behind the robot lies on the singular set.
    Lower is better; a large c shrinks the domain, and the errors the runs start from and meet fill it.
    """
    along = _ALONG_TRACK(result.x[index], result.y[index], result.theta[index], result.xd[index],
                         result.yd[index], result.sigma_est[index])
    return run_gains(result)[index, GAIN_NAMES.index("c")] * np.max(np.abs(along), axis=-1)


def wheel_chattering(t, u_left, u_right):
    """Wheel surface-speed total variation per second over the steady state (`steady_mask`).

    sum_k (|u_L,k+1 - u_L,k| + |u_R,k+1 - u_R,k|) over consecutive samples inside `steady_mask`,
    divided by the window's length (m/s per s). ``u_*`` are applied surface speeds R_c omega.

    Examples
    --------
    >>> t = np.arange(4.0)
    >>> float(wheel_chattering(t, np.array([0., 0., 1., 0.]), np.zeros(4)))
    1.0
    """
    t = np.asarray(t, dtype=float)
    window = steady_mask(t)
    pair = window[1:] & window[:-1]
    tv = np.abs(np.diff(u_left, axis=-1)) + np.abs(np.diff(u_right, axis=-1))
    span = t[window][-1] - t[window][0]
    return np.sum(tv[..., pair], axis=-1) / span


def flagged_time(t, flags):
    """Time (s) spent with a per-sample flag set (saturated, singular): flagged samples times the period.

    Examples
    --------
    >>> float(flagged_time(np.arange(5) * 0.01, np.array([0, 1, 1, 0, 0], dtype=bool)))
    0.02
    """
    t = np.asarray(t, dtype=float)
    return np.sum(np.asarray(flags, dtype=float), axis=-1) * (t[1] - t[0])
