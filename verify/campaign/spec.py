"""Campaign specs (TOML): a base scenario, the parameters to vary and how, the pass criterion.

A spec expands into a list of `Run` s -- one concrete scenario each -- in a fixed order, so a
run's content (and its hash) depends only on the spec and its index, never on the scheduler:

* ``kind = "grid"``: the Cartesian product of every parameter's ``values`` / ``range`` (in the
  order the parameters are written);
* ``kind = "monte_carlo"``: ``runs`` draws, run ``i`` drawn from its own generator seeded with
  ``(seed, i)`` (so adding runs keeps the first ones).

Every problem is a one-line `UserError` naming the field. See ``verify/campaign/README.md`` and
the shipped specs in ``verify/campaign/specs/``.
"""
import copy
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from common.errors import UserError
from common.files import read_toml
from common.validate import number
from verify.sim.metrics import METRICS
from verify.sim.plant import traction_accel_limit
from verify.sim.scenario import parse_scenario
from verify.sim.trajectories import make_trajectory

SPEC_DIR = Path(__file__).resolve().parent / "specs"
SHIPPED_GAINS = Path(__file__).resolve().parents[2] / "tuning" / "gains.json"
KINDS = ("grid", "monte_carlo")
PLANTS = ("kinematic", "physics")

PARAMETERS = {
    "sigma_deg": ("deg", "lateral slip angle atan(sigma), constant"),
    "i_slip": ("", "longitudinal slip ratio of both sides, constant"),
    "slope_deg": ("deg", "side slope: with friction sets the traction limit (vehicle.traction_accel) and ground.slope_deg"),
    "friction": ("", "friction coefficient mu: with slope_deg sets the traction limit, and ground.friction"),
    "speed": ("m/s", "reference speed at t = 0 (circle/figure-eight: omega scaled; waypoints: speed)"),
    "path": ("", "name of a trajectory table in [paths]"),
    "start_offset": ("m", "distance of the start from the reference's start"),
    "start_bearing_deg": ("deg", "direction of that offset, from the reference heading, counter-clockwise"),
    "start_heading_deg": ("deg", "start heading minus the reference heading"),
    "noise_std": ("m, rad", "pose measurement noise (std of x, y and theta)"),
    "estimate_error": ("", "relative error of the slip estimate: it believes (1 + e) x the true slip"),
    "accel_limit": ("m/s^2", "controller ramp on the wheel commands (controller.accel_limit)"),
    "turn_limit_per_speed": ("rad/m", "turn limit |omega - omega_d| <= this x the applied speed, none at rest "
                             "(controller.turn_limit = 0 and controller.turn_limit_per_speed)"),
    "start_accel": ("m/s^2", "the reference starts from rest at this acceleration (trajectory.start_accel; 0: at speed)"),
}
"""Parameters a campaign can vary: name -> (unit, what it sets)."""
DISTRIBUTIONS = {
    "values": "a list: a grid axis, or (Monte Carlo) drawn with equal probability",
    "range": "[start, stop, step]: a grid axis start, start + step, ... < stop",
    "uniform": "[low, high]: Monte Carlo only",
    "normal": "[mean, std]: Monte Carlo only",
}
DEFAULT_FRICTION = 0.8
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


@dataclass(frozen=True)
class PassRule:
    """A run fails when ``metric`` is non-finite or above ``limit``, or has more than
    ``max_singular_steps`` stuck (zero-command) steps."""

    metric: str = "settle_2mm"
    limit: float = math.inf
    max_singular_steps: float = 0.0

    def failed(self, metrics):
        value = metrics[self.metric]
        return bool(not math.isfinite(value) or value > self.limit
                    or metrics["singular_steps"] > self.max_singular_steps)


@dataclass(frozen=True)
class Run:
    """One run of a campaign: its index, the parameter values it was given and its scenario."""

    index: int
    params: dict
    scenario: object


