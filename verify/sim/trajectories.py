"""Reference trajectories with analytic derivatives: circle (the paper's), figure-eight, waypoints, line.

Every trajectory gives X_d(t), Y_d(t) and their first and second time derivatives; the
feed-forward of Eq. 13 follows from them: theta_d = atan2(Y', X') (unwrapped along time),
v_d = |p'|, omega_d = (X' Y'' - Y' X'') / v_d^2.
"""
import math

import numpy as np
from scipy.interpolate import CubicSpline

from common.errors import UserError
from common.validate import table_number

TRAJECTORY_KINDS = {
    "circle": "X_d = R sin(w t), Y_d = R cos(w t): the paper's circle at R = w = 1 (clockwise)",
    "figure_eight": "Gerono lemniscate X_d = A sin(w t), Y_d = (A/2) sin(2 w t) ('twisted pair')",
    "waypoints": "cubic spline through waypoints at constant nominal speed (periodic if closed)",
    "line": "straight line X_d = x0 + v t cos(psi), Y_d = y0 + v t sin(psi) (e.g. a contour line on a slope)",
}


class Trajectory:
    """Base class: subclasses implement `derivatives`; `reference` builds Eq. 13's inputs."""

    kind = ""

    def derivatives(self, t):
        """(X, Y, X', Y', X'', Y'') at times ``t`` (any shape)."""
        raise NotImplementedError

    def heading(self, t, dx, dy):
        """theta_d: atan2 of the velocity, unwrapped along a 1-D time axis."""
        theta = np.arctan2(dy, dx)
        return np.unwrap(theta) if np.ndim(theta) == 1 and theta.size > 1 else theta

    def reference(self, t):
        """Reference (X_d, Y_d, theta_d, v_d, omega_d) stacked on a last axis of length 5."""
        t = np.asarray(t, dtype=float)
        x, y, dx, dy, ddx, ddy = self.derivatives(t)
        v2 = dx * dx + dy * dy
        theta = self.heading(t, dx, dy)
        return np.stack([x, y, theta, np.sqrt(v2), (dx * ddy - dy * ddx) / v2], axis=-1)

    def params(self):
        """The scenario-file table that rebuilds this trajectory."""
        raise NotImplementedError


class Circle(Trajectory):
    """X_d = c_x + R sin(w t + phi), Y_d = c_y + R cos(w t + phi); at R = w = 1, c = 0, phi = 0:
    theta_d = -t, v_d = 1, omega_d = -1 (the paper's circle)."""

    kind = "circle"

    def __init__(self, radius=1.0, omega=1.0, center=(0.0, 0.0), phase_deg=0.0):
        self.radius, self.omega = float(radius), float(omega)
        self.center = (float(center[0]), float(center[1]))
        self.phase_deg = float(phase_deg)

    def derivatives(self, t):
        R, w = self.radius, self.omega
        a = w * np.asarray(t, dtype=float) + math.radians(self.phase_deg)
        s, c = np.sin(a), np.cos(a)
        return (self.center[0] + R * s, self.center[1] + R * c, R * w * c, -R * w * s, -R * w * w * s,
                -R * w * w * c)

    def heading(self, t, dx, dy):
        # Analytic and continuous: the velocity direction (cos a, -sin a) turns at -w.
        return -self.omega * np.asarray(t, dtype=float) - math.radians(self.phase_deg) + \
            (math.pi if self.omega < 0 else 0.0)

    def params(self):
        out = {"kind": self.kind, "radius": self.radius, "omega": self.omega}
        if self.center != (0.0, 0.0):
            out["center"] = list(self.center)
        if self.phase_deg != 0.0:
            out["phase_deg"] = self.phase_deg
        return out


