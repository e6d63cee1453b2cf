"""The campaign spec file's schema: every key, bound, default and description (`CampaignSpec`).

`verify.campaign.spec.load_spec` validates a file with it and expands the result into runs;
``docs/reference/campaign.md`` is generated from it (`asmc.reference_docs`).
"""
import math
from typing import Literal

from pydantic import Field, create_model, field_validator, model_validator

from common.schema import Integer, Limit, Number, Record, Schema, Text
from verify.sim.metrics import METRICS
from verify.sim.trajectories import AnyTrajectory

from .plan_schema import Plan

KINDS = ("grid", "monte_carlo", "plan")
PLANTS = ("kinematic", "physics")
PARAMETERS = {
    "sigma_deg": ("deg", "lateral slip angle atan(sigma), constant"),
    "i_slip": ("", "longitudinal slip ratio of both sides, constant"),
    "slope_deg": ("deg", "side slope: with friction sets the traction limit (vehicle.traction_accel) and "
                  "ground.slope_deg"),
    "friction": ("", "friction coefficient mu: with slope_deg sets the traction limit, and ground.friction"),
    "speed": ("m/s", "reference speed at t = 0 (circle/figure-eight: omega scaled; waypoints, line, line_arc: "
              "speed)"),
    "path": ("", "name of a trajectory table in [paths]"),
    "start_offset": ("m", "distance of the start from the reference's start"),
    "start_bearing_deg": ("deg", "direction of that offset, from the reference heading, counter-clockwise"),
    "start_heading_deg": ("deg", "start heading minus the reference heading"),
    "noise_std": ("m, rad", "pose measurement noise (std of x, y and theta)"),
    "estimate_error": ("", "relative error of the slip estimate: it believes (1 + e) x the true slip"),
    "accel_limit": ("m/s^2", "controller ramp on the wheel commands (controller.accel_limit)"),
    "turn_limit_per_speed": ("rad/m", "turn limit |omega - omega_d| <= this x the applied speed, none at rest "
                             "(controller.turn_limit = 0 and controller.turn_limit_per_speed)"),
    "start_accel": ("m/s^2", "the reference starts from rest at this acceleration (trajectory.start_accel; 0: at "
                    "speed)"),
}
"""Parameters a campaign can vary: name -> (unit, what it sets)."""
DISTRIBUTIONS = {
    "values": "a list: a grid axis, or (Monte Carlo) drawn with equal probability",
    "range": "[start, stop, step]: a grid axis start, start + step, ... < stop",
    "uniform": "[low, high]: Monte Carlo only",
    "normal": "[mean, std]: Monte Carlo only",
}
EXTRA_METRICS = {
    "recovering_steps": ("", "controller steps with recovery blend weight < 1"),
    "ramped_steps": ("", "controller steps where the command ramp was active"),
    "max_spin": ("", "largest wheelspin ratio 1 - ground / wheel surface speed"),
    "max_dv": ("m/s", "largest change of v between two controller steps"),
    "max_dw": ("rad/s", "largest change of omega between two controller steps"),
    "max_dwheel_near": ("m/s", "largest change of a wheel surface-speed command per step with 1 + c X_e < 0.5"),
    "final_err": ("m", "position error at the end of the run"),
    "max_off_path": ("m", "largest position error over the run"),
}
ALL_METRICS = {**METRICS, **EXTRA_METRICS}
"""Every metric a campaign records per run: name -> (unit, what)."""
Metric = Literal[tuple(ALL_METRICS)]


