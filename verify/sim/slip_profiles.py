"""Slip profiles over time (constant, step, sinusoid, seeded random walk), evaluated in batches.

Every kind is a special case of one form, so a batch of N runs with mixed kinds evaluates in a
few array operations:

    value(t) = base + jump [t >= t_step] + amplitude sin(2 pi t / period + phase) + walk(t)

``walk`` is a seeded Gaussian random walk on knots every `WALK_DT` seconds, linear in
between (continuous, so RK4 sees a piecewise-smooth slip), clipped to [min, max].
A sigma profile may be given as a slip angle in degrees (``unit = "deg"``): sigma = tan(angle),
Eq. 7.

Beside the time profiles: `HeadingSlip` (``slip.heading`` / ``slip.slope``), the heading and speed
terms of sigma from `derivations.slip_model`, added to the sigma profile; and
`check_longitudinal`, the signed range I_MIN <= i < I_MAX of a longitudinal-slip profile.
"""
import math
from dataclasses import dataclass, field

import numpy as np

from common.errors import UserError
from common.validate import table_number
from derivations.slip_model import CREEP_V0, I_MAX, I_MIN, SIGMA_MAX, lateral_slip_numeric, slope_coefficients

SLIP_CHANNELS = ("sigma", "i_L", "i_R")
"""The three slip signals of the paper's model: lateral ratio sigma (Eq. 7), longitudinal i_L, i_R (Eq. 6)."""
PROFILE_KINDS = {
    "constant": "value",
    "step": "before, after, time (s)",
    "sinusoid": "mean, amplitude, period (s), phase_deg = 0",
    "random_walk": "start, std (per sqrt(s)), seed, min, max",
}
_KEYS = {
    "constant": {"value"},
    "step": {"before", "after", "time"},
    "sinusoid": {"mean", "amplitude", "period", "phase_deg"},
    "random_walk": {"start", "std", "seed", "min", "max"},
}
_OPTIONAL = {"phase_deg": 0.0, "min": -math.inf, "max": math.inf}
WALK_DT = 0.05
"""Spacing of random-walk knots (s)."""


@dataclass(frozen=True)
class Profile:
    """One slip signal. ``params`` holds the scenario-file fields; ``unit`` is ratio or deg."""

    kind: str = "constant"
    params: dict = field(default_factory=lambda: {"value": 0.0})
    unit: str = "ratio"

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
    return q.get("min", -math.inf), q.get("max", math.inf)


def check_slip_angle(profile, where, limit_deg=MAX_SLIP_ANGLE_DEG):
    """`UserError` unless a sigma profile stays within |alpha| < ``limit_deg`` (sigma = tan alpha).

    Examples
    --------
    >>> check_slip_angle(Profile("constant", {"value": 95.0}, "deg"), "slip.sigma")
    Traceback (most recent call last):
    ...
    common.errors.UserError: slip.sigma: a slip angle of 95 deg is outside (-45, 45) deg (sigma = tan(alpha) must lie in (-1, 1)): beyond 45 deg the robot moves more sideways than forward
    """
    lo, hi = profile_range(profile)
    if profile.unit == "deg":
        worst = max(abs(lo), abs(hi))
        shown = f"{worst:g} deg"
    else:
        worst = math.degrees(math.atan(max(abs(lo), abs(hi))))
        shown = f"sigma = {max(abs(lo), abs(hi)):g} (a slip angle of {worst:.4g} deg)"
    if not worst < limit_deg:
        if math.isinf(max(abs(lo), abs(hi))):
            raise UserError(f"{where}: a random walk of sigma needs min and max within (-{limit_deg:g}, "
                            f"{limit_deg:g}) deg (sigma in (-{math.tan(math.radians(limit_deg)):g}, "
                            f"{math.tan(math.radians(limit_deg)):g}))")
        raise UserError(f"{where}: {'a slip angle of ' if profile.unit == 'deg' else ''}{shown} is outside "
                        f"(-{limit_deg:g}, {limit_deg:g}) deg (sigma = tan(alpha) must lie in "
                        f"(-{math.tan(math.radians(limit_deg)):g}, {math.tan(math.radians(limit_deg)):g})): "
                        f"beyond {limit_deg:g} deg the robot moves more sideways than forward")