class Line(Trajectory):
    """Straight line from ``start`` along azimuth ``heading_deg`` at constant ``speed`` (omega_d = 0)."""

    kind = "line"

    def __init__(self, start=(0.0, 0.0), heading_deg=0.0, speed=1.0):
        self.start = (float(start[0]), float(start[1]))
        self.heading_deg, self.speed = float(heading_deg), float(speed)

    def derivatives(self, t):
        t = np.asarray(t, dtype=float)
        psi = math.radians(self.heading_deg)
        vx, vy = self.speed * math.cos(psi), self.speed * math.sin(psi)
        zero = np.zeros_like(t)
        return self.start[0] + vx * t, self.start[1] + vy * t, zero + vx, zero + vy, zero, zero

    def heading(self, t, dx, dy):
        return np.full(np.shape(t), math.radians(self.heading_deg))

    def params(self):
        return {"kind": self.kind, "start": list(self.start), "heading_deg": self.heading_deg, "speed": self.speed}


class FigureEight(Trajectory):
    """Gerono lemniscate X_d = A sin(w t), Y_d = (A/2) sin(2 w t); speed never vanishes."""

    kind = "figure_eight"

    def __init__(self, size=2.0, omega=0.5):
        self.size, self.omega = float(size), float(omega)

    def derivatives(self, t):
        A, w = self.size, self.omega
        s1, c1 = np.sin(w * t), np.cos(w * t)
        s2, c2 = np.sin(2 * w * t), np.cos(2 * w * t)
        return (A * s1, A / 2 * s2, A * w * c1, A * w * c2, -A * w * w * s1, -2 * A * w * w * s2)

    def params(self):
        return {"kind": self.kind, "size": self.size, "omega": self.omega}


class Waypoints(Trajectory):
    """Cubic spline through waypoints, timed by chord length at a nominal ``speed``.

    ``closed``: the path returns to the first point and repeats (periodic spline, smooth
    everywhere); otherwise a natural spline, defined up to `period` only.
    """

    kind = "waypoints"

    def __init__(self, points, speed=1.0, closed=True):
        pts = np.asarray(points, dtype=float)
        self.points, self.speed, self.closed = pts, float(speed), bool(closed)
        if closed:
            pts = np.vstack([pts, pts[:1]])
        chords = np.hypot(*np.diff(pts, axis=0).T)
        knots = np.concatenate([[0.0], np.cumsum(chords)]) / self.speed
        self.period = float(knots[-1])
        self.spline = CubicSpline(knots, pts, bc_type="periodic" if closed else "natural")

    def derivatives(self, t):
        t = np.asarray(t, dtype=float)
        tau = np.mod(t, self.period) if self.closed else t
        p, d1, d2 = self.spline(tau), self.spline(tau, 1), self.spline(tau, 2)
        return p[..., 0], p[..., 1], d1[..., 0], d1[..., 1], d2[..., 0], d2[..., 1]

    def params(self):
        return {"kind": self.kind, "points": self.points.tolist(), "speed": self.speed, "closed": self.closed}


def _number(table, key, default, where, positive=False, nonzero=False):
    return table_number(table, key, where, float(default), low=0.0 if positive else None, low_open=positive, nonzero=nonzero)


def _point(table, key, default, where):
    value = table.get(key, default)
    ok = isinstance(value, (list, tuple)) and len(value) == 2 and all(
        not isinstance(v, bool) and isinstance(v, (int, float)) and math.isfinite(v) for v in value)
    if not ok:
        raise UserError(f"{where}.{key}: expected a finite [x, y] pair in m, got {value!r}")
    return float(value[0]), float(value[1])


def _check_keys(table, allowed, where):
    extra = sorted(set(table) - set(allowed))
    if extra:
        raise UserError(f"{where}.{extra[0]}: unknown key (allowed: {', '.join(sorted(allowed))})")


