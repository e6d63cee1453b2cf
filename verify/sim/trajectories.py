"""Reference trajectories with analytic derivatives: circle (the paper's), figure-eight, waypoints, line.

Every trajectory gives X_d(t), Y_d(t) and their first and second time derivatives; the
feed-forward of Eq. 13 follows from them: theta_d = atan2(Y', X') (unwrapped along time),
v_d = |p'|, omega_d = (X' Y'' - Y' X'') / v_d^2.
"""
import math
from functools import lru_cache
from typing import Annotated, ClassVar, Literal

import numpy as np
from pydantic import AfterValidator, BeforeValidator, Field, model_validator
from scipy.interpolate import CubicSpline

from common.errors import UserError
from common.schema import Flag, Number, Record, parse

from .line_arc import LineArc
from .trajectory_base import PlanTable, Point, SpeedPlanFile, StartAccel, Trajectory

__all__ = ["Circle", "FigureEight", "Line", "LineArc", "Trajectory", "Waypoints", "make_trajectory"]

def _listed(value):
    """An array of points as the nested lists a file holds."""
    return value.tolist() if isinstance(value, np.ndarray) else value


def _turning(omega):
    if omega == 0:
        raise ValueError("must not be 0")
    return omega


TurnRate = Annotated[Number, AfterValidator(_turning)]
"""A turn rate w (rad/s) that is not 0 (a circle or figure-eight needs one)."""


class Circle(Trajectory):
    """X_d = c_x + R sin(w t + phi), Y_d = c_y + R cos(w t + phi): the paper's circle at R = w = 1
    (clockwise; theta_d = -t, v_d = 1, omega_d = -1)."""

    kind: Literal["circle"] = Field("circle", description="the paper's circle")
    radius: Number = Field(1.0, gt=0, description="R (m)")
    omega: TurnRate = Field(1.0, description="w (rad/s), not 0; positive: clockwise, as in the paper")
    center: Point = Field((0.0, 0.0), description="[c_x, c_y] (m)")
    phase_deg: Number = Field(0.0, description="phi (deg): where on the circle the reference starts")
    start_accel: StartAccel = None
    speed_plan: SpeedPlanFile = None
    plan: PlanTable = None
    omit_default: ClassVar[tuple] = ("center", "phase_deg")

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


class Line(Trajectory):
    """Straight line X_d = x0 + v t cos(psi), Y_d = y0 + v t sin(psi), omega_d = 0 (e.g. a contour
    line on a slope)."""

    kind: Literal["line"] = Field("line", description="a straight line")
    start: Point = Field((0.0, 0.0), description="[x0, y0] (m)")
    heading_deg: Number = Field(0.0, description="psi: azimuth of the line (deg from +X)")
    speed: Number = Field(1.0, gt=0, description="v (m/s)")
    start_accel: StartAccel = None
    speed_plan: SpeedPlanFile = None
    plan: PlanTable = None

    def derivatives(self, t):
        t = np.asarray(t, dtype=float)
        psi = math.radians(self.heading_deg)
        vx, vy = self.speed * math.cos(psi), self.speed * math.sin(psi)
        zero = np.zeros_like(t)
        return self.start[0] + vx * t, self.start[1] + vy * t, zero + vx, zero + vy, zero, zero

    def heading(self, t, dx, dy):
        return np.full(np.shape(t), math.radians(self.heading_deg))


class FigureEight(Trajectory):
    """Gerono lemniscate X_d = A sin(w t), Y_d = (A/2) sin(2 w t) ('twisted pair'); its speed never
    vanishes."""

    kind: Literal["figure_eight"] = Field("figure_eight", description="a figure-eight")
    size: Number = Field(2.0, gt=0, description="A (m): half the width")
    omega: TurnRate = Field(0.5, description="w (rad/s), not 0")
    start_accel: StartAccel = None
    speed_plan: SpeedPlanFile = None
    plan: PlanTable = None

    def derivatives(self, t):
        A, w = self.size, self.omega
        s1, c1 = np.sin(w * t), np.cos(w * t)
        s2, c2 = np.sin(2 * w * t), np.cos(2 * w * t)
        return (A * s1, A / 2 * s2, A * w * c1, A * w * c2, -A * w * w * s1, -2 * A * w * w * s2)


