"""Tuning requirements: what the tuned law must (hard) or should (soft) achieve, read from TOML.

A requirements file is a list of ``[[requirement]]`` tables (`Requirement`: every key, bound and
default; ``docs/reference/requirements.md`` is generated from it)::

    [[requirement]]
    metric = "settle_time"     # one of METRICS
    scenario = "circle_noslip" # a scenario name; omitted: every tuning scenario (worst case)
    bound = 1.0                # upper bound, in the metric's unit; every metric is "lower is better"
    kind = "soft"              # "hard" (a constraint) or "soft" (minimised); default soft
    band = 0.002               # settle_time only: the position band (m), default 0.002
    at = 1.0                   # error_at only: the time (s)
    name = "..."               # optional label

Each requirement becomes a normalised value ``value / bound`` (met when <= 1), as MATLAB's
systune does: the tuner minimises the largest normalised soft value subject to every hard one
below 1. Values are always computed on the exact, unsmoothed law (`verify.sim.simulate`, with the
metric functions of `verify.sim.metrics`); the tuner's smooth stand-ins live in
`tuning.surrogates`.
"""
from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import Field, model_validator

from common.errors import UserError
from common.schema import Flag, Number, Record, Schema, Text, parse

DEFAULT_FILE = Path(__file__).resolve().parent / "requirements" / "default.toml"
ANY_ROBOT_FILE = Path(__file__).resolve().parent / "requirements" / "any_robot.toml"
"""Worst-case requirements over any tuning set, used when yours is not the default set."""
METRICS = {
    "settle_time": ("s", "time to reach and stay within the band (position error)"),
    "error_at": ("m", "position error at time 'at'"),
    "steady_peak": ("m", "peak position error over the last third of the run"),
    "steady_rms": ("m", "RMS position error over the last third of the run"),
    "chattering": ("m/s per s", "wheel surface-speed total variation per second, last third"),
    "peak_wheel_speed": ("m/s", "peak wheel surface speed"),
    "peak_command": ("m/s", "peak wheel surface speed the law commands before saturation"),
    "time_saturated": ("s", "time with the wheel commands saturated"),
    "singular_time": ("s", "time with the law's command zeroed at the singular set 1 + c X_e <= eps"),
    "oscillation": ("m", "amplitude of the largest spectral peak of the off-path error (normal to the reference "
                    "heading) over the last third of the run; the kinematic tuner has no stand-in for it: use it "
                    "with --physics"),
    "domain_use": ("-", "largest c |X_e| over the run: the along-track error as a share of the law's domain "
                   "radius 1/c (1: an error that size behind the robot is on the singular set)"),
}
KINDS = ("hard", "soft")
DEFAULT_BAND = 0.002


class Requirement(Record):
    """One requirement: every metric is "lower is better", normalised as value / bound (met when <= 1)."""

    metric: Literal[tuple(METRICS)] = Field(description="what is measured: " + "; ".join(
        f"{k} ({u}): {w}" for k, (u, w) in METRICS.items()))
    bound: Number = Field(gt=0, description="upper bound, in the metric's unit (the requirement is normalised "
                          "by it)")
    kind: Literal[KINDS] = Field("soft", description='"hard": a constraint; "soft": minimised with the others '
                                 "(the largest normalised soft value)")
    scenario: Text | None = Field(None, min_length=1, description="a tuning scenario's name; absent: every "
                                  "tuning scenario (the worst case)")
    band: Number = Field(DEFAULT_BAND, gt=0, description="settle_time only: the position band (m)")
    at: Number | None = Field(None, gt=0, description="error_at only, and required there: the time (s)")
    name: Text = Field("", description="a label; absent: metric, detail and scenario")
    relative: Flag = Field(False, description="true: ``bound`` is a factor on the value the tuner's start gains "
                           "reach (--start-gains, else the paper's gains): with 1 the tuned gains may not be worse "
                           "than the start on it")

    @model_validator(mode="before")
    @classmethod
    def _band_and_time(cls, data):
        if isinstance(data, dict):
            metric = data.get("metric")
            if "band" in data and metric != "settle_time":
                raise ValueError("band: only settle_time takes a band")
            if metric == "error_at" and "at" not in data:
                raise ValueError("at: missing (error_at needs the time in s)")
            if "at" in data and metric != "error_at":
                raise ValueError("at: only error_at takes a time")
        return data

    @property
    def label(self):
        """A short readable name, e.g. ``settle_time(2 mm) circle_noslip``."""
        if self.name:
            return self.name
        detail = ""
        if self.metric == "settle_time":
            detail = f"({self.band * 1000:g} mm)"
        elif self.metric == "error_at":
            detail = f"({self.at:g} s)"
        relative = f" (<= {self.bound:g} x start)" if self.relative else ""
        return f"{self.metric}{detail} {self.scenario or 'all'}{relative}"

    @property
    def unit(self):
        return METRICS[self.metric][0]


