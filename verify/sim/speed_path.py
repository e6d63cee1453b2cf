"""The fixed path of a speed plan, taken from any trajectory through its public interface.

`path_from_trajectory` samples the nominal reference (X_d, Y_d, theta_d, v_d, omega_d) of a
`verify.sim.trajectories.Trajectory` densely in time, integrates the arc length
s(t) = int v_d dt, and evaluates the reference again at the times where s reaches N equally
spaced values: every point lies exactly on the path, with the trajectory's own heading and
curvature kappa = omega_d / v_d (exact geometry for every kind; only s(t) is a quadrature,
trapezoidal on 20 samples per path point). The nominal speed v_d at each point is the plan's
speed cap. A start ramp (``start_accel``) is a hand-picked speed profile itself: the plan keeps
the same stretch of path and takes the speeds of the path without the ramp (``inner``).

Examples
--------
>>> from verify.sim.trajectories import Circle
>>> path = path_from_trajectory(Circle(5.0, 0.2), 10.0, 5)
>>> [round(float(v), 6) for v in path.s], round(float(path.kappa[0]), 6), round(float(path.v_nom[0]), 6)
([0.0, 2.5, 5.0, 7.5, 10.0], -0.2, 1.0)
"""
from dataclasses import dataclass

import numpy as np

from common.errors import UserError

SAMPLES_PER_POINT = 20
"""Time samples of the nominal reference per path point for the arc-length quadrature."""


@dataclass(frozen=True)
class PlanPath:
    """A path sampled at N points: arc length s (m, increasing from 0), pose x, y (m), heading
    theta (rad, continuous), signed curvature kappa (1/m, > 0 turning left) and the nominal speed
    v_nom (m/s) the plan may not exceed. All arrays of shape (N,)."""

    s: np.ndarray
    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    kappa: np.ndarray
    v_nom: np.ndarray

    def __post_init__(self):
        arrays = [np.asarray(getattr(self, k), dtype=float) for k in ("s", "x", "y", "theta", "kappa", "v_nom")]
        n = arrays[0].shape
        if len(n) != 1 or n[0] < 3 or any(a.shape != n for a in arrays):
            raise UserError("speed plan path: s, x, y, theta, kappa, v_nom must be 1-D arrays of one length >= 3")
        if not np.all(np.diff(arrays[0]) > 0):
            raise UserError("speed plan path: s must increase strictly")
        if not all(np.all(np.isfinite(a)) for a in arrays[:4]) or not np.all(arrays[5] >= 0):
            raise UserError("speed plan path: s, x, y, theta must be finite and v_nom >= 0")
        for k, a in zip(("s", "x", "y", "theta", "kappa", "v_nom"), arrays):
            object.__setattr__(self, k, a)

    def where(self, i):
        """Text naming path point ``i``: ``s = 3.2 m (x 1.00, y -2.00)``."""
        return f"s = {self.s[i]:.3g} m (x {self.x[i]:.2f}, y {self.y[i]:.2f})"


def path_from_trajectory(trajectory, duration, n_points):
    """The path a trajectory's nominal reference covers over ``duration`` s, at ``n_points`` points.

    A curvature that is not finite (the nominal speed is zero inside the path: a turn on the
    spot) is kept as it is; `verify.sim.speed_plan.plan_speed` names it.
    """
    if getattr(trajectory, "start_accel", None) is not None:  # the stretch of path the ramped run covers
        duration = float(trajectory.warp(np.array(duration))[0])
        trajectory = trajectory.inner
    t, s = _arc_length(trajectory, duration, SAMPLES_PER_POINT * (n_points - 1) + 1)
    if not s[-1] > 0:
        raise UserError("speed plan: the trajectory does not move over the scenario's duration")
    grid = np.linspace(0.0, s[-1], n_points)
    ref = trajectory.reference(_time_at(grid, t, s))
    with np.errstate(divide="ignore", invalid="ignore"):
        kappa = ref[:, 4] / ref[:, 3]
    return PlanPath(grid, ref[:, 0], ref[:, 1], np.unwrap(ref[:, 2]), kappa, ref[:, 3])


def _arc_length(trajectory, duration, samples):
    """(t, s): ``samples`` times over [0, ``duration``] and the nominal arc length there (trapezoidal)."""
    t = np.linspace(0.0, duration, samples)
    v = trajectory.reference(t)[:, 3]
    return t, np.concatenate([[0.0], np.cumsum((v[1:] + v[:-1]) / 2 * np.diff(t))])


def _time_at(s_values, t, s):
    """The nominal time at which the arc length reaches each of ``s_values``."""
    moving = np.concatenate([[True], np.diff(s) > 0])  # np.interp needs increasing abscissae
    return np.interp(s_values, s[moving], t[moving])


def path_points(trajectory, s_values):
    """(x, y) of the trajectory's path at arc lengths ``s_values`` (m, increasing from 0), or None where
    the path (an open one: ``closed`` False) ends before them. The speed profile does not matter: a start
    ramp is left out.

    Examples
    --------
    >>> from verify.sim.trajectories import Circle
    >>> x, y = path_points(Circle(2.0, 0.5), np.array([0.0, np.pi]))   # a quarter of the 2 m circle
    >>> np.round(x, 6).tolist(), np.round(y, 6).tolist()
    ([0.0, 2.0], [2.0, 0.0])
    """
    if getattr(trajectory, "start_accel", None) is not None:
        trajectory = trajectory.inner
    s_max, samples = float(s_values[-1]), SAMPLES_PER_POINT * max(len(s_values), 50)
    v0 = float(trajectory.reference(np.array([0.0]))[0, 3])
    horizon = max(s_max / v0 if v0 > 0 else 1.0, 1e-3)
    end = trajectory.period if getattr(trajectory, "closed", True) is False else np.inf
    for _ in range(40):  # lengthen the stretch until it covers s_max
        t, s = _arc_length(trajectory, min(horizon, end), samples)
        if s[-1] >= s_max * (1 - 1e-9) or horizon >= end:
            break
        horizon *= 2
    if s[-1] < s_max * (1 - 1e-6):
        return None
    ref = trajectory.reference(_time_at(s_values, t, s))
    return ref[:, 0], ref[:, 1]