class Waypoints(Trajectory):
    """Cubic spline through waypoints, timed by chord length at a nominal speed: periodic and smooth
    everywhere if closed (it returns to the first point and repeats), else a natural spline defined
    up to the end of the path only."""

    kind: Literal["waypoints"] = Field("waypoints", description="a spline through waypoints")
    points: Annotated[tuple[Point, ...], BeforeValidator(_listed)] = Field(
        min_length=3, description="at least 3 [x, y] pairs (m), consecutive ones different; a closed path does "
        "not repeat the first point")
    speed: Number = Field(1.0, gt=0, description="nominal speed (m/s): the chord length per second")
    closed: Flag = Field(True, description="true: the path returns to the first point and repeats")
    start_accel: StartAccel = None
    speed_plan: SpeedPlanFile = None
    plan: PlanTable = None

    @model_validator(mode="after")
    def _distinct(self):
        pts = np.asarray(self.points, dtype=float)
        if np.any(np.hypot(*np.diff(pts, axis=0).T) == 0):
            raise ValueError("points: consecutive waypoints must differ")
        if self.closed and np.all(pts[0] == pts[-1]):
            raise ValueError("points: a closed path returns to the first point by itself; drop the repeat")
        return self

    @property
    def spline(self):
        """(knot times, the `CubicSpline`) of the path."""
        return _waypoint_spline(tuple(map(tuple, self.points)), self.speed, self.closed)

    @property
    def path_period(self):
        return float(self.spline[0][-1])

    def derivatives(self, t):
        t = np.asarray(t, dtype=float)
        spline = self.spline[1]
        tau = np.mod(t, self.path_period) if self.closed else t
        p, d1, d2 = spline(tau), spline(tau, 1), spline(tau, 2)
        return p[..., 0], p[..., 1], d1[..., 0], d1[..., 1], d2[..., 0], d2[..., 1]


@lru_cache(maxsize=256)
def _waypoint_spline(points, speed, closed):
    pts = np.asarray(points, dtype=float)
    if closed:
        pts = np.vstack([pts, pts[:1]])
    chords = np.hypot(*np.diff(pts, axis=0).T)
    knots = np.concatenate([[0.0], np.cumsum(chords)]) / speed
    return knots, CubicSpline(knots, pts, bc_type="periodic" if closed else "natural")


TRAJECTORY_MODELS = (Circle, FigureEight, Waypoints, Line, LineArc)
TRAJECTORY_KINDS = {m.model_fields["kind"].default: " ".join(m.__doc__.split()) for m in TRAJECTORY_MODELS}
"""Every trajectory kind and what it is (the models' docstrings)."""
AnyTrajectory = Annotated[Circle | FigureEight | Waypoints | Line | LineArc, Field(discriminator="kind")]
"""A scenario's ``[trajectory]`` table: one of `TRAJECTORY_MODELS`, chosen by ``kind``."""


class _TrajectoryTable(Record):
    trajectory: AnyTrajectory


def make_trajectory(table, where="trajectory"):
    """Build a `Trajectory` from a ``[trajectory]`` table; `UserError` names the bad field.

    ``where`` is what the user calls the table (``x.toml: trajectory``, ``paths.circle``).

    Examples
    --------
    >>> make_trajectory({"kind": "line", "speed": 0.5}).params()
    {'kind': 'line', 'start': [0.0, 0.0], 'heading_deg': 0.0, 'speed': 0.5}
    >>> make_trajectory({"kind": "circle", "radius": -1.0}, "paths.circle")
    Traceback (most recent call last):
    ...
    common.errors.UserError: paths.circle.radius: must be > 0, got -1.0
    """
    if not isinstance(table, dict):
        raise UserError(f"{where}: expected a table")
    try:
        return parse(_TrajectoryTable, {"trajectory": table}).trajectory
    except UserError as err:
        raise UserError(where + str(err).removeprefix("trajectory")) from None