class RequirementsFile(Schema):
    """A requirements file: a list of ``[[requirement]]`` tables, each label at most once."""

    requirement: list[Requirement] = Field(min_length=1, description="the requirements (`Requirement`)")

    @model_validator(mode="after")
    def _unique(self):
        labels = [r.label for r in self.requirement]
        dup = sorted({x for x in labels if labels.count(x) > 1})
        if dup:
            raise ValueError(f"requirement {dup[0]!r} given twice")
        return self


def parse_requirements(data, where="requirements"):
    """Requirements from a parsed TOML document; `UserError` names the first bad field.

    Examples
    --------
    >>> parse_requirements({"requirement": [{"metric": "steady_peak", "bound": 0.001}]})[0].label
    'steady_peak all'
    >>> parse_requirements({"requirement": [{"metric": "steady_peak", "bound": 0}]})
    Traceback (most recent call last):
    ...
    common.errors.UserError: requirements.requirement[0].bound: must be > 0, got 0
    """
    if isinstance(data, dict) and "requirement" not in data and not (set(data) - {"requirement"}):
        raise UserError(f"{where}: no [[requirement]] tables")
    return parse(RequirementsFile, data, where).requirement


def load_requirements(path=DEFAULT_FILE):
    """`parse_requirements` of a TOML file; every error is one line naming the file."""
    from common.files import read_toml

    data = read_toml(path)
    return parse_requirements(data, where=str(path))


def requirements_for(path, names):
    """(requirements, file) for tuning scenarios ``names``: ``path``'s, checked against them; without a
    path, `DEFAULT_FILE` when it fits the set (the project's scenarios), else `ANY_ROBOT_FILE`.

    Examples
    --------
    >>> _, used = requirements_for(None, ["my_robot"])
    >>> used.name
    'any_robot.toml'
    """
    if path is not None:
        reqs = load_requirements(path)
        check_scenarios(reqs, names, where=str(path))
        return reqs, Path(path)
    reqs = load_requirements(DEFAULT_FILE)
    if all(r.scenario is None or r.scenario in names for r in reqs):
        return reqs, DEFAULT_FILE
    return load_requirements(ANY_ROBOT_FILE), ANY_ROBOT_FILE


def check_scenarios(requirements, names, where="requirements"):
    """`UserError` if a requirement names a scenario that is not among ``names``."""
    for r in requirements:
        if r.scenario is not None and r.scenario not in names:
            raise UserError(f"{where}: requirement {r.label!r} names scenario {r.scenario!r}, which is not in "
                            f"the tuning set ({', '.join(names)})")


def resolve_relative(requirements, scenarios, gains, estimator=None):
    """``requirements`` with each relative bound made absolute: its factor times the value the start
    ``gains`` (and online ``estimator`` parameters, a dict) reach on ``scenarios`` (`evaluate`).

    `UserError` when a start value is not finite and positive (nothing to be no worse than).

    Examples
    --------
    >>> from verify.sim.scenario import load_scenario
    >>> s = load_scenario("tuning/scenarios/tune/circle_noslip.toml").with_(duration=2.0)
    >>> r = resolve_relative([Requirement("peak_wheel_speed", 1.0, relative=True)], [s], (1.5, 1.5, 3, 3, 1.5, 0.5, 2))
    >>> r[0].label, r[0].relative, round(r[0].bound, 3)
    ('peak_wheel_speed all (<= 1 x start)', False, 1.479)
    """
    relative = [r for r in requirements if r.relative]
    if not relative:
        return list(requirements)
    start = evaluate(relative, scenarios, gains, estimator=None if estimator is None else [estimator])[0]
    values = dict(zip(map(id, relative), start))
    out = []
    for r in requirements:
        if r.relative:
            value = float(values[id(r)])
            if not (np.isfinite(value) and value > 0):
                raise UserError(f"requirement {r.label!r}: the start gains give {value:g} {r.unit}: a bound relative "
                                "to them needs a finite, positive value; give an absolute bound or other --start-gains")
            r = r.model_copy(update={"bound": r.bound * value, "relative": False, "name": r.label})
        out.append(r)
    return out


