"""Scenario files (TOML): trajectory, start pose, controller, true slip, the controller's
estimate of it, vehicle and integration settings. Every field with its unit and default:
``verify/sim/scenarios/README.md``; examples: ``verify/sim/scenarios/*.toml``.

`load_scenario(path)` reads and validates one file; every problem is a `UserError`
``<file>: <field>: <what>``. `dump_scenario` writes a scenario back (round trip).

Slip-model fields (`derivations.slip_model`; all optional, absent = the paper's model):

``[trajectory] kind = "line"``
    ``start = [x, y]`` (m, default [0, 0]), ``heading_deg`` (azimuth, default 0), ``speed``
    (m/s > 0, default 1). A circle also takes ``center = [x, y]`` (m) and ``phase_deg``.
``[slip] i_L``, ``i_R``
    Any profile, signed: it must stay in [-0.5, 0.9) (a random walk needs ``min`` and ``max``).
``[slip] heading = { sigma_cos, sigma_sin, creep_cos, creep_sin, creep_v0 }``
    Added to the ``sigma`` profile: sigma_cos cos(theta) + sigma_sin sin(theta) (|.| <= tan 30 deg)
    + (creep_cos cos(theta) + creep_sin sin(theta)) v / (v^2 + creep_v0^2); creep_* in m/s
    (|.| <= 1), creep_v0 > 0 m/s (default 0.05). Evaluated at the true heading and body speed.
``[slip] slope = { downhill_deg, sigma_amplitude, creep_speed, creep_v0 }``
    The same terms from a side slope: downhill azimuth (deg, required), slip-ratio amplitude
    (sigma swings sigma_amplitude sin(theta - downhill)) and creep velocity (m/s) across the
    slope, both >= 0. Written back as ``heading``. Not together with ``heading``.
``[vehicle] icr_expansion``
    True chi, effective track = chi track_width (0.5 <= chi <= 5, default 1; skid-steer ~2).
``[estimate] icr_expansion``
    The chi the controller's wheel-speed inverse believes (default 1: the geometric track).
    In the known modes (exact, scaled, biased) the controller's sigma includes the heading and
    speed terms, evaluated at the measured heading and the reference speed.
``[estimate] heading_terms``
    false: the controller's sigma leaves the heading and speed terms out (it believes the
    sigma profile only, e.g. a constant sigma from an identification that ignored heading).
"""
import json
import math
from dataclasses import dataclass, field, replace
from pathlib import Path

from common.errors import UserError
from common.files import read_toml
from common.validate import table_number
from derivations.control_law import VARIANTS
from derivations.estimator_numeric import DEFAULT_ESTIMATOR, EstimatorParams
from derivations.gains import DEFAULT_GAINS, Gains
from derivations.reaching_law import REACHING_LAWS
from derivations.recovery import BAND_NAMES, DEFAULT_BANDS
from derivations.slip_model import CHI_MAX, CHI_MIN

from .kanayama import DEFAULT_KANAYAMA, KanayamaGains
from .plant import DEFAULT_VEHICLE, DRIVES, Vehicle
from .slip_profiles import (
    NO_HEADING,
    SLIP_CHANNELS,
    ZERO,
    HeadingSlip,
    check_longitudinal,
    parse_heading,
    parse_profile,
    parse_slope,
)
from .trajectories import Circle, Trajectory, make_trajectory

SCENARIO_DIR = Path(__file__).resolve().parent / "scenarios"
CONTROLLERS = tuple(VARIANTS) + ("kanayama",)
ESTIMATE_MODES = {
    "exact": "the controller knows sigma, i_L, i_R",
    "scaled": "it believes scale x the true values",
    "biased": "it believes sigma + bias and i + i_bias",
    "none": "it believes there is no slip",
    "online": "it estimates sigma, i_L, i_R while it drives (derivations.slip_estimator; [estimate.online])",
    "oracle": "physics plant: the sigma measured on the plant over the last period, i as exact (kinematic: as exact)",
}
PLANTS = {
    "kinematic": "the paper's slip model (Eqs. 8, 11) with the [slip] profiles as the true slip",
    "physics": "the MuJoCo plant of verify.physics (python -m verify.physics run); [ground] and [physics] set "
               "it up, [slip] is only what the estimate is built from",
}


