"""Slip profiles over time (constant, step, sinusoid, seeded random walk, periodic table), evaluated in batches.

Every kind is a special case of one form, so a batch of N runs with mixed kinds evaluates in a
few array operations:

    value(t) = base + jump [t >= t_step] + amplitude sin(2 pi t / period + phase) + walk(t) + table(t)

``walk`` is a seeded Gaussian random walk on knots every `WALK_DT` seconds, linear in
between (continuous, so RK4 sees a piecewise-smooth slip), clipped to [min, max]; ``table`` is a
`Periodic` profile's values over one period, linear between and repeating (`periodic_value`): a
slip learned per phase of a periodic path.
A sigma profile may be given as a slip angle in degrees (``unit = "deg"``): sigma = tan(angle),
Eq. 7.

Each kind is a `common.schema.Record` (`Constant`, `Step`, `Sinusoid`, `RandomWalk`, `Periodic`): its fields are
the file's keys and their bounds. Beside the time profiles: `HeadingSlip` (``slip.heading``) and
`SideSlope` (``slip.slope``), the heading and speed terms of sigma from `derivations.slip_model`,
added to the sigma profile; `longitudinal_problem`, the signed range I_MIN <= i < I_MAX of a
longitudinal-slip profile, and `slip_angle_problem`, the largest slip angle of a sigma profile.
"""
import math
from typing import Annotated, ClassVar, Literal

import numpy as np
from pydantic import BeforeValidator, Field, model_validator

from common.schema import Integer, Limit, Number, Record, parse
from derivations.slip_bounds import CREEP_MAX
from derivations.slip_model import CREEP_V0, I_MAX, I_MIN, SIGMA_MAX, lateral_slip_numeric, slope_coefficients

SLIP_CHANNELS = ("sigma", "i_L", "i_R")
"""The three slip signals of the paper's model: lateral ratio sigma (Eq. 7), longitudinal i_L, i_R (Eq. 6)."""
WALK_DT = 0.05
"""Spacing of random-walk knots (s)."""

Unit = Literal["ratio", "deg"]


class SlipProfile(Record):
    """One slip signal over time; subclasses are the kinds. `params` holds the kind's own fields."""

    keyword_only: ClassVar[tuple] = ("kind",)

    @property
    def params(self):
        """The kind's fields as given (optional ones only when set), e.g. ``{"value": 0.1}``."""
        return {k: getattr(self, k) for k, f in type(self).model_fields.items()
                if k not in ("kind", "unit") and (f.is_required() or k in self.model_fields_set)}

    def table(self):
        """The scenario-file inline table."""
        out = {"kind": self.kind, **self.params}
        if self.unit != "ratio":
            out["unit"] = self.unit
        return out

    def __call__(self, t, duration=None):
        """Value at times ``t`` (for plotting and single runs)."""
        t = np.asarray(t, dtype=float)
        batch = ProfileBatch([self], duration if duration is not None else float(np.max(t, initial=0.0)))
        return np.vectorize(lambda tt: batch(tt)[0])(t) if t.ndim else batch(float(t))[0]

    @property
    def is_constant(self):
        return self.kind == "constant"


_UNIT = Field("ratio", description='"ratio", or "deg" for a sigma given as a slip angle (sigma = tan(angle), '
              "Eq. 7; sigma only)")


class Constant(SlipProfile):
    """value(t) = value."""

    kind: Literal["constant"] = "constant"
    value: Number = Field(description="the slip (ratio, or deg)")
    unit: Unit = _UNIT


class Step(SlipProfile):
    """value(t) = before until time, then after."""

    kind: Literal["step"] = "step"
    before: Number = Field(description="the slip before the step")
    after: Number = Field(description="the slip from the step on")
    time: Number = Field(ge=0, description="when it steps (s)")
    unit: Unit = _UNIT


class Sinusoid(SlipProfile):
    """value(t) = mean + amplitude sin(2 pi t / period + phase)."""

    kind: Literal["sinusoid"] = "sinusoid"
    mean: Number = Field(description="the mean slip")
    amplitude: Number = Field(description="the amplitude (signed)")
    period: Number = Field(gt=0, description="the period (s)")
    phase_deg: Number = Field(0.0, description="the phase at t = 0 (deg)")
    unit: Unit = _UNIT