@dataclass(frozen=True)
class Spec:
    name: str
    description: str
    kind: str
    plant: str
    seed: int
    chunk: int
    runs: list
    parameters: dict
    rule: PassRule
    report_metrics: tuple
    plot: tuple
    worst: int
    worst_metric: str
    path: Path


def _number(value, where, *, positive=False, integer=False):
    return number(value, where, integer=integer, **({"low": 0, "low_open": True} if positive else {}))


def _merge(base, over):
    out = copy.deepcopy(base)
    for k, v in over.items():
        out[k] = _merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else copy.deepcopy(v)
    return out


def _axis(name, table, kind):
    """Grid axis values, or a Monte-Carlo sampler ``f(rng) -> value``, of one parameter."""
    where = f"parameters.{name}"
    if not isinstance(table, dict) or len(table) != 1:
        raise UserError(f"{where}: expected one of {', '.join(f'{{ {d} = ... }}' for d in DISTRIBUTIONS)}")
    (form, arg), = table.items()
    if form not in DISTRIBUTIONS:
        raise UserError(f"{where}.{form}: unknown distribution; choose one of {', '.join(DISTRIBUTIONS)}")
    if form == "values":
        if not isinstance(arg, list) or not arg:
            raise UserError(f"{where}.values: expected a non-empty list")
        for j, v in enumerate(arg):
            if name == "path":
                if not isinstance(v, str):
                    raise UserError(f"{where}.values[{j}]: expected a path name (a table in [paths])")
            else:
                _number(v, f"{where}.values[{j}]")
        return list(arg) if kind == "grid" else (lambda rng, a=list(arg): a[int(rng.integers(len(a)))])
    if name == "path":
        raise UserError(f"{where}: a path is chosen from a list: use {{ values = [...] }}")
    if not isinstance(arg, list) or len(arg) != (3 if form == "range" else 2):
        raise UserError(f"{where}.{form}: expected {'[start, stop, step]' if form == 'range' else '[a, b]'}")
    a = [_number(v, f"{where}.{form}[{j}]") for j, v in enumerate(arg)]
    if form == "range":
        if not a[2] > 0 or not a[1] > a[0]:
            raise UserError(f"{where}.range: needs start < stop and step > 0, got {arg}")
        values = [a[0] + j * a[2] for j in range(int(math.ceil((a[1] - a[0]) / a[2] - 1e-9)))]
        return values if kind == "grid" else (lambda rng, v=values: v[int(rng.integers(len(v)))])
    if kind == "grid":
        raise UserError(f"{where}.{form}: a grid needs values or range (uniform/normal are for kind = monte_carlo)")
    if form == "uniform":
        if not a[1] >= a[0]:
            raise UserError(f"{where}.uniform: needs low <= high, got {arg}")
        return lambda rng, lo=a[0], hi=a[1]: float(rng.uniform(lo, hi))
    if not a[1] >= 0:
        raise UserError(f"{where}.normal: std must be >= 0, got {a[1]!r}")
    return lambda rng, m=a[0], s=a[1]: float(rng.normal(m, s))


def _check_value(name, value, where):
    if name in ("friction", "noise_std", "start_offset", "start_accel", "turn_limit_per_speed") and value < 0:
        raise UserError(f"{where}: {name} must be >= 0, got {value!r}")
    if name == "accel_limit" and not value > 0:
        raise UserError(f"{where}: accel_limit must be > 0, got {value!r}")
    if name == "speed" and not value > 0:
        raise UserError(f"{where}: speed must be > 0, got {value!r}")
    if name in ("i_slip",) and not -1 < value < 1:
        raise UserError(f"{where}: i_slip must be in (-1, 1), got {value!r}")
    if name == "estimate_error" and not value > -1:
        raise UserError(f"{where}: estimate_error must be > -1, got {value!r}")
    if name == "sigma_deg" and not abs(value) < 90:
        raise UserError(f"{where}: sigma_deg must be within (-90, 90), got {value!r}")