RECOVERY_MODES = {
    "stop": "outside the domain (1 + c X_e < eps) the command is zero: the law as derived, a hard stop",
    "blend": "blend to Kanayama's tracker (controller.kanayama gains) as 1 + c X_e falls from band_high "
             "to band_low (derivations.recovery)",
}


@dataclass(frozen=True)
class Recovery:
    """What the sliding-mode controller does near and outside its domain (`RECOVERY_MODES`).

    Used by ``blend`` only (`derivations.recovery`): the sliding-mode law alone where
    1 + c X_e >= ``band_high``, the position error <= ``radius_low`` (m) and |theta_e| <=
    ``heading_low_deg``; Kanayama's alone where 1 + c X_e <= ``band_low``, or the error >=
    ``radius_high``, or |theta_e| >= ``heading_high_deg``; a C^1 blend between.
    """

    mode: str = "stop"
    band_low: float = DEFAULT_BANDS["band_low"]
    band_high: float = DEFAULT_BANDS["band_high"]
    radius_low: float = DEFAULT_BANDS["radius_low"]
    radius_high: float = DEFAULT_BANDS["radius_high"]
    heading_low_deg: float = DEFAULT_BANDS["heading_low_deg"]
    heading_high_deg: float = DEFAULT_BANDS["heading_high_deg"]

    def params(self):
        """The band parameters in `derivations.recovery.BAND_PARAMS` order (headings in rad)."""
        return (self.band_low, self.band_high, self.radius_low, self.radius_high,
                math.radians(self.heading_low_deg), math.radians(self.heading_high_deg))


@dataclass(frozen=True)
class Controller:
    """Law, rate, gains, recovery, the wheel-command ramp ``accel_limit`` (m/s^2, inf: none) and the
    turn limit |omega - omega_d| <= ``turn_limit`` + ``turn_limit_per_speed`` |v_applied| (rad/s and
    rad/m; ``turn_limit`` inf: none; `verify.sim.plant.turn_limit`)."""

    variant: str = "exact"
    reaching: str = "tanh"
    rate_hz: float = 100.0
    gains: Gains = DEFAULT_GAINS
    kanayama: KanayamaGains = DEFAULT_KANAYAMA
    recovery: Recovery = Recovery()
    accel_limit: float = math.inf
    turn_limit: float = math.inf
    turn_limit_per_speed: float = 0.0


@dataclass(frozen=True)
class Estimate:
    mode: str = "exact"
    scale: float = 1.0
    bias: float = 0.0
    i_bias: float = 0.0
    icr_expansion: float = 1.0  # the chi the controller's wheel-speed inverse believes
    heading_terms: bool = True  # False: the controller's sigma leaves out slip.heading (believes sigma_0 only)
    online: EstimatorParams = DEFAULT_ESTIMATOR  # tuning of the online estimator (mode "online")


@dataclass(frozen=True)
class Outlier:
    """One pose measurement displaced by (dx, dy) m at the first controller step at or after ``time``."""

    time: float = math.inf
    dx: float = 0.0
    dy: float = 0.0


@dataclass(frozen=True)
class Simulation:
    """Integration and measurement: pose noise std (m; heading in rad, default the same number)."""

    substeps: int = 10
    noise_std: float = 0.0
    seed: int = 0
    heading_noise_std: float = None
    outlier: Outlier = Outlier()

    def __post_init__(self):
        if self.heading_noise_std is None:
            object.__setattr__(self, "heading_noise_std", self.noise_std)


@dataclass(frozen=True)
class Ground:
    """The ground of the physics plant: a plane tilted by ``slope_deg``, falling towards the
    global direction ``downhill_deg`` (degrees from +X; -90: towards -Y), Coulomb friction."""

    slope_deg: float = 0.0
    downhill_deg: float = -90.0
    friction: float = 0.8


