"""Scenario files (TOML): trajectory, start pose, controller, true slip, the controller's estimate of
it, vehicle, wheel drive, integration and physics-plant settings.

`Scenario` is the file's model (`common.schema.Record`): its fields, and the tables of
`verify.sim.scenario_tables`, are the one definition of every key, bound and default, from which
``docs/reference/scenario.md`` is generated (`asmc.reference_docs`). Examples:
``verify/sim/scenarios/*.toml``.

`load_scenario(path)` reads and validates one file; every problem is a `UserError`
``<file>: <table.key>: <what>, got <value>``. `dump_scenario` writes a scenario back (round trip:
written and read back, it is equal).
"""
import json
import math
from pathlib import Path
from typing import Literal

from pydantic import Field, model_validator

from common.errors import UserError
from common.files import read_toml
from common.schema import Number, Record, Text, parse

from .ground_slip import ground_slip, plane_problem
from .plant import DEFAULT_VEHICLE, Vehicle
from .scenario_reference import planned_reference
from .scenario_tables import (
    CONTROLLERS,
    ESTIMATE_MODES,
    RECOVERY_MODES,
    Actuator,
    Controller,
    Estimate,
    Ground,
    Outlier,
    PhysicsSettings,
    Pose,
    Recovery,
    Simulation,
    SlipTable,
)
from .slip_profiles import SLIP_CHANNELS
from .trajectories import AnyTrajectory, Circle, Trajectory

__all__ = ["CONTROLLERS", "ESTIMATE_MODES", "PLANTS", "RECOVERY_MODES", "Actuator", "Controller", "Estimate",
           "Ground", "Outlier", "PhysicsSettings", "Recovery", "Scenario", "Simulation", "Trajectory", "dump_scenario",
           "load_scenario", "parse_scenario", "shipped_scenarios"]

SCENARIO_DIR = Path(__file__).resolve().parent / "scenarios"
PLANTS = {
    "kinematic": "the paper's slip model (Eqs. 8, 11) with the [slip] profiles, and [slip.model] on the [ground] "
                 "plane, as the true slip",
    "physics": "the MuJoCo plant of verify.physics (python -m verify.physics run); [ground] and [physics] set "
               "it up, [slip] is only what the estimate is built from",
}
REQUIRED_TABLES = {"trajectory": "kind = " + " | ".join(("circle", "figure_eight", "waypoints", "line", "line_arc")),
                   "initial_pose": "x, y, theta_deg", "controller": "variant, reaching, rate_hz"}
"""Tables a file must hold (code may leave them at their defaults)."""