class Axis(Schema):
    """How one parameter varies: exactly one of values, range, uniform, normal."""

    values: list[Number | Text] | None = Field(None, min_length=1, description=DISTRIBUTIONS["values"])
    range: tuple[Number, Number, Number] | None = Field(None, description=DISTRIBUTIONS["range"])
    uniform: tuple[Number, Number] | None = Field(None, description=DISTRIBUTIONS["uniform"])
    normal: tuple[Number, Number] | None = Field(None, description=DISTRIBUTIONS["normal"])

    @model_validator(mode="after")
    def _one(self):
        given = [k for k in DISTRIBUTIONS if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError(f"expected one of {', '.join(f'{{ {d} = ... }}' for d in DISTRIBUTIONS)}")
        if self.range is not None and not (self.range[2] > 0 and self.range[1] > self.range[0]):
            raise ValueError(f"range: needs start < stop and step > 0, got {list(self.range)}")
        if self.uniform is not None and not self.uniform[1] >= self.uniform[0]:
            raise ValueError(f"uniform: needs low <= high, got {list(self.uniform)}")
        if self.normal is not None and not self.normal[1] >= 0:
            raise ValueError(f"normal: std must be >= 0, got {self.normal[1]!r}")
        return self

    @property
    def form(self):
        """(name, argument) of the distribution given."""
        return next((k, getattr(self, k)) for k in DISTRIBUTIONS if getattr(self, k) is not None)


Parameters = create_model(
    "Parameters", __base__=Schema,
    __doc__="The parameters to vary (at least one), each an `Axis`: name = { values = [...] } and so on.",
    **{name: (Axis | None, Field(None, description=f"{what}{f' ({unit})' if unit else ''}"))
       for name, (unit, what) in PARAMETERS.items()})


class PassRule(Record):
    """A run fails when ``metric`` is non-finite or above ``limit``, or has more than ``max_singular_steps``
    stuck (zero-command) steps."""

    metric: Metric = Field("settle_2mm", description="the metric judged (any of the report's metrics)")
    limit: Limit = Field(math.inf, description="largest passing value, in the metric's unit (inf: any finite)")
    max_singular_steps: Number = Field(0.0, ge=0, description="largest number of zero-command steps that passes")

    def failed(self, metrics):
        value = metrics[self.metric]
        return bool(not math.isfinite(value) or value > self.limit
                    or metrics["singular_steps"] > self.max_singular_steps)


class Report(Schema):
    """What the campaign report shows."""

    metrics: list[Metric] = Field(["settle_2mm", "ss_peak", "max_off_path", "peak_wheel_speed", "singular_steps"],
                                  min_length=1, description="metrics tabulated per run and summarised")
    plot: list[Text] | None = Field(None, description="two numeric parameters, the x and y of the failure-region "
                                    "plot (absent: the first two numeric parameters; [] for none)")
    worst: Integer = Field(5, ge=0, description="how many of the worst runs are listed")
    worst_metric: Metric | None = Field(None, description="the metric that ranks them (absent: the pass metric)")

    @field_validator("plot")
    @classmethod
    def _pair(cls, value):
        if value is not None and len(value) not in (0, 2):
            raise ValueError("expected two parameter names (x and y of the failure-region plot)")
        return value


class CampaignSpec(Schema):
    """A campaign spec file."""

    name: Text = Field(min_length=1, description="the campaign's name (no / or \\): its output folder")
    description: Text = Field("", description="what the campaign checks")
    kind: Literal[KINDS] = Field("grid", description='"grid": the Cartesian product of every parameter\'s values '
                                 'or range; "monte_carlo": runs draws, run i from its own generator seeded with '
                                 '(seed, i); "plan": the runs [plan] lists (a report\'s runs, `verify.campaign.plan`)')
    plant: Literal[PLANTS] = Field("kinematic", description="the plant every run uses")
    seed: Integer = Field(0, ge=0, description="seed of the draws and of each run's noise")
    runs: Integer | None = Field(None, gt=0, description="monte_carlo only, and required there: the number of draws")
    chunk: Integer = Field(16, gt=0, description="runs per batch (one simulation call)")
    gains: Text | None = Field(None, description='"shipped" (tuning/gains.json) or the path of a gains file; '
                               "absent: the base scenario's")
    base: dict = Field({}, description="the base scenario table; file = 'scenario.toml' starts from a scenario "
                       "file. Absent keys: duration 20 s, a 3 m circle at 0.4 rad/s, start (0, 3, 0 deg), "
                       'controller variant "exact"')
    paths: dict[str, AnyTrajectory] = Field({}, description="named trajectory tables the path parameter chooses "
                                            "from")
    parameters: Parameters | None = Field(None, description="the parameters to vary (grid and monte_carlo)")
    plan: Plan | None = Field(None, description="kind = plan only, and required there: the runs")
    pass_: PassRule = Field(PassRule(), alias="pass", description="the pass criterion")
    report: Report = Report()

    @field_validator("name")
    @classmethod
    def _plain(cls, value):
        if any(ch in value for ch in "/\\"):
            raise ValueError("not a plain name (no / or \\)")
        return value

    @model_validator(mode="after")
    def _consistent(self):
        if (self.kind == "plan") != (self.plan is not None):
            raise ValueError("plan: required with kind = \"plan\" and only there")
        if self.kind == "plan":
            if self.parameters is not None or self.runs is not None:
                raise ValueError("parameters, runs: a plan lists its runs in [plan]")
            return self
        given = self.parameter_axes()
        if not given:
            raise ValueError("parameters: missing or empty (e.g. start_offset = { values = [0.1, 0.5] })")
        for name, axis in given.items():
            form, arg = axis.form
            if name == "path" and form != "values":
                raise ValueError(f"parameters.{name}: a path is chosen from a list: use {{ values = [...] }}")
            kinds = (str,) if name == "path" else (int, float)
            bad = [j for j, v in enumerate(arg) if not isinstance(v, kinds)] if form == "values" else []
            if bad:
                what = "a path name (a table in [paths])" if name == "path" else "a number"
                raise ValueError(f"parameters.{name}.values[{bad[0]}]: expected {what}")
            if self.kind == "grid" and form in ("uniform", "normal"):
                raise ValueError(f"parameters.{name}.{form}: a grid needs values or range (uniform/normal are for "
                                 "kind = monte_carlo)")
            if name == "path":
                for v in arg:
                    if v not in self.paths:
                        raise ValueError(f"parameters.path: {v!r} is not a table in [paths]")
        if self.kind == "grid" and self.runs is not None:
            raise ValueError("runs: a grid's size is the product of its axes; runs is for kind = monte_carlo")
        if self.kind == "monte_carlo" and self.runs is None:
            raise ValueError("runs: missing (the number of Monte Carlo draws)")
        numeric = [p for p in given if p != "path"]
        for j, p in enumerate(self.report.plot or []):
            if p not in numeric:
                raise ValueError(f"report.plot[{j}]: {p!r} is not a numeric parameter of this campaign")
        return self

    def parameter_axes(self):
        """{name: `Axis`} of the parameters given (in `PARAMETERS` order)."""
        if self.parameters is None:
            return {}
        return {k: getattr(self.parameters, k) for k in PARAMETERS if getattr(self.parameters, k) is not None}
