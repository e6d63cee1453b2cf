"""The path a logged run drove, as a scenario trajectory: a straight line, a circle, or waypoints.

`fit_path` tries, in this order, a least-squares line (every point within `LINE_TOL` of it and
the heading turning less than 20 deg), a least-squares circle (algebraic Kasa fit, RMS radial
residual under `CIRCLE_TOL` of the radius, at least a quarter turn about its centre, always in one
direction), and
otherwise open waypoints resampled along the logged path every `WAYPOINT_SPACING` metres (which
also smooths the pose noise). The nominal speed is the distance along the fitted path over the
logged time (not the sum of the noisy sample-to-sample steps, which pose noise lengthens).
"""
import math

import numpy as np

from verify.sim.trajectories import Circle, Line, Waypoints

LINE_TOL = 0.05
"""Largest distance (m) of a logged point from a fitted straight line."""
CIRCLE_TOL = 0.02
"""Largest RMS radial residual of a circle fit, relative to its radius."""
WAYPOINT_SPACING = 0.5
"""Spacing (m) of the waypoints resampled along a logged path."""


def _line(x, y, heading):
    p = np.stack([x, y], axis=1)
    mean = p.mean(axis=0)
    _, _, vt = np.linalg.svd(p - mean, full_matrices=False)
    d = vt[0]
    if np.dot(p[-1] - p[0], d) < 0:
        d = -d
    dist = np.abs((p - mean) @ np.array([-d[1], d[0]]))
    turned = np.ptp(heading)
    start = mean + np.dot(p[0] - mean, d) * d
    return start, d, float(np.max(dist)), float(turned)


def _circle(x, y):
    A = np.stack([x, y, np.ones_like(x)], axis=1)
    sol, *_ = np.linalg.lstsq(A, x * x + y * y, rcond=None)
    cx, cy = sol[0] / 2, sol[1] / 2
    r = math.sqrt(max(sol[2] + cx * cx + cy * cy, 0.0))
    radial = np.hypot(x - cx, y - cy) - r
    return cx, cy, r, float(np.sqrt(np.mean(radial ** 2)))


def fit_path(t, x, y, theta):
    """A `verify.sim.trajectories` trajectory for the logged path, and a one-line description.

    ``theta`` decides only the line test (how far the heading turned); the circle's direction
    comes from the positions.

    Parameters
    ----------
    t, x, y, theta : array_like
        Logged time (s), position (m) and heading (rad) after any skipped start.

    Returns
    -------
    trajectory : Trajectory
        Line, Circle (centre, radius, direction and phase from the log) or open Waypoints; its
        reference at t = 0 is near the first logged point.
    description : str

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0, 10, 201)
    >>> traj, text = fit_path(t, 1 + t, 2 + 0 * t, 0 * t)
    >>> traj.kind, traj.params()["speed"], text.split(":")[0]
    ('line', 1.0, 'straight line')
    """
    t, x, y = (np.asarray(a, dtype=float) for a in (t, x, y))
    heading = np.unwrap(np.asarray(theta, dtype=float))
    duration = float(t[-1] - t[0])
    start, d, dev, turned = _line(x, y, heading)
    if dev <= LINE_TOL and turned < math.radians(20.0):
        speed = float(np.dot([x[-1] - x[0], y[-1] - y[0]], d)) / duration
        psi = math.degrees(math.atan2(d[1], d[0]))
        return Line(tuple(start), psi, speed), (f"straight line: from ({start[0]:.3f}, {start[1]:.3f}) m along "
                                                f"{psi:.2f} deg at {speed:.3f} m/s (max deviation {dev * 1000:.1f} mm)")
    cx, cy, r, rms = _circle(x, y)
    # The angle around the centre, on a coarse grid (pose noise must not fake a reversal).
    polar = np.unwrap(np.arctan2(x - cx, y - cy))[:: max(1, len(x) // 50)]
    step = np.diff(polar)
    one_way = np.all(step > 0) or np.all(step < 0)
    if r > 0 and rms <= CIRCLE_TOL * r and abs(polar[-1] - polar[0]) >= math.pi / 2 and one_way:
        clockwise = polar[-1] > polar[0]  # X = R sin(a), Y = R cos(a): a grows clockwise
        omega = (polar[-1] - polar[0]) / float(t[:: max(1, len(x) // 50)][-1] - t[0])
        speed = abs(omega) * r
        # Circle: X = c_x + R sin(w t + phi), Y = c_y + R cos(w t + phi).
        phase = math.degrees(math.atan2(x[0] - cx, y[0] - cy))
        traj = Circle(r, omega, (cx, cy), phase)
        return traj, (f"circle: centre ({cx:.3f}, {cy:.3f}) m, radius {r:.3f} m, "
                      f"{'clockwise' if clockwise else 'counter-clockwise'} at {speed:.3f} m/s "
                      f"(radial RMS {rms * 1000:.1f} mm)")
    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])
    length = float(s[-1])  # pose noise lengthens this; the resampled path below is shorter
    count = max(3, int(length // WAYPOINT_SPACING) + 1)
    knots = np.linspace(0.0, length, count)
    pts = np.stack([np.interp(knots, s, x), np.interp(knots, s, y)], axis=1)
    keep = np.concatenate([[True], np.hypot(*np.diff(pts, axis=0).T) > 1e-9])
    speed = float(np.sum(np.hypot(*np.diff(pts[keep], axis=0).T))) / duration
    traj = Waypoints(pts[keep], speed, closed=False)
    return traj, f"open waypoints: {int(keep.sum())} points every {length / (count - 1):.3f} m at {speed:.3f} m/s"