@dataclass(frozen=True)
class PhysicsSettings:
    """Physics-plant settings (``verify/physics/README.md`` says what each assumes).

    ``timestep`` is MuJoCo's step (s); ``tyre_compliance`` the time constant (s) of the
    friction constraint's softness, which sets how fast the tyres creep under a side load;
    ``rolling_start``: the robot starts moving with the reference's speed and turn rate at
    t = 0 (as the kinematic plant, which has no inertia, does), otherwise at rest.
    """

    timestep: float = 0.001
    tyre_compliance: float = 0.2
    rolling_start: bool = True


@dataclass(frozen=True)
class Scenario:
    """One closed-loop run. ``initial_pose`` is (x, y, theta) in m, m, rad."""

    name: str
    duration: float
    trajectory: Trajectory = field(default_factory=Circle)
    initial_pose: tuple = (0.5, 0.5, math.radians(45.0))
    controller: Controller = Controller()
    slip: dict = field(default_factory=lambda: {k: ZERO for k in SLIP_CHANNELS})
    estimate: Estimate = Estimate()
    vehicle: Vehicle = DEFAULT_VEHICLE
    simulation: Simulation = Simulation()
    description: str = ""
    plant: str = "kinematic"
    ground: Ground = Ground()
    physics: PhysicsSettings = PhysicsSettings()
    slip_heading: HeadingSlip = NO_HEADING  # heading/speed terms of the true sigma (slip.heading)

    def __post_init__(self):
        # A partial slip table means the other channels do not slip.
        object.__setattr__(self, "slip", {k: self.slip.get(k, ZERO) for k in SLIP_CHANNELS})

    def with_(self, **changes):
        """Copy with top-level fields, or ``controller``/``vehicle``/... sub-fields as dicts."""
        for part in ("controller", "estimate", "vehicle", "simulation", "ground", "physics"):
            if isinstance(changes.get(part), dict):
                sub = dict(changes[part])
                if part == "controller" and isinstance(sub.get("recovery"), dict):
                    sub["recovery"] = replace(self.controller.recovery, **sub["recovery"])
                changes[part] = replace(getattr(self, part), **sub)
        if isinstance(changes.get("slip"), dict):
            changes["slip"] = {**self.slip, **changes["slip"]}
        return replace(self, **changes)

    def table(self):
        """The scenario as the nested dict a TOML file holds."""
        x, y, th = self.initial_pose
        c, e, v, s = self.controller, self.estimate, self.vehicle, self.simulation
        g, p = self.ground, self.physics
        out = {"name": self.name, "description": self.description, "duration": self.duration,
               "plant": self.plant,
               "trajectory": self.trajectory.params(),
               "initial_pose": {"x": x, "y": y, "theta_deg": math.degrees(th)},
               "controller": {"variant": c.variant, "reaching": c.reaching, "rate_hz": c.rate_hz,
                              "accel_limit": c.accel_limit, "turn_limit": c.turn_limit,
                              "turn_limit_per_speed": c.turn_limit_per_speed,
                              "gains": c.gains.as_dict(), "kanayama": c.kanayama.as_dict(),
                              "recovery": {"mode": c.recovery.mode,
                                           **{k: getattr(c.recovery, k) for k in BAND_NAMES}}},
               "slip": {k: self.slip[k].table() for k in SLIP_CHANNELS},
               "estimate": {"mode": e.mode, "scale": e.scale, "bias": e.bias, "i_bias": e.i_bias},
               "vehicle": {"wheel_radius": v.wheel_radius, "track_width": v.track_width,
                           "wheel_speed_limit": v.wheel_speed_limit, "mass": v.mass, "com_height": v.com_height,
                           "wheelbase": v.wheelbase, "drive": v.drive,
                           "traction_accel": v.traction_accel},
               "simulation": {"substeps": s.substeps, "noise_std": s.noise_std, "seed": s.seed},
               "ground": {"slope_deg": g.slope_deg, "downhill_deg": g.downhill_deg, "friction": g.friction},
               "physics": {"timestep": p.timestep, "tyre_compliance": p.tyre_compliance,
                           "rolling_start": p.rolling_start}}
        if e.mode == "online":
            out["estimate"]["online"] = e.online.as_dict()
        if s.heading_noise_std != s.noise_std:
            out["simulation"]["heading_noise_std"] = s.heading_noise_std
        if math.isfinite(s.outlier.time):
            out["simulation"]["outlier"] = {"time": s.outlier.time, "dx": s.outlier.dx, "dy": s.outlier.dy}
        # The slip model's fields only when used: files of the paper's model read as before.
        if not self.slip_heading.is_zero:
            out["slip"]["heading"] = self.slip_heading.table()
        if e.icr_expansion != 1.0:
            out["estimate"]["icr_expansion"] = e.icr_expansion
        if not e.heading_terms:
            out["estimate"]["heading_terms"] = False
        if v.icr_expansion != 1.0:
            out["vehicle"]["icr_expansion"] = v.icr_expansion
        return out