class Scenario(Record):
    """One closed-loop run. A file must hold ``trajectory``, ``initial_pose`` and ``controller`` (with its
    ``variant``); every other table and key may be left out (its default)."""

    name: Text = Field(min_length=1, description="the run's name (non-empty)")
    duration: Number = Field(gt=0, description="length of the run (s)")
    trajectory: AnyTrajectory = Field(Circle(), description="the reference path; required in a file")
    initial_pose: Pose = Field(Pose(0.5, 0.5, 45.0), description="where the robot starts; required in a file")
    controller: Controller = Field(Controller(), description="the law and its settings; required in a file")
    slip: SlipTable = SlipTable()
    estimate: Estimate = Estimate()
    vehicle: Vehicle = DEFAULT_VEHICLE
    actuator: Actuator = Actuator()
    simulation: Simulation = Simulation()
    description: Text = Field("", description="what the run shows")
    plant: Literal[tuple(PLANTS)] = Field("kinematic", description="; ".join(f'"{k}": {v}' for k, v in PLANTS.items()))
    ground: Ground = Ground()
    physics: PhysicsSettings = PhysicsSettings()

    @model_validator(mode="before")
    @classmethod
    def _slip_heading(cls, data):
        """Code may give the heading terms as ``slip_heading`` (a `HeadingSlip`) beside ``slip``."""
        if isinstance(data, dict) and "slip_heading" in data:
            data = dict(data)
            heading = data.pop("slip_heading")
            slip = data.get("slip", SlipTable())
            data["slip"] = _merged(slip if isinstance(slip, SlipTable) else SlipTable(**slip), {"heading": heading})
        return data

    @model_validator(mode="after")
    def _consistent(self):
        traj = self.trajectory
        planned = traj.plan is not None and traj.plan.path_duration is not None
        covered = traj.plan.path_duration if planned else self.duration  # the stretch of path the run asks for
        if getattr(traj, "closed", True) is False and traj.speed_plan is None and covered > traj.period:
            raise ValueError(f"{'trajectory.plan.path_duration' if planned else 'duration'}: {covered:g} s runs "
                             f"past the end of the open path ({traj.period:.6g} s); close it or shorten the run")
        if self.plant == "physics" and self.physics.timestep * 2 > 1.0 / self.controller.rate_hz:
            raise ValueError(f"physics.timestep: {self.physics.timestep:g} s leaves fewer than 2 steps per "
                             f"controller period ({1.0 / self.controller.rate_hz:g} s)")
        model = self.ground_model
        if model is not None:
            if plane_problem(model):
                raise ValueError(f"slip.model: {plane_problem(model)}")
            if self.vehicle.icr_expansion != 1.0:
                raise ValueError(f"vehicle.icr_expansion: {self.vehicle.icr_expansion:g}: on a slip model the "
                                 "effective track is 1 / slip.model.k_0; leave icr_expansion out")
            if self.slip.heading is not None:
                raise ValueError("slip.heading: a sloped ground gives sigma's heading terms (slip.model); leave "
                                 "slip.heading and slip.slope out")
        if traj.speed_plan is not None or traj.plan is not None:  # read or planned now: errors at load
            try:
                planned_reference(self)
            except UserError as err:
                raise ValueError(f"trajectory.{'plan' if traj.plan else 'speed_plan'}: {err}") from None
        return self

    @property
    def reference(self):
        """What the run follows: the trajectory, or with ``trajectory.speed_plan`` / ``[trajectory.plan]``
        the planned reference on its path (`verify.sim.scenario_reference`); the sampler reads this."""
        traj = self.trajectory
        if traj.speed_plan is None and traj.plan is None:
            return traj
        return planned_reference(self)

    @property
    def ground_model(self):
        """The `SlopeModel` driving the kinematic plant on the ground's plane: ``[slip.model]`` (an empty
        table: the prior); None without it (the ground then only shapes the speed plan) and on the physics
        plant (it makes its own slip)."""
        return self.slip.model if self.plant == "kinematic" else None

    @property
    def ground_slip(self):
        """The kinematic plant's slip from the ground (`verify.sim.ground_slip.GroundSlip`), or None."""
        model = self.ground_model
        return None if model is None else ground_slip(self.ground, model)

    @property
    def slip_heading(self):
        """The heading and speed terms of the true sigma (`verify.sim.slip_profiles.HeadingSlip`): the
        ground's on a slip model, else ``slip.heading``."""
        g = self.ground_slip
        return self.slip.terms if g is None else g.heading

    @property
    def slip_offsets(self):
        """(sigma, i_L, i_R) added to the ``[slip]`` profiles: the slip model's sigma_0, i_0, i_0 (else 0)."""
        g = self.ground_slip
        return (0.0, 0.0, 0.0) if g is None else (g.sigma_offset, g.i_offset, g.i_offset)

    @property
    def true_icr_expansion(self):
        """The plant's chi: 1 / k_0 on a slip model, else ``vehicle.icr_expansion``."""
        g = self.ground_slip
        return self.vehicle.icr_expansion if g is None else g.chi

    @property
    def believed_icr_expansion(self):
        """The chi of the controller's wheel-speed inverse: on a slip model the model's in the modes that know
        the slip (exact, scaled, biased, oracle), else ``estimate.icr_expansion``."""
        g = self.ground_slip
        known = self.estimate.mode in ("exact", "scaled", "biased", "oracle")
        return g.chi if g is not None and known else self.estimate.icr_expansion

    def with_(self, **changes):
        """Copy with top-level fields changed, or sub-fields of a table given as a dict (validated).

        Examples
        --------
        >>> s = Scenario("x", 1.0).with_(controller={"recovery": {"mode": "blend"}}, duration=2.0)
        >>> s.controller.recovery.mode, s.duration
        ('blend', 2.0)
        """
        heading = changes.pop("slip_heading", None)
        out = _merged(self, changes)
        return out if heading is None else _merged(out, {"slip": {"heading": heading}})

    def table(self):
        """The scenario as the nested dict a TOML file holds."""
        out = {"name": self.name, "description": self.description, "duration": self.duration, "plant": self.plant,
               "trajectory": self.trajectory.params(), "initial_pose": self.initial_pose.table()}
        for part in ("controller", "slip", "estimate", "vehicle", "actuator", "simulation", "ground", "physics"):
            out[part] = _table(getattr(self, part))
        return out