class RandomWalk(SlipProfile):
    """A seeded Gaussian random walk from start, on knots every `WALK_DT` s (linear between), clipped to
    [min, max]."""

    kind: Literal["random_walk"] = "random_walk"
    start: Number = Field(description="the slip at t = 0, in [min, max]")
    std: Number = Field(ge=0, description="standard deviation per sqrt(s)")
    seed: Integer = Field(ge=0, description="random seed (the walk is reproducible)")
    min: Limit = Field(-math.inf, description="lower clip (a longitudinal or sigma walk needs one)")
    max: Limit = Field(math.inf, description="upper clip (a longitudinal or sigma walk needs one)")
    unit: Unit = _UNIT

    @model_validator(mode="after")
    def _start_inside(self):
        if not self.min <= self.start <= self.max:
            raise ValueError(f"start: must lie in [min, max] = [{self.min}, {self.max}]")
        return self


class Periodic(SlipProfile):
    """value(t) = values[j] at t = j period / n (j = 0 .. n - 1, n values), linear between, repeating every
    period (the last value joins the first)."""

    kind: Literal["periodic"] = "periodic"
    period: Number = Field(gt=0, description="the period (s)")
    values: tuple[Number, ...] = Field(min_length=1, description="the slip at n equally spaced times of one period")
    unit: Unit = _UNIT


def periodic_value(t, period, values):
    """A `Periodic` profile's value at times ``t``: linear between the knots j period / n, wrapping.

    Examples
    --------
    >>> float(periodic_value(2.5, 4.0, [0.0, 1.0, 2.0, 3.0])), float(periodic_value(7.5, 4.0, [0.0, 1.0, 2.0, 3.0]))
    (2.5, 1.5)
    """
    values = np.asarray(values, dtype=float)
    u = np.mod(np.asarray(t, dtype=float) / period, 1.0) * values.size
    j = np.minimum(np.floor(u).astype(int), values.size - 1)  # u may round up to n
    f = u - j
    return (1 - f) * values[j] + f * values[(j + 1) % values.size]


PROFILE_MODELS = (Constant, Step, Sinusoid, RandomWalk, Periodic)
PROFILE_KINDS = {m.model_fields["kind"].default: " ".join(m.__doc__.split()) for m in PROFILE_MODELS}