def _keys(table, allowed, where):
    if not isinstance(table, dict):
        raise UserError(f"{where}: expected a table")
    extra = sorted(set(table) - set(allowed))
    if extra:
        name = f"{where}.{extra[0]}" if where else extra[0]
        raise UserError(f"{name}: unknown key (allowed: {', '.join(sorted(allowed))})")


def _num(table, key, where, default=None, *, positive=False, nonneg=False, allow_inf=False):
    """A number field of the scenario (`common.validate.field`); TOML has no inf, so "inf" stands for it."""
    if allow_inf and table.get(key) == "inf":
        return math.inf
    low = 0.0 if positive or nonneg else None
    value = table_number(table, key, where, None if default is None else float(default), low=low, low_open=positive,
                  finite=not allow_inf)
    return float(value)


def _choice(table, key, choices, where, default=None):
    name = f"{where}.{key}"
    value = table.get(key, default)
    if value is None:
        raise UserError(f"{name}: missing (one of {', '.join(choices)})")
    if value not in choices:
        raise UserError(f"{name}: unknown {key} {value!r}; choose one of {', '.join(choices)}")
    return value


def parse_scenario(data):
    """Validate the dict of a scenario file and build a `Scenario` (errors name the field)."""
    _keys(data, {"name", "description", "duration", "trajectory", "initial_pose", "controller", "slip",
                 "estimate", "vehicle", "simulation", "plant", "ground", "physics"}, "")
    name = data.get("name")
    if not isinstance(name, str) or not name:
        raise UserError("name: missing or not a non-empty string")
    description = data.get("description", "")
    if not isinstance(description, str):
        raise UserError("description: expected a string")
    duration = _num(data, "duration", "", positive=True)
    if "trajectory" not in data:
        raise UserError("trajectory: missing table (kind = circle | figure_eight | waypoints)")
    trajectory = make_trajectory(data["trajectory"], "trajectory")
    if getattr(trajectory, "closed", True) is False and duration > trajectory.period:
        raise UserError(f"duration: {duration:g} s runs past the end of the open waypoint path "
                        f"({trajectory.period:.6g} s); close it or shorten the run")
    if "initial_pose" not in data:
        raise UserError("initial_pose: missing table (x, y, theta_deg)")
    pose = data["initial_pose"]
    _keys(pose, {"x", "y", "theta_deg"}, "initial_pose")
    initial = (_num(pose, "x", "initial_pose"), _num(pose, "y", "initial_pose"),
               math.radians(_num(pose, "theta_deg", "initial_pose")))
    if "controller" not in data:
        raise UserError("controller: missing table (variant, reaching, rate_hz)")
    ctl = data["controller"]
    _keys(ctl, {"variant", "reaching", "rate_hz", "gains", "kanayama", "recovery", "accel_limit",
               "turn_limit", "turn_limit_per_speed"}, "controller")
    variant = _choice(ctl, "variant", CONTROLLERS, "controller")
    reaching = _choice(ctl, "reaching", tuple(REACHING_LAWS), "controller", "tanh")
    rate = _num(ctl, "rate_hz", "controller", 100.0, positive=True)
    gains = DEFAULT_GAINS
    if "gains" in ctl:
        gains = Gains.from_mapping(ctl["gains"], where="controller.gains").check("controller.gains")
    kanayama = KanayamaGains.from_mapping(ctl.get("kanayama", {}))
    rec = ctl.get("recovery", {})
    _keys(rec, {"mode", *BAND_NAMES}, "controller.recovery")
    recovery = Recovery(_choice(rec, "mode", tuple(RECOVERY_MODES), "controller.recovery", "stop"),
                        **{k: _num(rec, k, "controller.recovery", DEFAULT_BANDS[k], positive=True) for k in BAND_NAMES})
    for low, high in zip(BAND_NAMES[::2], BAND_NAMES[1::2]):
        if not getattr(recovery, low) < getattr(recovery, high):
            raise UserError(f"controller.recovery: {low} ({getattr(recovery, low):g}) must be below {high} "
                            f"({getattr(recovery, high):g})")
    if not recovery.heading_high_deg <= 180:
        raise UserError(f"controller.recovery.heading_high_deg: must be <= 180, got {recovery.heading_high_deg:g}")
    accel_limit = _num(ctl, "accel_limit", "controller", math.inf, positive=True, allow_inf=True)
    turn = _num(ctl, "turn_limit", "controller", math.inf, nonneg=True, allow_inf=True)
    per_speed = _num(ctl, "turn_limit_per_speed", "controller", 0.0, nonneg=True)
    controller = Controller(variant, reaching, rate, gains, kanayama, recovery, accel_limit, turn, per_speed)
    slip_table = data.get("slip", {})
    _keys(slip_table, set(SLIP_CHANNELS) | {"heading", "slope"}, "slip")
    slip = {k: parse_profile(slip_table[k], f"slip.{k}", allow_deg=(k == "sigma")) if k in slip_table else ZERO
            for k in SLIP_CHANNELS}
    for k in ("i_L", "i_R"):
        check_longitudinal(slip[k], f"slip.{k}")
    if "heading" in slip_table and "slope" in slip_table:
        raise UserError("slip.slope: give slip.heading (coefficients) or slip.slope (a slope), not both")
    slip_heading = parse_heading(slip_table["heading"]) if "heading" in slip_table else \
        parse_slope(slip_table["slope"]) if "slope" in slip_table else NO_HEADING
    est = data.get("estimate", {})
    _keys(est, {"mode", "scale", "bias", "i_bias", "icr_expansion", "heading_terms", "online"},
          "estimate")
    heading_terms = est.get("heading_terms", True)
    if not isinstance(heading_terms, bool):
        raise UserError(f"estimate.heading_terms: expected true or false, got {heading_terms!r}")
    online = EstimatorParams.from_mapping(est["online"], "estimate.online") if "online" in est else DEFAULT_ESTIMATOR
    estimate = Estimate(_choice(est, "mode", tuple(ESTIMATE_MODES), "estimate", "exact"),
                        _num(est, "scale", "estimate", 1.0), _num(est, "bias", "estimate", 0.0),
                        _num(est, "i_bias", "estimate", 0.0), _chi(est, "estimate"), heading_terms, online)
    veh = data.get("vehicle", {})
    _keys(veh, {"wheel_radius", "track_width", "wheel_speed_limit", "mass", "com_height", "wheelbase", "drive",
                "traction_accel", "icr_expansion"}, "vehicle")
    d = DEFAULT_VEHICLE
    vehicle = Vehicle(_num(veh, "wheel_radius", "vehicle", d.wheel_radius, positive=True),
                      _num(veh, "track_width", "vehicle", d.track_width, positive=True),
                      _num(veh, "wheel_speed_limit", "vehicle", d.wheel_speed_limit, positive=True, allow_inf=True),
                      _num(veh, "mass", "vehicle", d.mass, positive=True),
                      _num(veh, "com_height", "vehicle", d.com_height, positive=True),
                      _num(veh, "wheelbase", "vehicle", d.wheelbase, positive=True),
                      _choice(veh, "drive", DRIVES, "vehicle", d.drive),
                      _num(veh, "traction_accel", "vehicle", d.traction_accel, positive=True, allow_inf=True),
                      _chi(veh, "vehicle"))
    plant = data.get("plant", "kinematic")
    if plant not in PLANTS:
        raise UserError(f"plant: unknown plant {plant!r}; choose one of {', '.join(PLANTS)}")
    gr = data.get("ground", {})
    _keys(gr, {"slope_deg", "downhill_deg", "friction"}, "ground")
    slope = float(table_number(gr, "slope_deg", "ground", Ground.slope_deg, low=-60.0, high=60.0))
    ground = Ground(slope, _num(gr, "downhill_deg", "ground", Ground.downhill_deg),
                    _num(gr, "friction", "ground", Ground.friction, positive=True))
    ph = data.get("physics", {})
    _keys(ph, {"timestep", "tyre_compliance", "rolling_start"}, "physics")
    rolling = ph.get("rolling_start", PhysicsSettings.rolling_start)
    if not isinstance(rolling, bool):
        raise UserError(f"physics.rolling_start: expected true or false, got {rolling!r}")
    physics = PhysicsSettings(_num(ph, "timestep", "physics", PhysicsSettings.timestep, positive=True),
                              _num(ph, "tyre_compliance", "physics", PhysicsSettings.tyre_compliance, positive=True),
                              rolling)
    if plant == "physics" and physics.timestep * 2 > 1.0 / rate:
        raise UserError(f"physics.timestep: {physics.timestep:g} s leaves fewer than 2 steps per controller "
                        f"period ({1.0 / rate:g} s)")
    sim = data.get("simulation", {})
    _keys(sim, {"substeps", "noise_std", "seed", "heading_noise_std", "outlier"}, "simulation")
    substeps = sim.get("substeps", 10)
    if isinstance(substeps, bool) or not isinstance(substeps, int) or substeps < 1:
        raise UserError(f"simulation.substeps: expected an integer >= 1, got {substeps!r}")
    seed = sim.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise UserError(f"simulation.seed: expected a non-negative integer, got {seed!r}")
    noise_std = _num(sim, "noise_std", "simulation", 0.0, nonneg=True)
    outlier = Outlier()
    if "outlier" in sim:
        _keys(sim["outlier"], {"time", "dx", "dy"}, "simulation.outlier")
        outlier = Outlier(_num(sim["outlier"], "time", "simulation.outlier", nonneg=True),
                          _num(sim["outlier"], "dx", "simulation.outlier", 0.0),
                          _num(sim["outlier"], "dy", "simulation.outlier", 0.0))
    simulation = Simulation(substeps, noise_std, seed,
                            _num(sim, "heading_noise_std", "simulation", noise_std, nonneg=True), outlier)
    return Scenario(name, duration, trajectory, initial, controller, slip, estimate, vehicle, simulation,
                    description, plant, ground, physics, slip_heading)


