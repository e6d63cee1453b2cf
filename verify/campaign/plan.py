"""Run a ``kind = "plan"`` campaign: named runs of scenario files, every run's signals kept, for a report.

`load_plan(path)` validates the spec (`verify.campaign.plan_schema.Plan`) and names its runs
(case, gains, variant) in group order. `run_plan` runs them on the campaign runner
(`verify.campaign.runner.execute`: the result store, resume, Dask) in two stages: first every run
whose slip the scenario file gives, then every run whose slip is identified from a first-stage run's
log (`identify`) and told to the controller (`believe`). Runs with the same scenario text run once.

Examples
--------
>>> plan = load_plan("verify/physics/report.toml")
>>> plan.keys()[0], plan.group("timestep").cases
(('contour_10deg', 'shipped', 'uncompensated'), ['contour_10deg', 'circle5m_slope10deg'])
>>> plan.scenario(("contour_10deg", "previous", "known")).estimate.mode
'oracle'
"""
import copy
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

from common.errors import UserError
from common.files import read_toml
from common.schema import parse
from derivations.gains import load_gains
from tuning.gains_file import SHIPPED_GAINS
from tuning.slip_identification import identify_slip
from verify.sim.scenario import dump_scenario, parse_scenario
from verify.sim.slip_profiles import HeadingSlip, Profile

from .runner import Task, execute, unpack_record
from .spec import Run, _merge
from .spec_schema import CampaignSpec


class Recorded(NamedTuple):
    """One finished run: its `verify.sim.simulate.BatchResult` and the physics plant's per-period log."""

    result: object
    log: dict


@dataclass(frozen=True)
class LoadedPlan:
    """A validated plan spec: its `CampaignSpec`, the spec's folder and the named gain sets."""

    spec: CampaignSpec
    path: Path

    @property
    def plan(self):
        return self.spec.plan

    def keys(self):
        """Every run's (case, gains, variant), in group order, each once."""
        out = {}
        for g in self.plan.groups:
            for case in g.cases:
                for gains in g.gains:
                    for variant in g.variants:
                        out.setdefault((case, gains, variant), None)
        return list(out)

    def group(self, name):
        """The group called ``name``."""
        for g in self.plan.groups:
            if g.name == name:
                return g
        raise KeyError(name)

    def gains(self, name):
        """The `derivations.gains.Gains` of the gain set ``name`` (its file's, k2 scaled)."""
        return _gains(self.path.parent, self.plan.gains[name])

    def scenario(self, key):
        """The scenario of run ``key`` before any identified slip: the file, its variant's changes, the gains."""
        case, gains, variant = key
        v = self.plan.variants[variant]
        file = self.path.parent / self.plan.scenarios / f"{case}_{v.file}.toml"
        table = read_toml(file)
        for dotted in v.unset:
            *parents, last = dotted.split(".")
            node = table
            for p in parents:
                node = node.get(p, {})
            node.pop(last, None)
        where = f"{self.path}: run {case} / {gains} / {variant}"
        try:
            s = parse_scenario(_merge(table, copy.deepcopy(v.set)))
        except UserError as err:
            raise UserError(f"{where}: {err}") from None
        return s.with_(controller={"gains": self.gains(gains)})


def _gains(folder, entry):
    g = load_gains(folder / entry.file if entry.file is not None else SHIPPED_GAINS).gains
    return g if entry.k2_scale == 1.0 else g.replaced(k2=g.k2 * entry.k2_scale)


def load_plan(path):
    """Read and validate a plan spec file (`UserError` naming the field on a problem)."""
    path = Path(path)
    try:
        spec = parse(CampaignSpec, read_toml(path))
    except UserError as err:
        raise UserError(f"{path}: {err}") from None
    if spec.kind != "plan":
        raise UserError(f'{path}: kind: expected "plan", got {spec.kind!r}')
    return LoadedPlan(spec, path)


def identify(result, scenario, how):
    """The slip of `PlanIdentify` ``how`` fitted to a run's log after ``how.after_s`` (pose measured at the
    controller ticks, applied wheel speeds): {sigma, i_L, i_R} (+ sigma_cos, sigma_sin for ``heading``)."""
    r = result
    m = r.t >= how.after_s
    v = scenario.vehicle
    w = identify_slip(r.t[m], r.x[0, m], r.y[0, m], r.theta[0, m], r.wl[0, m], r.wr[0, m], v.wheel_radius,
                      v.track_width, sigma_model=how.model, icr_expansion=how.icr_expansion, bootstrap=0).windows[0]
    out = {"sigma": w.sigma, "i_L": w.i_L, "i_R": w.i_R}
    if how.model == "heading":
        out.update(sigma_cos=w.heading["sigma_cos"], sigma_sin=w.heading["sigma_sin"])
    return out


def believe(scenario, slip, icr_expansion):
    """``scenario`` with an identified slip (`identify`) as its [slip] profiles, on the track factor it was
    fitted with: a controller in ``estimate.mode = "exact"`` is told it (sigma(theta) at the measured heading)."""
    changes = {"slip": {k: Profile("constant", {"value": float(slip[k])}) for k in ("sigma", "i_L", "i_R")},
               "estimate": {"icr_expansion": icr_expansion}}
    if "sigma_cos" in slip:
        changes["slip_heading"] = HeadingSlip(sigma_cos=float(slip["sigma_cos"]), sigma_sin=float(slip["sigma_sin"]))
    return scenario.with_(**changes)


def _stage(scenarios, store, client, log):
    """Run ``{key: scenario}`` through the runner (each scenario text once); {key: `Recorded`}."""
    unique = {}
    for s in scenarios.values():
        unique.setdefault(dump_scenario(s), len(unique))
    runs = [Run(i, {}, parse_scenario(tomllib.loads(text))) for text, i in unique.items()]
    tasks = [Task(r.scenario.plant, [r], record=True) for r in runs]
    rows, _ = execute(tasks, store, client, log)
    done = {r.index: Recorded(*unpack_record(rows[r.index], r.scenario)) for r in runs}
    return {key: done[unique[dump_scenario(s)]] for key, s in scenarios.items()}


def run_plan(plan, store, client=None, log=None):
    """Every run of ``plan`` (a `LoadedPlan`): {(case, gains, variant): `Recorded`} and the identified slips
    {key: slip} of the second stage. ``store``: a `verify.campaign.runner.ResultStore`; ``client``: a Dask
    client or None (in this process)."""
    variants = plan.plan.variants
    keys = plan.keys()
    first = [k for k in keys if variants[k[2]].identify is None]
    sources = {}
    for case, gains, variant in keys:
        v = variants[variant]
        if v.identify is not None:
            source = (case, v.identify_gains or gains, plan.plan.identify[v.identify].source)
            sources[(case, gains, variant)] = source
            if source not in first:
                first.append(source)
    done = _stage({k: plan.scenario(k) for k in first}, store, client, log)
    slips, second = {}, {}
    for key, source in sources.items():
        how = plan.plan.identify[variants[key[2]].identify]
        slips[key] = identify(done[source].result, done[source].result.scenarios[0], how)
        second[key] = believe(plan.scenario(key), slips[key], how.icr_expansion)
    done.update(_stage(second, store, client, log))
    return done, slips