class SoftStart(Trajectory):
    """A trajectory that starts from rest: the reference accelerates at ``start_accel`` (m/s^2).

    Time is warped, tau(t) = t^2 / (2 T) for t < T and t - T / 2 after, T = v_0 / start_accel
    with v_0 the wrapped trajectory's speed at t = 0: the reference pose runs along the same
    path, v_d and omega_d are scaled by tau'(t) = min(1, t / T). A robot standing at the start
    of such a reference is asked for no step in speed (traction-aware start-up): the command
    follows the reference's acceleration instead of the law's reaction to a lag.

    Examples
    --------
    >>> ref = SoftStart(Circle(3.0, 0.4), 1.0).reference(np.array([0.0, 0.6, 1.2, 2.0]))
    >>> np.round(ref[:, 3], 3).tolist()   # v_d: 0, then 1 m/s^2 up to the circle's 1.2 m/s
    [0.0, 0.6, 1.2, 1.2]
    """

    def __init__(self, inner, start_accel):
        self.inner, self.start_accel = inner, float(start_accel)
        self.kind = inner.kind
        self.ramp_time = float(inner.reference(np.array([0.0]))[0, 3]) / self.start_accel
        self.closed = getattr(inner, "closed", True)
        if hasattr(inner, "period"):
            self.period = inner.period + self.ramp_time / 2

    def warp(self, t):
        """(tau, tau') at times ``t``."""
        t = np.asarray(t, dtype=float)
        T = self.ramp_time
        if T <= 0:
            return t, np.ones_like(t)
        return np.where(t < T, t * t / (2 * T), t - T / 2), np.clip(t / T, 0.0, 1.0)

    def reference(self, t):
        tau, rate = self.warp(t)
        ref = self.inner.reference(tau)
        return np.concatenate([ref[..., :3], ref[..., 3:] * rate[..., None]], axis=-1)

    def params(self):
        return {**self.inner.params(), "start_accel": self.start_accel}


def make_trajectory(table, where="trajectory"):
    """Build a `Trajectory` from a scenario table; `UserError` names the bad field.

    Any kind takes ``start_accel`` (m/s^2): the reference then starts from rest (`SoftStart`).
    """
    if not isinstance(table, dict):
        raise UserError(f"{where}: expected a table")
    if "start_accel" in table:
        inner = make_trajectory({k: v for k, v in table.items() if k != "start_accel"}, where)
        return SoftStart(inner, _number(table, "start_accel", 1.0, where, positive=True))
    kind = table.get("kind")
    if kind is None:
        raise UserError(f"{where}.kind: missing (one of {', '.join(TRAJECTORY_KINDS)})")
    if kind not in TRAJECTORY_KINDS:
        raise UserError(f"{where}.kind: unknown trajectory {kind!r}; choose one of {', '.join(TRAJECTORY_KINDS)}")
    if kind == "circle":
        _check_keys(table, {"kind", "radius", "omega", "center", "phase_deg"}, where)
        return Circle(_number(table, "radius", 1.0, where, positive=True),
                      _number(table, "omega", 1.0, where, nonzero=True),
                      _point(table, "center", (0.0, 0.0), where), _number(table, "phase_deg", 0.0, where))
    if kind == "line":
        _check_keys(table, {"kind", "start", "heading_deg", "speed"}, where)
        return Line(_point(table, "start", (0.0, 0.0), where), _number(table, "heading_deg", 0.0, where),
                    _number(table, "speed", 1.0, where, positive=True))
    if kind == "figure_eight":
        _check_keys(table, {"kind", "size", "omega"}, where)
        return FigureEight(_number(table, "size", 2.0, where, positive=True),
                           _number(table, "omega", 0.5, where, nonzero=True))
    _check_keys(table, {"kind", "points", "speed", "closed"}, where)
    points = table.get("points")
    try:
        pts = np.asarray(points, dtype=float)
    except (TypeError, ValueError):
        pts = None
    if pts is None or pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 3 or not np.all(np.isfinite(pts)):
        raise UserError(f"{where}.points: expected at least 3 finite [x, y] pairs")
    if np.any(np.hypot(*np.diff(pts, axis=0).T) == 0):
        raise UserError(f"{where}.points: consecutive waypoints must differ")
    closed = table.get("closed", True)
    if not isinstance(closed, bool):
        raise UserError(f"{where}.closed: expected true or false")
    if closed and np.all(pts[0] == pts[-1]):
        raise UserError(f"{where}.points: a closed path returns to the first point by itself; drop the repeat")
    return Waypoints(pts, _number(table, "speed", 1.0, where, positive=True), closed)