def _chi(table, where):
    """ICR expansion factor chi (effective track chi b_w): CHI_MIN <= chi <= CHI_MAX."""
    return table_number(table, "icr_expansion", where, 1.0, low=CHI_MIN, high=CHI_MAX)


def load_scenario(path):
    """Read and validate a scenario file.

    Raises
    ------
    UserError
        ``<file>: <field>: <what>`` for unreadable, malformed or invalid files.
    """
    path = Path(path)
    data = read_toml(path)
    try:
        return parse_scenario(data)
    except UserError as err:
        raise UserError(f"{path}: {err}") from None


def shipped_scenarios():
    """Paths of the scenarios shipped in ``verify/sim/scenarios``, sorted by name."""
    return sorted(SCENARIO_DIR.glob("*.toml"))


def _toml_value(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{k} = {_toml_value(v)}" for k, v in value.items()) + " }"
    raise TypeError(f"cannot write {type(value).__name__} to TOML")


def dump_scenario(scenario):
    """TOML text that `load_scenario` reads back into an equal scenario."""
    table = scenario.table()
    lines = []
    for key in ("name", "description", "duration", "plant"):
        lines.append(f"{key} = {_toml_value(table[key])}")

    def section(name, body, inline=()):
        lines.append("")
        lines.append(f"[{name}]")
        for k, v in body.items():
            if isinstance(v, dict) and k not in inline:
                continue
            lines.append(f"{k} = {_toml_value(v)}")
        for k, v in body.items():
            if isinstance(v, dict) and k not in inline:
                section(f"{name}.{k}", v)

    for name in ("trajectory", "initial_pose", "controller"):
        section(name, table[name])
    section("slip", table["slip"], inline=SLIP_CHANNELS + ("heading",))
    for name in ("estimate", "vehicle", "simulation", "ground", "physics"):
        section(name, table[name])
    return "\n".join(lines) + "\n"