def _scaled_trajectory(table, speed, where):
    """The trajectory table with its speed set so the reference moves at ``speed`` at t = 0."""
    soft = {k: v for k, v in table.items() if k == "start_accel"}
    traj = make_trajectory({k: v for k, v in table.items() if k != "start_accel"}, where)
    if table["kind"] == "waypoints":
        return {**traj.params(), "speed": float(speed), **soft}
    v0 = float(traj.reference(np.array([0.0]))[0, 3])
    params = traj.params()
    params["omega"] = params["omega"] * speed / v0
    return {**params, **soft}


def apply_parameters(base_table, params, paths, where="run"):
    """The scenario table of ``base_table`` with the campaign parameters ``params`` applied."""
    t = copy.deepcopy(base_table)
    if "path" in params:
        t["trajectory"] = copy.deepcopy(paths[params["path"]])
    if "speed" in params:
        t["trajectory"] = _scaled_trajectory(t["trajectory"], params["speed"], f"{where}: trajectory")
    if params.get("start_accel", 0) > 0:
        t["trajectory"] = {**t["trajectory"], "start_accel": float(params["start_accel"])}
    slip = t.setdefault("slip", {})
    if "sigma_deg" in params:
        slip["sigma"] = {"kind": "constant", "value": float(params["sigma_deg"]), "unit": "deg"}
    if "i_slip" in params:
        slip["i_L"] = slip["i_R"] = {"kind": "constant", "value": float(params["i_slip"])}
    vehicle = t.setdefault("vehicle", {})
    if "slope_deg" in params or "friction" in params:
        accel = float(traction_accel_limit(params.get("friction", DEFAULT_FRICTION), params.get("slope_deg", 0.0)))
        if not accel > 0:
            raise UserError(f"{where}: friction {params.get('friction', DEFAULT_FRICTION):g} cannot hold the robot "
                            f"on a {params.get('slope_deg', 0.0):g} deg slope (mu < tan(slope))")
        vehicle["traction_accel"] = accel
        ground = t.setdefault("ground", {})  # what the physics plant tilts and rubs against
        ground["slope_deg"] = float(params.get("slope_deg", ground.get("slope_deg", 0.0)))
        ground["friction"] = float(params.get("friction", ground.get("friction", DEFAULT_FRICTION)))
    controller = t.setdefault("controller", {})
    if "accel_limit" in params:
        controller["accel_limit"] = float(params["accel_limit"])
    if "turn_limit_per_speed" in params:
        controller["turn_limit"] = 0.0
        controller["turn_limit_per_speed"] = float(params["turn_limit_per_speed"])
    if "noise_std" in params:
        t.setdefault("simulation", {})["noise_std"] = float(params["noise_std"])
    if "estimate_error" in params:
        t["estimate"] = {"mode": "scaled", "scale": 1.0 + float(params["estimate_error"])}
    if any(k in params for k in ("start_offset", "start_bearing_deg", "start_heading_deg")):
        ref = make_trajectory(t["trajectory"], f"{where}: trajectory").reference(np.array([0.0]))[0]
        r = float(params.get("start_offset", 0.0))
        bearing = ref[2] + math.radians(params.get("start_bearing_deg", 0.0))
        t["initial_pose"] = {"x": float(ref[0] + r * math.cos(bearing)), "y": float(ref[1] + r * math.sin(bearing)),
                             "theta_deg": math.degrees(ref[2]) + float(params.get("start_heading_deg", 0.0))}
    return t


def _run_seed(seed, index):
    return int(np.random.SeedSequence([seed, index]).generate_state(1)[0])


def load_spec(path):
    """Read, validate and expand a campaign spec file into a `Spec`.

    Examples
    --------
    >>> spec = load_spec(SPEC_DIR / "recovery_grid.toml")
    >>> len(spec.runs) >= 500
    True
    """
    path = Path(path)
    data = read_toml(path)
    try:
        return _parse(data, path)
    except UserError as err:
        raise UserError(f"{path}: {err}") from None