def _merged(record, changes):
    """``record`` with ``changes`` applied, a dict for a nested record merged into it (validated)."""
    values = {k: getattr(record, k) for k in type(record).model_fields}
    for key, value in changes.items():
        current = values.get(key)
        if isinstance(value, dict) and isinstance(current, Record) and not isinstance(current, Pose):
            value = _merged(current, value)
        values[key] = value
    return type(record)(**values)


def _table(record):
    """A record as the nested dict of its file table (absent optional keys left out)."""
    if hasattr(record, "table"):
        return record.table()
    if hasattr(record, "as_dict"):
        return record.as_dict()
    out = {}
    for key in type(record).model_fields:
        value = getattr(record, key)
        if value is None:
            continue
        out[key] = _table(value) if isinstance(value, Record) or hasattr(value, "as_dict") else value
    return out


def parse_scenario(data, where=""):
    """Validate the dict of a scenario file and build a `Scenario` (errors name the field).

    Examples
    --------
    >>> parse_scenario({"name": "x", "duration": 1.0, "trajectory": {"kind": "circle"},
    ...                 "initial_pose": {"x": 0, "y": 0, "theta_deg": 0}, "controller": {"variant": "exact"},
    ...                 "vehicle": {"track_width": -1}})
    Traceback (most recent call last):
    ...
    common.errors.UserError: vehicle.track_width: must be > 0, got -1
    """
    if isinstance(data, dict):
        for key, hint in REQUIRED_TABLES.items():
            if key not in data:
                raise UserError(f"{where + ' ' if where else ''}{key}: missing table ({hint})")
        controller = data["controller"]
        if isinstance(controller, dict) and "variant" not in controller:
            raise UserError(f"{where + ' ' if where else ''}controller.variant: missing (one of "
                            f"{', '.join(CONTROLLERS)})")
    return parse(Scenario, data, where)


def load_scenario(path):
    """Read and validate a scenario file.

    Raises
    ------
    UserError
        ``<file>: <field>: <what>`` for unreadable, malformed or invalid files.
    """
    path = Path(path)
    data = read_toml(path)
    traj = data.get("trajectory")
    if isinstance(traj, dict) and isinstance(traj.get("speed_plan"), str) and traj["speed_plan"]:
        # a plan table relative to the scenario file (kept absolute: the scenario may be written elsewhere)
        data = {**data, "trajectory": {**traj, "speed_plan": str((path.parent / traj["speed_plan"]).resolve())}}
    return parse_scenario(data, f"{path}:")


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


def _changed(table, default, atomic):
    """The keys of ``table`` whose values differ from ``default``: nested tables key by key, those
    named in ``atomic`` whole."""
    out = {}
    for key, value in table.items():
        base = default.get(key) if isinstance(default, dict) else None
        if isinstance(value, dict) and isinstance(base, dict) and key not in atomic:
            value = _changed(value, base, atomic)
            if value:
                out[key] = value
        elif value != base:
            out[key] = value
    return out


def dump_scenario(scenario, defaults=True):
    """TOML text that `load_scenario` reads back into an equal scenario.

    ``defaults=False`` leaves out every key at its default (the required tables stay), so the
    text says only what this run sets.

    Examples
    --------
    >>> import tomllib
    >>> s = load_scenario(SCENARIO_DIR / "paper_slip_exact.toml")
    >>> short = dump_scenario(s, defaults=False)
    >>> "[physics]" in short, "[physics]" in dump_scenario(s)
    (False, True)
    >>> parse_scenario(tomllib.loads(short)) == s
    True
    """
    table = scenario.table()
    if not defaults:
        whole = ("trajectory", "initial_pose", "gains", "heading") + SLIP_CHANNELS
        short = _changed(table, Scenario(scenario.name, scenario.duration).table(), whole)
        short["controller"] = {"variant": table["controller"]["variant"], **short.get("controller", {})}
        table = {**short, **{k: table[k] for k in ("name", "duration", "trajectory", "initial_pose")}}
    lines = []
    for key in ("name", "description", "duration", "plant"):
        if key in table:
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
    if "slip" in table:
        section("slip", table["slip"], inline=SLIP_CHANNELS + ("heading",))
    for name in ("estimate", "vehicle", "actuator", "simulation", "ground", "physics"):
        if name in table:
            section(name, table[name])
    return "\n".join(lines) + "\n"
