"""The ``line_arc`` trajectory: straight segments joined by tangent arcs, at constant speed.

What field robots drive (racetracks, headland turns): the path is a chain of segments, each
a straight ``{ line = L }`` or a circular arc ``{ arc = R, angle_deg = phi }`` that starts tangent
to where the previous segment ends (phi signed: positive turns left). Its curvature is exact:
kappa = 0 on a line and sign(phi) / R on an arc, so the feed-forward of Eq. 13 is
v_d = speed and omega_d = v_d kappa, piecewise constant, never of the wrong sign (a spline
through the same corners overshoots and briefly turns the wrong way on the straights).

A path whose end meets its start (position and heading) is closed and repeats; otherwise it is
defined up to its end only (`period`), as an open waypoint path.

Examples
--------
>>> track = LineArc(start=(0.0, 0.0, 0.0), speed=1.0, segments=[
...     {"line": 4.0}, {"arc": 3.0, "angle_deg": 180}, {"line": 4.0}, {"arc": 3.0, "angle_deg": 180}])
>>> track.closed, round(track.path_length, 6)
(True, 26.849556)
>>> ref = track.reference(np.array([2.0, 4.0 + 3.0 * math.pi / 2]))
>>> np.round(ref, 6).tolist()   # mid-straight: omega 0; mid-arc: the top of the turn, omega = v / R
[[2.0, 0.0, 0.0, 1.0, 0.0], [7.0, 3.0, 1.570796, 1.0, 0.333333]]
"""
import math
from functools import lru_cache
from typing import ClassVar, Literal

import numpy as np
from pydantic import Field, model_validator

from common.schema import Number, Record

from .trajectory_base import PlanTable, SpeedPlanFile, StartAccel, Trajectory

CLOSURE_TOLERANCE = 1e-6
"""A path is closed when its end is within this fraction of its length of its start (and heading)."""


class Segment(Record):
    """One piece of a ``line_arc`` path: a straight ``line`` (its length) or an ``arc`` (its radius and
    turning angle); exactly one of the two."""

    line: Number | None = Field(None, gt=0, description="length of a straight segment (m)")
    arc: Number | None = Field(None, gt=0, description="radius of an arc (m), tangent to the segment before it")
    angle_deg: Number | None = Field(None, ge=-360, le=360, description="the arc's turning angle (deg), not 0: "
                                     "positive turns left (counter-clockwise), negative right")

    @model_validator(mode="after")
    def _one_kind(self):
        if (self.line is None) == (self.arc is None):
            raise ValueError("give one of line = length or arc = radius (with angle_deg)")
        if self.arc is not None and not self.angle_deg:
            raise ValueError("angle_deg: an arc needs a turning angle (deg, not 0)")
        if self.line is not None and self.angle_deg is not None:
            raise ValueError("angle_deg: only an arc turns")
        return self

    @property
    def length(self):
        """Arc length (m)."""
        return self.line if self.line is not None else self.arc * math.radians(abs(self.angle_deg))

    @property
    def curvature(self):
        """kappa (1/m): 0 on a line, +-1/R on an arc (positive: left)."""
        return 0.0 if self.line is not None else math.copysign(1.0 / self.arc, self.angle_deg)


class LineArc(Trajectory):
    """Straight segments joined by tangent arcs of given radii, at constant speed: exact curvature,
    omega_d = v kappa piecewise constant (racetracks, headland turns)."""

    kind: Literal["line_arc"] = Field("line_arc", description="lines joined by tangent arcs")
    start: tuple[Number, Number, Number] = Field((0.0, 0.0, 0.0), description="[x, y, heading_deg]: where the "
                                                 "path starts (m, m) and its direction there (deg from +X)")
    speed: Number = Field(1.0, gt=0, description="v (m/s) along the whole path")
    segments: tuple[Segment, ...] = Field(min_length=1, description="the pieces in order, e.g. "
                                          "[{ line = 10.0 }, { arc = 3.0, angle_deg = 180 }]")
    start_accel: StartAccel = None
    speed_plan: SpeedPlanFile = None
    plan: PlanTable = None
    keyword_only: ClassVar[tuple] = ("kind", "start_accel")

    @property
    def geometry(self):
        """(s0, x0, y0, psi0, kappa) per segment start, and the end (s, x, y, psi), as arrays."""
        return _geometry(self.start, tuple((g.length, g.curvature) for g in self.segments))

    @property
    def path_length(self):
        """Total arc length (m)."""
        return float(self.geometry[1][0])

    @property
    def closed(self):
        """True when the path ends where and as it starts: it then repeats."""
        (_, x0, y0, psi0, _), (s, x, y, psi) = self.geometry[0][:, 0], self.geometry[1]
        turn = (psi - psi0) / (2 * math.pi)
        return bool(math.hypot(x - x0, y - y0) <= CLOSURE_TOLERANCE * s and
                    abs(turn - round(turn)) <= CLOSURE_TOLERANCE and round(turn) != 0)

    @property
    def path_period(self):
        return self.path_length / self.speed

    def pose_at(self, s):
        """(x, y, psi, kappa) at arc lengths ``s`` (any shape; a closed path repeats, psi keeps turning)."""
        table, (length, _, _, psi_end) = self.geometry
        s = np.asarray(s, dtype=float)
        laps = np.floor(s / length) if self.closed else np.zeros_like(s)
        s_in = s - laps * length
        k = np.clip(np.searchsorted(table[0], s_in, side="right") - 1, 0, table.shape[1] - 1)
        s0, x0, y0, psi0, kappa = table[:, k]
        ds = s_in - s0
        psi = psi0 + kappa * ds
        straight = kappa == 0
        safe = np.where(straight, 1.0, kappa)
        x = np.where(straight, x0 + ds * np.cos(psi0), x0 + (np.sin(psi) - np.sin(psi0)) / safe)
        y = np.where(straight, y0 + ds * np.sin(psi0), y0 - (np.cos(psi) - np.cos(psi0)) / safe)
        return x, y, psi + laps * (psi_end - table[3, 0]), kappa

    def derivatives(self, t):
        v = self.speed
        x, y, psi, kappa = self.pose_at(v * np.asarray(t, dtype=float))
        c, s = np.cos(psi), np.sin(psi)
        return x, y, v * c, v * s, -v * v * kappa * s, v * v * kappa * c

    def heading(self, t, dx, dy):
        # Exact and continuous along the path (no unwrapping needed): psi(s).
        return self.pose_at(self.speed * np.asarray(t, dtype=float))[2]


@lru_cache(maxsize=256)
def _geometry(start, pieces):
    """Segment-start table (5, n) and the end of the path, by exact integration of each piece."""
    x, y, psi = start[0], start[1], math.radians(start[2])
    s, rows = 0.0, []
    for length, kappa in pieces:
        rows.append((s, x, y, psi, kappa))
        if kappa == 0:
            x, y = x + length * math.cos(psi), y + length * math.sin(psi)
        else:
            end = psi + kappa * length
            x, y = x + (math.sin(end) - math.sin(psi)) / kappa, y - (math.cos(end) - math.cos(psi)) / kappa
            psi = end
        s += length
    return np.array(rows).T, (s, x, y, psi)