def _parse(data, path):
    allowed = {"name", "description", "kind", "plant", "seed", "runs", "chunk", "gains", "base", "paths",
               "parameters", "pass", "report"}
    extra = sorted(set(data) - allowed)
    if extra:
        raise UserError(f"{extra[0]}: unknown key (allowed: {', '.join(sorted(allowed))})")
    name = data.get("name")
    if not isinstance(name, str) or not name or any(ch in name for ch in "/\\"):
        raise UserError("name: missing, or not a plain non-empty string")
    description = data.get("description", "")
    if not isinstance(description, str):
        raise UserError("description: expected a string")
    kind = data.get("kind", "grid")
    if kind not in KINDS:
        raise UserError(f"kind: unknown kind {kind!r}; choose one of {', '.join(KINDS)}")
    plant = data.get("plant", "kinematic")
    if plant not in PLANTS:
        raise UserError(f"plant: unknown plant {plant!r}; choose one of {', '.join(PLANTS)}")
    seed = _number(data.get("seed", 0), "seed", integer=True)
    if seed < 0:
        raise UserError(f"seed: must be >= 0, got {seed}")
    chunk = _number(data.get("chunk", 16), "chunk", positive=True, integer=True)

    base = data.get("base", {})
    if not isinstance(base, dict):
        raise UserError("base: expected a table (a scenario, optionally file = 'scenario.toml' to start from)")
    table = {}
    if "file" in base:
        if not isinstance(base["file"], str):
            raise UserError("base.file: expected a path string")
        table = read_toml((path.parent / base["file"]).resolve())
    table = _merge(table, {k: v for k, v in base.items() if k != "file"})
    table.setdefault("name", name)
    table.setdefault("duration", 20.0)
    table.setdefault("trajectory", {"kind": "circle", "radius": 3.0, "omega": 0.4})
    table.setdefault("initial_pose", {"x": 0.0, "y": 3.0, "theta_deg": 0.0})
    table.setdefault("controller", {"variant": "exact"})
    if "gains" in data:
        table["controller"]["gains"] = _gains(data["gains"], path)
    try:
        parse_scenario(table)
    except UserError as err:
        raise UserError(f"base: {err}") from None

    paths = data.get("paths", {})
    if not isinstance(paths, dict):
        raise UserError("paths: expected a table of trajectory tables")
    for pname, ptable in paths.items():
        make_trajectory(ptable, f"paths.{pname}")

    params = data.get("parameters", {})
    if not isinstance(params, dict) or not params:
        raise UserError("parameters: missing or empty (e.g. start_offset = { values = [0.1, 0.5] })")
    axes = {}
    for pname, ptable in params.items():
        if pname not in PARAMETERS:
            raise UserError(f"parameters.{pname}: unknown parameter; choose from {', '.join(PARAMETERS)}")
        axes[pname] = _axis(pname, ptable, kind)
        if kind == "grid":
            for v in axes[pname]:
                if pname == "path":
                    if v not in paths:
                        raise UserError(f"parameters.path: {v!r} is not a table in [paths]")
                else:
                    _check_value(pname, v, f"parameters.{pname}")
        elif pname == "path" and isinstance(params[pname], dict):
            for v in params[pname].get("values", []):
                if v not in paths:
                    raise UserError(f"parameters.path: {v!r} is not a table in [paths]")

    if kind == "grid":
        if "runs" in data:
            raise UserError("runs: a grid's size is the product of its axes; runs is for kind = monte_carlo")
        size = math.prod(len(v) for v in axes.values())
        if size > 1_000_000:
            raise UserError(f"parameters: the grid has {size} runs (at most 1,000,000)")
        combos = [dict(zip(axes, vals)) for vals in _product(list(axes.values()))]
    else:
        n = _number(data.get("runs", 0), "runs", positive=True, integer=True)
        combos = []
        for i in range(n):
            rng = np.random.default_rng(np.random.SeedSequence([seed, i, 1]))
            combos.append({k: f(rng) for k, f in axes.items()})

    rule, report_metrics, plot, worst, worst_metric = _parse_rule_report(data, list(axes))

    runs = []
    for i, combo in enumerate(combos):
        where = f"run {i} ({', '.join(f'{k}={v}' for k, v in combo.items())})"
        for k, v in combo.items():
            if k != "path":
                _check_value(k, v, where)
        t = apply_parameters(table, combo, paths, where)
        t["name"] = f"{name}_{i:05d}"
        sim = t.setdefault("simulation", {})
        if "seed" not in base.get("simulation", {}):
            sim["seed"] = _run_seed(seed, i)
        try:
            scenario = parse_scenario(t)
        except UserError as err:
            raise UserError(f"{where}: {err}") from None
        runs.append(Run(i, combo, scenario))
    return Spec(name, description, kind, plant, seed, chunk, runs, params, rule, report_metrics, plot, worst,
                worst_metric, path)