def metric_value(requirement, batch, index=slice(None)):
    """The exact value of ``requirement``'s metric on runs ``index`` of a `verify.sim.simulate.BatchResult`.

    Examples
    --------
    >>> from verify.sim.scenario import load_scenario
    >>> from verify.sim.simulate import simulate_batch
    >>> s = load_scenario("tuning/scenarios/tune/circle_noslip.toml").with_(duration=2.0)
    >>> b = simulate_batch([s])
    >>> float(metric_value(Requirement("peak_wheel_speed", 2.5), b)[0]) <= 2.5
    True
    """
    from verify.sim import metrics as m

    t = batch.t
    r = batch.wheel_radius[index][:, None]
    if requirement.metric in ("peak_wheel_speed", "chattering"):
        ul, ur = r * batch.wl[index], r * batch.wr[index]
        if requirement.metric == "chattering":
            return m.wheel_chattering(t, ul, ur)
        return np.max(np.maximum(np.abs(ul), np.abs(ur)), axis=-1)
    if requirement.metric == "peak_command":
        return np.max(batch.peak_command[index], axis=-1)
    if requirement.metric == "time_saturated":
        return m.flagged_time(t, batch.saturated[index])
    if requirement.metric == "singular_time":
        return m.flagged_time(t, batch.singular[index])
    if requirement.metric == "domain_use":
        return m.domain_use(batch, index)
    if requirement.metric == "oscillation":
        return m.oscillation(t, m.off_path_error(batch)[index])
    e = np.hypot(batch.xd[index] - batch.x[index], batch.yd[index] - batch.y[index])
    if requirement.metric == "settle_time":
        return m.settling_time(t, e, requirement.band)
    if requirement.metric == "error_at":
        return m.value_at(t, e, requirement.at)
    if requirement.metric == "steady_peak":
        return m.steady_peak(t, e)
    return m.steady_rms(t, e)


def with_estimator(scenario, params):
    """``scenario`` with the online estimator parameters ``params`` (a dict of
    `derivations.estimator_numeric.EstimatorParams` fields) replaced; unchanged unless it runs online.

    Examples
    --------
    >>> from verify.sim.scenario import load_scenario
    >>> s = load_scenario("verify/sim/scenarios/online_circle_sigma5deg.toml")
    >>> with_estimator(s, {"lambda_sigma": 0.99}).estimate.online.lambda_sigma
    0.99
    """
    if not params or scenario.estimate.mode != "online":
        return scenario
    return scenario.with_(estimate={"online": scenario.estimate.online.model_copy(update=params)})


def evaluate(requirements, scenarios, gains, progress=None, estimator=None):
    """Exact requirement values for each gain set.

    Parameters
    ----------
    requirements : list of Requirement
    scenarios : list of Scenario
        The tuning set (each requirement's scenario is looked up by name; a global requirement
        takes the worst value over all of them).
    gains : array_like, shape (N, 7) or (7,)
    estimator : sequence of N dicts, optional
        Online estimator parameters tuned with each gain set (`with_estimator`); the online
        scenarios run with them.

    Returns
    -------
    ndarray, shape (N, len(requirements))
        Raw values (units of `METRICS`); nan and diverged runs count as inf.
    """
    from verify.sim.simulate import simulate

    g = np.atleast_2d(np.asarray(gains, dtype=float))
    n, s_count = len(g), len(scenarios)
    if estimator is not None and len(estimator) != n:
        raise ValueError(f"evaluate: {len(estimator)} estimator parameter sets for {n} gain sets")
    runs = [sc if estimator is None else with_estimator(sc, estimator[i]) for sc in scenarios for i in range(n)]
    with np.errstate(all="ignore"):
        results = simulate(runs, gains=np.tile(g, (s_count, 1)), progress=progress)
    # Group the batch rows of each scenario: scenario j's n gain sets are consecutive in `runs`.
    rows = {}
    for j, sc in enumerate(scenarios):
        batch, first = results[j * n]
        rows[sc.name] = (batch, np.arange(first, first + n))
    out = np.empty((n, len(requirements)))
    with np.errstate(all="ignore"):
        for i, req in enumerate(requirements):
            names = [req.scenario] if req.scenario is not None else list(rows)
            vals = np.stack([metric_value(req, rows[name][0], rows[name][1]) for name in names])
            out[:, i] = np.max(np.where(np.isfinite(vals), vals, np.inf), axis=0)
    return out


def normalised(requirements, values):
    """values / bound, shape as ``values``."""
    return np.asarray(values, dtype=float) / np.array([r.bound for r in requirements])


def score(requirements, values):
    """The systune-like score of each row: max normalised soft value if every hard one is met
    (<= 1), else 1e3 times (1 + the largest hard value); lower is better, inf when not finite."""
    return score_normalised(requirements, normalised(requirements, values))


def score_normalised(requirements, v):
    """`score` of already normalised values (value / bound)."""
    v = np.atleast_2d(v)
    hard = np.array([r.kind == "hard" for r in requirements])
    soft_max = np.max(v[:, ~hard], axis=1) if (~hard).any() else np.zeros(len(v))
    hard_max = np.max(v[:, hard], axis=1) if hard.any() else np.zeros(len(v))
    s = np.where(hard_max <= 1.0, soft_max, 1e3 * (1.0 + hard_max))
    return np.where(np.isfinite(s), s, np.inf)


def dominated_by(values, candidates):
    """Rows of ``candidates`` that are no worse than ``values`` on every requirement and better on one."""
    c = np.atleast_2d(candidates)
    v = np.asarray(values, dtype=float)
    return np.all(c <= v, axis=1) & np.any(c < v, axis=1)
