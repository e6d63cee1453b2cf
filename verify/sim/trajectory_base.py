"""The trajectory base: the reference of Eq. 13 from a path's time derivatives, an optional start ramp.

`Trajectory` is the `common.schema.Record` every ``[trajectory]`` kind derives from
(`verify.sim.trajectories`, `verify.sim.line_arc`): its fields are the file's keys.
"""
from typing import Annotated, ClassVar

import numpy as np
from pydantic import Field, model_validator

from common.schema import Number, Record, Text

from .plan_settings import PlanSettings

Point = tuple[Number, Number]
"""A finite [x, y] pair in m."""
StartAccel = Annotated[Number | None, Field(
    None, gt=0, description="m/s^2: the reference starts from rest and speeds up at this rate, along the same "
    "path (time warped: tau = t^2 / (2 T) before T = v_0 / start_accel, then t - T / 2); absent: it starts at "
    "full speed")]
SpeedPlanFile = Annotated[Text | None, Field(
    None, min_length=1, description="a speed-plan table (CSV t, s, x, y, theta, v, omega, written by python -m "
    "tuning.speed_plan) of this path, relative to the scenario file: the reference follows its timing "
    "(verify.sim.planned_reference), the path kind's own keys stay and its rows must lie on that path; absent: "
    "the kind's own timing")]
PlanTable = Annotated[PlanSettings | None, Field(
    None, description="plan the speed on load (verify.sim.speed_plan) with these settings, not together with "
    "speed_plan; absent: no plan")]


class Trajectory(Record):
    """Base class: subclasses implement `derivatives`; `reference` builds Eq. 13's inputs.

    Every kind takes ``start_accel`` (`StartAccel`): the reference then starts from rest, so a
    robot standing at the start is asked for no step in speed (traction-aware start-up): v_d and
    omega_d are scaled by tau'(t) = min(1, t / T) while the pose runs along the same path.

    Examples
    --------
    >>> from verify.sim.trajectories import Circle
    >>> ref = Circle(3.0, 0.4, start_accel=1.0).reference(np.array([0.0, 0.6, 1.2, 2.0]))
    >>> np.round(ref[:, 3], 3).tolist()   # v_d: 0, then 1 m/s^2 up to the circle's 1.2 m/s
    [0.0, 0.6, 1.2, 1.2]
    """

    keyword_only: ClassVar[tuple] = ("kind", "start_accel", "speed_plan", "plan")
    omit_default: ClassVar[tuple] = ()
    """Fields `params` leaves out when they hold their default (files written as before)."""

    @model_validator(mode="after")
    def _one_plan(self):
        if getattr(self, "speed_plan", None) is not None and getattr(self, "plan", None) is not None:
            raise ValueError("plan: give speed_plan (a plan table) or plan (plan on load), not both")
        return self

    def derivatives(self, t):
        """(X, Y, X', Y', X'', Y'') at times ``t`` (any shape)."""
        raise NotImplementedError

    def heading(self, t, dx, dy):
        """theta_d: atan2 of the velocity, unwrapped along a 1-D time axis."""
        theta = np.arctan2(dy, dx)
        return np.unwrap(theta) if np.ndim(theta) == 1 and theta.size > 1 else theta

    def path_reference(self, t):
        """(X_d, Y_d, theta_d, v_d, omega_d) of the path at full speed (no start ramp)."""
        t = np.asarray(t, dtype=float)
        x, y, dx, dy, ddx, ddy = self.derivatives(t)
        v2 = dx * dx + dy * dy
        theta = self.heading(t, dx, dy)
        return np.stack([x, y, theta, np.sqrt(v2), (dx * ddy - dy * ddx) / v2], axis=-1)

    @property
    def ramp_time(self):
        """T = v_0 / start_accel (s): how long the start ramp lasts (0 without one)."""
        if getattr(self, "start_accel", None) is None:
            return 0.0
        return float(self.path_reference(np.array([0.0]))[0, 3]) / self.start_accel

    def warp(self, t):
        """(tau, tau') at times ``t``: the path time and its rate (1 without a start ramp)."""
        t = np.asarray(t, dtype=float)
        T = self.ramp_time
        if T <= 0:
            return t, np.ones_like(t)
        return np.where(t < T, t * t / (2 * T), t - T / 2), np.clip(t / T, 0.0, 1.0)

    def reference(self, t):
        """Reference (X_d, Y_d, theta_d, v_d, omega_d) stacked on a last axis of length 5."""
        if getattr(self, "start_accel", None) is None:
            return self.path_reference(t)
        tau, rate = self.warp(t)
        ref = self.path_reference(tau)
        return np.concatenate([ref[..., :3], ref[..., 3:] * rate[..., None]], axis=-1)

    @property
    def inner(self):
        """The same path without the start ramp."""
        return self.replaced(start_accel=None)

    @property
    def period(self):
        """Time (s) to the end of an open path (``closed`` False), start ramp included."""
        return self.path_period + self.ramp_time / 2

    def params(self):
        """The scenario-file table that rebuilds this trajectory."""
        out = {}
        for name, field in type(self).model_fields.items():
            value = getattr(self, name)
            if value is None or (name in self.omit_default and value == field.default):
                continue
            out[name] = _plain(value)
        return out


def _plain(value):
    """Tuples and models as the lists and tables a TOML file holds."""
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, Record):
        return {k: _plain(v) for k, v in value.model_dump(exclude_none=True).items()}
    return value