def _gains(value, path):
    """Gains named by the spec: "shipped" (tuning/gains.json, what codegen ships) or a gains file."""
    from tuning.gains_file import load_gains

    if not isinstance(value, str):
        raise UserError("gains: expected \"shipped\" or the path of a gains JSON file")
    file = SHIPPED_GAINS if value == "shipped" else (path.parent / value)
    return load_gains(file)[1].as_dict()


def _product(axes):
    if not axes:
        yield ()
        return
    for v in axes[0]:
        for rest in _product(axes[1:]):
            yield (v, *rest)


def _metric_name(value, where):
    if value not in ALL_METRICS:
        raise UserError(f"{where}: unknown metric {value!r}; choose from {', '.join(ALL_METRICS)}")
    return value


def _parse_rule_report(data, param_names):
    rule_t = data.get("pass", {})
    if not isinstance(rule_t, dict):
        raise UserError("pass: expected a table (metric, limit, max_singular_steps)")
    extra = sorted(set(rule_t) - {"metric", "limit", "max_singular_steps"})
    if extra:
        raise UserError(f"pass.{extra[0]}: unknown key (allowed: limit, max_singular_steps, metric)")
    rule = PassRule(_metric_name(rule_t.get("metric", "settle_2mm"), "pass.metric"),
                    float(_number(rule_t["limit"], "pass.limit")) if "limit" in rule_t else math.inf,
                    float(_number(rule_t.get("max_singular_steps", 0), "pass.max_singular_steps")))
    rep = data.get("report", {})
    if not isinstance(rep, dict):
        raise UserError("report: expected a table (metrics, plot, worst, worst_metric)")
    extra = sorted(set(rep) - {"metrics", "plot", "worst", "worst_metric"})
    if extra:
        raise UserError(f"report.{extra[0]}: unknown key (allowed: metrics, plot, worst, worst_metric)")
    metrics = rep.get("metrics", ["settle_2mm", "ss_peak", "max_off_path", "peak_wheel_speed", "singular_steps"])
    if not isinstance(metrics, list) or not metrics:
        raise UserError("report.metrics: expected a non-empty list of metric names")
    metrics = tuple(_metric_name(m, f"report.metrics[{j}]") for j, m in enumerate(metrics))
    numeric_params = [p for p in param_names if p != "path"]
    plot = rep.get("plot", numeric_params[:2] if len(numeric_params) >= 2 else [])
    if not isinstance(plot, list) or len(plot) not in (0, 2):
        raise UserError("report.plot: expected two parameter names (x and y of the failure-region plot)")
    for j, p in enumerate(plot):
        if p not in numeric_params:
            raise UserError(f"report.plot[{j}]: {p!r} is not a numeric parameter of this campaign")
    worst = _number(rep.get("worst", 5), "report.worst", integer=True)
    if worst < 0:
        raise UserError(f"report.worst: must be >= 0, got {worst}")
    worst_metric = _metric_name(rep.get("worst_metric", rule.metric), "report.worst_metric")
    return rule, metrics, tuple(plot), worst, worst_metric