def parse_profile(table, where, allow_deg=False):
    """Build a `Profile` from an inline table; `UserError` names the bad field.

    A sigma profile (``allow_deg=True``) is also refused when it can reach a slip angle of
    `MAX_SLIP_ANGLE_DEG` or more (`check_slip_angle`).
    """
    if isinstance(table, (int, float)) and not isinstance(table, bool):
        table = {"kind": "constant", "value": table}
    if not isinstance(table, dict):
        raise UserError(f"{where}: expected a profile table such as {{ kind = \"constant\", value = 0.0 }}")
    kind = table.get("kind")
    if kind is None:
        raise UserError(f"{where}.kind: missing (one of {', '.join(PROFILE_KINDS)})")
    if kind not in PROFILE_KINDS:
        raise UserError(f"{where}.kind: unknown profile {kind!r}; choose one of {', '.join(PROFILE_KINDS)}")
    unit = table.get("unit", "ratio")
    if unit not in ("ratio", "deg") or (unit == "deg" and not allow_deg):
        allowed = "ratio or deg" if allow_deg else "ratio"
        raise UserError(f"{where}.unit: expected {allowed}, got {unit!r}")
    allowed = _KEYS[kind] | {"kind", "unit"}
    extra = sorted(set(table) - allowed)
    if extra:
        raise UserError(f"{where}.{extra[0]}: unknown key for a {kind} profile ({PROFILE_KINDS[kind]})")
    params = {}
    for key in sorted(_KEYS[kind]):
        if key not in table:
            if key in _OPTIONAL:
                continue
            raise UserError(f"{where}.{key}: missing for a {kind} profile ({PROFILE_KINDS[kind]})")
        if key == "seed":
            params[key] = table_number(table, key, where, integer=True, low=0)
            continue
        params[key] = table_number(table, key, where, finite=key not in ("min", "max"))
    if kind == "sinusoid" and params["period"] <= 0:
        raise UserError(f"{where}.period: must be > 0, got {params['period']!r}")
    if kind == "step" and params["time"] < 0:
        raise UserError(f"{where}.time: must be >= 0, got {params['time']!r}")
    if kind == "random_walk":
        if params["std"] < 0:
            raise UserError(f"{where}.std: must be >= 0, got {params['std']!r}")
        lo, hi = params.get("min", -math.inf), params.get("max", math.inf)
        if not lo <= params["start"] <= hi:
            raise UserError(f"{where}.start: must lie in [min, max] = [{lo}, {hi}]")
    profile = Profile(kind, params, unit)
    if allow_deg:
        check_slip_angle(profile, where)
    return profile


class ProfileBatch:
    """N profiles evaluated together: ``batch(t) -> ndarray (N,)`` for a scalar time t."""

    def __init__(self, profiles, duration):
        n = len(profiles)
        self.n = n
        self.base, self.jump, self.t_step = np.zeros(n), np.zeros(n), np.full(n, np.inf)
        self.amplitude, self.rate, self.phase = np.zeros(n), np.zeros(n), np.zeros(n)
        self.deg = np.array([p.unit == "deg" for p in profiles], dtype=bool)
        n_knots = int(math.ceil(max(duration, 0.0) / WALK_DT)) + 2
        self.walk = None
        for j, p in enumerate(profiles):
            q = p.params
            if p.kind == "constant":
                self.base[j] = q["value"]
            elif p.kind == "step":
                self.base[j], self.jump[j], self.t_step[j] = q["before"], q["after"] - q["before"], q["time"]
            elif p.kind == "sinusoid":
                self.base[j], self.amplitude[j] = q["mean"], q["amplitude"]
                self.rate[j], self.phase[j] = 2 * math.pi / q["period"], math.radians(q.get("phase_deg", 0.0))
            else:
                if self.walk is None:
                    self.walk = np.zeros((n, n_knots))
                self.walk[j] = _walk(q, n_knots)
        self.constant = all(p.is_constant for p in profiles)
        self._constant_value = self._finish(self.base.copy())
        self.has_step = bool(np.isfinite(self.t_step).any())
        self.has_sine = bool(np.any(self.amplitude != 0))

    def _finish(self, value):
        if self.deg.any():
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

HEADING_KEYS = ("sigma_cos", "sigma_sin", "creep_cos", "creep_sin", "creep_v0")
SLOPE_KEYS = ("downhill_deg", "sigma_amplitude", "creep_speed", "creep_v0")
CREEP_MAX = 1.0
"""Largest accepted creep velocity coefficient (m/s)."""


