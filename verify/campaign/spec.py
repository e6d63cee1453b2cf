"""Campaign specs (TOML): a base scenario, the parameters to vary and how, the pass criterion.

A spec expands into a list of `Run` s -- one concrete scenario each -- in a fixed order, so a
run's content (and its hash) depends only on the spec and its index, never on the scheduler:

* ``kind = "grid"``: the Cartesian product of every parameter's ``values`` / ``range`` (in the
  order the parameters are written);
* ``kind = "monte_carlo"``: ``runs`` draws, run ``i`` drawn from its own generator seeded with
  ``(seed, i)`` (so adding runs keeps the first ones);
* ``kind = "plan"``: the named runs of ``[plan]``, for a report (`verify.campaign.plan` runs them;
  ``python -m verify.campaign`` does not).

The file's keys are `verify.campaign.spec_schema.CampaignSpec` (``docs/reference/campaign.md``);
every problem is a one-line `UserError` naming the field. Shipped specs: ``verify/campaign/specs/``.
"""
import copy
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from common.errors import UserError
from common.files import read_toml
from common.schema import parse
from derivations.gains import load_gains
from tuning.gains_file import SHIPPED_GAINS
from verify.sim.plant import traction_accel_limit
from verify.sim.scenario import parse_scenario
from verify.sim.trajectories import make_trajectory

from .spec_schema import ALL_METRICS, DISTRIBUTIONS, EXTRA_METRICS, KINDS, PARAMETERS, PLANTS, CampaignSpec, PassRule

__all__ = ["ALL_METRICS", "DISTRIBUTIONS", "EXTRA_METRICS", "KINDS", "PARAMETERS", "PLANTS", "PassRule", "Run",
           "Spec", "apply_parameters", "load_spec"]

SPEC_DIR = Path(__file__).resolve().parent / "specs"
DEFAULT_FRICTION = 0.8
BASE_DEFAULTS = {"duration": 20.0, "trajectory": {"kind": "circle", "radius": 3.0, "omega": 0.4},
                 "initial_pose": {"x": 0.0, "y": 3.0, "theta_deg": 0.0}, "controller": {"variant": "exact"}}
"""What a spec's ``[base]`` leaves out (`CampaignSpec.base` says so)."""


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


def _merge(base, over):
    out = copy.deepcopy(base)
    for k, v in over.items():
        out[k] = _merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else copy.deepcopy(v)
    return out


def _axis(axis, kind):
    """Grid axis values, or a Monte-Carlo sampler ``f(rng) -> value``, of one validated `Axis`."""
    form, arg = axis.form
    if form == "values":
        return list(arg) if kind == "grid" else (lambda rng, a=list(arg): a[int(rng.integers(len(a)))])
    if form == "range":
        a = arg
        values = [a[0] + j * a[2] for j in range(int(math.ceil((a[1] - a[0]) / a[2] - 1e-9)))]
        return values if kind == "grid" else (lambda rng, v=values: v[int(rng.integers(len(v)))])
    if form == "uniform":
        return lambda rng, lo=arg[0], hi=arg[1]: float(rng.uniform(lo, hi))
    return lambda rng, m=arg[0], s=arg[1]: float(rng.normal(m, s))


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
    if "speed" in type(traj).model_fields:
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


def load_spec(path, gains=None):
    """Read, validate and expand a campaign spec file into a `Spec`.

    ``gains``: a gains file whose gains every run uses instead of the spec's (``python -m
    verify.campaign --gains FILE``; read by `derivations.gains.load_gains`).

    Examples
    --------
    >>> spec = load_spec(SPEC_DIR / "recovery_grid.toml")
    >>> len(spec.runs) >= 500
    True
    """
    path = Path(path)
    data = read_toml(path)
    gains = None if gains is None else load_gains(gains).gains.as_dict()
    try:
        return _parse(data, path, gains)
    except UserError as err:
        raise UserError(f"{path}: {err}") from None


def _parse(data, path, gains=None):
    spec = parse(CampaignSpec, data)
    if spec.kind == "plan":
        raise UserError('kind = "plan": a report\'s runs, run by its report (verify.campaign.plan), not as a campaign')
    name, kind, seed = spec.name, spec.kind, spec.seed
    base = spec.base
    table = {}
    if "file" in base:
        if not isinstance(base["file"], str):
            raise UserError("base.file: expected a path string")
        table = read_toml((path.parent / base["file"]).resolve())
    table = _merge(table, {k: v for k, v in base.items() if k != "file"})
    table.setdefault("name", name)
    for key, value in BASE_DEFAULTS.items():
        table.setdefault(key, copy.deepcopy(value))
    if gains is not None or spec.gains is not None:
        table["controller"]["gains"] = gains if gains is not None else _gains(spec.gains, path)
    try:
        parse_scenario(table)
    except UserError as err:
        raise UserError(f"base: {err}") from None
    paths = {k: traj.params() for k, traj in spec.paths.items()}

    given = spec.parameter_axes()
    order = [k for k in data["parameters"] if k in given]  # the file's order: the grid's nesting
    axes = {k: _axis(given[k], kind) for k in order}
    if kind == "grid":
        for pname, values in axes.items():
            if pname != "path":
                for v in values:
                    _check_value(pname, v, f"parameters.{pname}")
        size = math.prod(len(v) for v in axes.values())
        if size > 1_000_000:
            raise UserError(f"parameters: the grid has {size} runs (at most 1,000,000)")
        combos = [dict(zip(axes, vals)) for vals in _product(list(axes.values()))]
    else:
        combos = []
        for i in range(spec.runs):
            rng = np.random.default_rng(np.random.SeedSequence([seed, i, 1]))
            combos.append({k: f(rng) for k, f in axes.items()})

    numeric = [p for p in order if p != "path"]
    rep = spec.report
    plot = tuple(rep.plot) if rep.plot is not None else tuple(numeric[:2] if len(numeric) >= 2 else [])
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
    return Spec(name, spec.description, kind, spec.plant, seed, spec.chunk, runs, data["parameters"], spec.pass_,
                tuple(rep.metrics), plot, rep.worst, rep.worst_metric or spec.pass_.metric, path)


def _gains(value, path):
    """Gains named by the spec: "shipped" (tuning/gains.json, what codegen ships) or a gains file."""
    if not isinstance(value, str):
        raise UserError("gains: expected \"shipped\" or the path of a gains JSON file")
    file = SHIPPED_GAINS if value == "shipped" else (path.parent / value)
    return load_gains(file).gains.as_dict()


def _product(axes):
    if not axes:
        yield ()
        return
    for v in axes[0]:
        for rest in _product(axes[1:]):
            yield (v, *rest)