def _number_is_constant(value):
    """A bare number in a file is a constant profile."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return {"kind": "constant", "value": value}
    return value


AnyProfile = Annotated[Constant | Step | Sinusoid | RandomWalk | Periodic, Field(discriminator="kind"),
                       BeforeValidator(_number_is_constant)]
"""A profile inline table, e.g. ``{ kind = "constant", value = 0.0 }`` (a bare number: a constant)."""


def Profile(kind="constant", params=None, unit="ratio"):
    """The profile model of ``kind`` with fields ``params`` (default: constant 0).

    Examples
    --------
    >>> Profile("step", {"before": 0.0, "after": 0.1, "time": 2.0}).table()
    {'kind': 'step', 'before': 0.0, 'after': 0.1, 'time': 2.0}
    """
    model = next(m for m in PROFILE_MODELS if m.model_fields["kind"].default == kind)
    return model(**({"value": 0.0} if params is None and kind == "constant" else params or {}), unit=unit)


ZERO = Profile()


MAX_SLIP_ANGLE_DEG = 45.0
"""Largest lateral slip angle |alpha| a sigma profile may reach (open bound): beyond it the robot
moves more sideways than forward, and the kinematic slip model (Eq. 7, sigma = tan alpha) is no
description of a vehicle that still tracks a path."""


def profile_range(profile):
    """(lowest, highest) value a profile can take, in its own unit (ratio or deg).

    Examples
    --------
    >>> profile_range(Profile("sinusoid", {"mean": 4.0, "amplitude": -3.0, "period": 10.0}, "deg"))
    (1.0, 7.0)
    """
    q = profile.params
    if profile.kind == "constant":
        return q["value"], q["value"]
    if profile.kind == "step":
        return min(q["before"], q["after"]), max(q["before"], q["after"])
    if profile.kind == "sinusoid":
        return q["mean"] - abs(q["amplitude"]), q["mean"] + abs(q["amplitude"])
    if profile.kind == "periodic":
        return min(q["values"]), max(q["values"])
    return profile.min, profile.max


def slip_angle_problem(profile, limit_deg=MAX_SLIP_ANGLE_DEG):
    """Why a sigma profile can reach |alpha| >= ``limit_deg`` (sigma = tan alpha), or None.

    Examples
    --------
    >>> slip_angle_problem(Profile("constant", {"value": 95.0}, "deg"))[:47]
    'a slip angle of 95 deg is outside (-45, 45) deg'
    """
    lo, hi = profile_range(profile)
    if profile.unit == "deg":
        worst = max(abs(lo), abs(hi))
        shown = f"{worst:g} deg"
    else:
        worst = math.degrees(math.atan(max(abs(lo), abs(hi))))
        shown = f"sigma = {max(abs(lo), abs(hi)):g} (a slip angle of {worst:.4g} deg)"
    if worst < limit_deg:
        return None
    band = f"(-{math.tan(math.radians(limit_deg)):g}, {math.tan(math.radians(limit_deg)):g})"
    if math.isinf(max(abs(lo), abs(hi))):
        return f"a random walk of sigma needs min and max within (-{limit_deg:g}, {limit_deg:g}) deg (sigma in {band})"
    return (f"{'a slip angle of ' if profile.unit == 'deg' else ''}{shown} is outside (-{limit_deg:g}, "
            f"{limit_deg:g}) deg (sigma = tan(alpha) must lie in {band}): beyond {limit_deg:g} deg the robot "
            "moves more sideways than forward")


def longitudinal_problem(profile):
    """Why a longitudinal profile leaves the signed range I_MIN <= i < I_MAX, or None."""
    lo, hi = profile_range(profile)
    if lo >= I_MIN and hi < I_MAX:
        return None
    hint = " (a random walk needs min and max)" if profile.kind == "random_walk" else ""
    return f"longitudinal slip must stay in [{I_MIN:g}, {I_MAX:g}); this profile spans [{lo:g}, {hi:g}]{hint}"


class ProfileBatch:
    """N profiles evaluated together: ``batch(t) -> ndarray (N,)`` for a scalar time t."""

    def __init__(self, profiles, duration):
        n = len(profiles)
        self.n = n
        self.base, self.jump, self.t_step = np.zeros(n), np.zeros(n), np.full(n, np.inf)
        self.amplitude, self.rate, self.phase = np.zeros(n), np.zeros(n), np.zeros(n)
        self.deg = np.array([p.unit == "deg" for p in profiles], dtype=bool)
        self._any_deg = bool(self.deg.any())  # asked at every RK4 node: once here
        n_knots = int(math.ceil(max(duration, 0.0) / WALK_DT)) + 2
        self.walk = None
        self.tables = []  # (run, period, values) of the periodic tables
        for j, p in enumerate(profiles):
            q = p.params
            if p.kind == "constant":
                self.base[j] = q["value"]
            elif p.kind == "step":
                self.base[j], self.jump[j], self.t_step[j] = q["before"], q["after"] - q["before"], q["time"]
            elif p.kind == "sinusoid":
                self.base[j], self.amplitude[j] = q["mean"], q["amplitude"]
                self.rate[j], self.phase[j] = 2 * math.pi / q["period"], math.radians(q.get("phase_deg", 0.0))
            elif p.kind == "periodic":
                self.tables.append((j, q["period"], np.asarray(q["values"], dtype=float)))
            else:
                if self.walk is None:
                    self.walk = np.zeros((n, n_knots))
                self.walk[j] = _walk(q, n_knots)
        self.constant = all(p.is_constant for p in profiles)
        self._constant_value = self._finish(self.base.copy())
        self.has_step = bool(np.isfinite(self.t_step).any())
        self.has_sine = bool(np.any(self.amplitude != 0))

    def _finish(self, value):
        if self._any_deg:
            value = np.where(self.deg, np.tan(np.radians(value)), value)
        return value

    def __call__(self, t):
        if self.constant:
            return self._constant_value
        value = self.base
        if self.has_step:
            value = value + np.where(t >= self.t_step, self.jump, 0.0)
        if self.has_sine:
            value = value + self.amplitude * np.sin(self.rate * t + self.phase)
        if self.walk is not None:
            u = min(max(t / WALK_DT, 0.0), self.walk.shape[1] - 1.000001)
            i = int(u)
            f = u - i
            value = value + (1 - f) * self.walk[:, i] + f * self.walk[:, i + 1]
        if self.tables:
            value = value.copy()
            for j, period, values in self.tables:
                value[j] += periodic_value(t, period, values)
        return self._finish(value)


def _walk(q, n_knots):
    """Random-walk offsets from ``start`` (start included in the walk itself, base stays 0)."""
    rng = np.random.default_rng(q["seed"])
    steps = rng.normal(0.0, q["std"] * math.sqrt(WALK_DT), n_knots - 1)
    lo, hi = q.get("min", -math.inf), q.get("max", math.inf)
    out = np.empty(n_knots)
    out[0] = q["start"]
    for k, d in enumerate(steps):
        out[k + 1] = min(max(out[k] + d, lo), hi)  # clipped walk: stays in the physical range
    return out


# ---------------------------------------------------------------------------------------------
# Heading- and speed-dependent lateral slip and the longitudinal slip range (derivations.slip_model)

_SIGMA_TERM = {"ge": -SIGMA_MAX, "le": SIGMA_MAX}
_CREEP_TERM = {"ge": -CREEP_MAX, "le": CREEP_MAX}
_CREEP_V0 = Field(CREEP_V0, gt=0, description="v_0 (m/s) of the creep term v / (v^2 + v_0^2)")


class HeadingSlip(Record):
    """The heading and speed terms of sigma (`derivations.slip_model.lateral_slip`), added to the
    ``slip.sigma`` profile sigma_0(t) and evaluated at the true heading and body speed.

    sigma(t, theta, v) = sigma_0(t) + sigma_cos cos(theta) + sigma_sin sin(theta)
    + (creep_cos cos(theta) + creep_sin sin(theta)) v / (v^2 + creep_v0^2).
    """

    sigma_cos: Number = Field(0.0, **_SIGMA_TERM, description="sigma share along cos(theta) (-), |.| <= tan 30 deg")
    sigma_sin: Number = Field(0.0, **_SIGMA_TERM, description="sigma share along sin(theta) (-), |.| <= tan 30 deg")
    creep_cos: Number = Field(0.0, **_CREEP_TERM, description="creep velocity along cos(theta) (m/s)")
    creep_sin: Number = Field(0.0, **_CREEP_TERM, description="creep velocity along sin(theta) (m/s)")
    creep_v0: Number = _CREEP_V0

    @property
    def is_zero(self):
        return not any((self.sigma_cos, self.sigma_sin, self.creep_cos, self.creep_sin))

    def table(self):
        """The scenario-file inline table (``slip.heading``)."""
        return self.model_dump()

    def coefficients(self):
        """(sigma_cos, sigma_sin, creep_cos, creep_sin, creep_v0) as floats."""
        return tuple(float(v) for v in self.model_dump().values())

    def __call__(self, theta, v):
        """The heading/speed share of sigma at heading ``theta`` (rad) and body speed ``v`` (m/s)."""
        return lateral_slip_numeric()(theta, v, 0.0, *self.coefficients())


NO_HEADING = HeadingSlip()


class SideSlope(Record):
    """The heading terms of a side slope (`derivations.slip_model.slope_coefficients`): sigma swings
    sigma_amplitude sin(theta - psi) and the creep velocity creep_speed sin(theta - psi), psi the
    downhill azimuth. Written back as ``slip.heading``."""

    downhill_deg: Number = Field(description="psi: azimuth of the downhill direction (deg)")
    sigma_amplitude: Number = Field(0.0, ge=0, description="slip-ratio amplitude (-); turn downhill_deg to flip it")
    creep_speed: Number = Field(0.0, ge=0, description="creep velocity across the slope (m/s)")
    creep_v0: Number = _CREEP_V0

    def heading(self):
        """The `HeadingSlip` of this slope (its coefficients' bounds are checked when the slope is built)."""
        coef = slope_coefficients(math.radians(self.downhill_deg), self.sigma_amplitude, self.creep_speed)
        return HeadingSlip(*(float(e) for e in coef), self.creep_v0)

    @model_validator(mode="after")
    def _bounded(self):
        coef = [float(e) for e in slope_coefficients(math.radians(self.downhill_deg), self.sigma_amplitude,
                                                     self.creep_speed)]
        for name, value, bound in zip(("sigma_cos", "sigma_sin", "creep_cos", "creep_sin"), coef,
                                      (SIGMA_MAX, SIGMA_MAX, CREEP_MAX, CREEP_MAX)):
            if abs(value) > bound:
                raise ValueError(f"its {name} |{value:g}| exceeds {bound:g}")
        return self


def parse_heading(table, where="slip.heading"):
    """`HeadingSlip` from the coefficient table ``{ sigma_cos, sigma_sin, creep_cos, creep_sin, creep_v0 }``."""
    return parse(HeadingSlip, table, where)


def parse_slope(table, where="slip.slope"):
    """`HeadingSlip` of a side slope ``{ downhill_deg, sigma_amplitude, creep_speed, creep_v0 }``."""
    return parse(SideSlope, table, where).heading()


class HeadingBatch:
    """N `HeadingSlip` evaluated together: ``batch(theta, v) -> ndarray (N,)``.

    `HeadingBatch.of` returns None when no run has heading terms (the paper's model).
    """

    def __init__(self, terms):
        self.coef = np.array([h.coefficients() for h in terms]).T  # (5, N)

    @classmethod
    def of(cls, terms):
        terms = list(terms)
        return None if all(h.is_zero for h in terms) else cls(terms)

    def __call__(self, theta, v):
        return lateral_slip_numeric()(theta, v, 0.0, *self.coef)