@dataclass(frozen=True)
class HeadingSlip:
    """The heading and speed terms of sigma (`derivations.slip_model.lateral_slip`).

    sigma(t, theta, v) = sigma_0(t) + sigma_cos cos(theta) + sigma_sin sin(theta)
    + (creep_cos cos(theta) + creep_sin sin(theta)) v / (v^2 + creep_v0^2); sigma_0(t) is the
    scenario's ``slip.sigma`` profile. sigma_* are dimensionless, creep_* and creep_v0 in m/s.
    """

    sigma_cos: float = 0.0
    sigma_sin: float = 0.0
    creep_cos: float = 0.0
    creep_sin: float = 0.0
    creep_v0: float = CREEP_V0

    @property
    def is_zero(self):
        return not any((self.sigma_cos, self.sigma_sin, self.creep_cos, self.creep_sin))

    def table(self):
        """The scenario-file inline table (``slip.heading``)."""
        return {k: getattr(self, k) for k in HEADING_KEYS}

    def coefficients(self):
        """(sigma_cos, sigma_sin, creep_cos, creep_sin, creep_v0) as floats."""
        return tuple(float(getattr(self, k)) for k in HEADING_KEYS)

    def __call__(self, theta, v):
        """The heading/speed share of sigma at heading ``theta`` (rad) and body speed ``v`` (m/s)."""
        return lateral_slip_numeric()(theta, v, 0.0, *self.coefficients())


NO_HEADING = HeadingSlip()


def _finite(table, key, where, default):
    return table_number(table, key, where, float(default))


def _check_heading(h, where):
    for key in ("sigma_cos", "sigma_sin"):
        if abs(getattr(h, key)) > SIGMA_MAX:
            raise UserError(f"{where}.{key}: |{getattr(h, key):g}| exceeds tan 30 deg = {SIGMA_MAX:.4f}")
    for key in ("creep_cos", "creep_sin"):
        if abs(getattr(h, key)) > CREEP_MAX:
            raise UserError(f"{where}.{key}: |{getattr(h, key):g}| m/s exceeds {CREEP_MAX:g} m/s")
    if not h.creep_v0 > 0:
        raise UserError(f"{where}.creep_v0: must be > 0 m/s, got {h.creep_v0!r}")
    return h


def parse_heading(table, where="slip.heading"):
    """`HeadingSlip` from the coefficient table ``{ sigma_cos, sigma_sin, creep_cos, creep_sin, creep_v0 }``."""
    if not isinstance(table, dict):
        raise UserError(f"{where}: expected a table such as {{ sigma_cos = 0.0, sigma_sin = 0.1 }}")
    extra = sorted(set(table) - set(HEADING_KEYS))
    if extra:
        raise UserError(f"{where}.{extra[0]}: unknown key (allowed: {', '.join(HEADING_KEYS)})")
    return _check_heading(HeadingSlip(*(_finite(table, k, where, getattr(NO_HEADING, k)) for k in HEADING_KEYS)),
                          where)


def parse_slope(table, where="slip.slope"):
    """`HeadingSlip` of a side slope ``{ downhill_deg, sigma_amplitude, creep_speed, creep_v0 }``.

    sigma swings ``sigma_amplitude`` sin(theta - psi) and the creep velocity ``creep_speed``
    sin(theta - psi) (m/s), psi = ``downhill_deg`` the azimuth of the downhill direction
    (`derivations.slip_model.slope_coefficients`).
    """
    if not isinstance(table, dict):
        raise UserError(f"{where}: expected a table such as {{ downhill_deg = 90.0, sigma_amplitude = 0.1 }}")
    extra = sorted(set(table) - set(SLOPE_KEYS))
    if extra:
        raise UserError(f"{where}.{extra[0]}: unknown key (allowed: {', '.join(SLOPE_KEYS)})")
    if "downhill_deg" not in table:
        raise UserError(f"{where}.downhill_deg: missing (azimuth of the downhill direction, deg)")
    psi = math.radians(_finite(table, "downhill_deg", where, 0.0))
    amplitude = _finite(table, "sigma_amplitude", where, 0.0)
    creep = _finite(table, "creep_speed", where, 0.0)
    if amplitude < 0 or creep < 0:
        raise UserError(f"{where}: sigma_amplitude and creep_speed must be >= 0 (turn downhill_deg instead)")
    sc, ss, uc, us = (float(e) for e in slope_coefficients(psi, amplitude, creep))
    return _check_heading(HeadingSlip(sc, ss, uc, us, _finite(table, "creep_v0", where, CREEP_V0)), where)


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


def check_longitudinal(profile, where):
    """`UserError` unless the profile stays in the signed range I_MIN <= i < I_MAX."""
    lo, hi = profile_range(profile)
    if not (lo >= I_MIN and hi < I_MAX):
        hint = " (a random walk needs min and max)" if profile.kind == "random_walk" else ""
        raise UserError(f"{where}: longitudinal slip must stay in [{I_MIN:g}, {I_MAX:g}); this profile spans "
                        f"[{lo:g}, {hi:g}]{hint}")
    return profile
