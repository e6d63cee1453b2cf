"""The tuning problem a run solves: its scenario sets, the decision box, the starting point and the
CasADi objective.

The project's scenario sets are tuning/scenarios/{tune,heldout,targets} (`default_scenario_files`);
with your own ``--scenarios`` the held-out runs and targets are the ones you name, never the
project's. Decision vector z (`tuning.decisions`): log xi1, log xi2, log k1, log k2, alpha in
[1 + eps, alpha_max], beta in [eps, 1 - eps] (the paper's alpha > 1, 0 < beta < 1), log c, then
log(1 - lambda) of each online-estimator forgetting factor tuned with the gains. `load_problem`
checks and loads all of it before anything runs; `TuningProblem.with_law` gives every scenario the
law being tuned, and `TuningProblem.objective` builds the weighted CasADi objective
(`tuning.objective.build_objective`).
"""
import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from common.errors import UserError
from derivations.control_law import check_variant
from derivations.estimator_numeric import DEFAULT_ESTIMATOR, EstimatorParams
from derivations.gains import DEFAULT_GAINS, Gains
from derivations.reaching_law import check_reaching
from tuning.gains_file import start_estimator, start_gains
from tuning.objective import (
    ESTIMATOR_TUNABLE,
    Weights,
    build_objective,
    load_weights,
    scenario_data,
    z_from_estimator,
    z_from_gains,
)
from tuning.settings import ROOT
from tuning.smoothing import Smoothing
from verify.sim.scenario import load_scenario

SCENARIO_DIR = ROOT / "tuning" / "scenarios"
EXPONENT_EPS = 1e-3
"""Margin of alpha >= 1 + eps and eps <= beta <= 1 - eps."""
SETS = ("tune", "heldout", "targets")
SMOOTHING = Smoothing()
"""The smoothing of the tuning copy of the loop (recorded in gains.json's settings)."""


def default_scenario_files():
    """The project's scenario files: {"tune", "heldout", "targets"} -> sorted paths.

    Examples
    --------
    >>> files = default_scenario_files()
    >>> sorted(files), all(p.suffix == ".toml" for p in files["tune"])
    (['heldout', 'targets', 'tune'], True)
    """
    return {name: sorted((SCENARIO_DIR / name).glob("*.toml")) for name in SETS}


def scenario_files(settings):
    """(tuning, held-out, target) files of a run: ``--scenarios`` or the project's set; the
    project's held-out runs and targets only without ``--scenarios`` (they are tuned for its
    2.5 m/s, 100 Hz vehicle), unless named.

    Examples
    --------
    >>> from tuning.settings import TuningSettings
    >>> scenario_files(TuningSettings(scenarios=("mine.toml",)))
    (('mine.toml',), [], [])
    """
    sets = default_scenario_files()
    own = bool(settings.scenarios)
    tune = settings.scenarios if own else sets["tune"]
    heldout = ([] if own else sets["heldout"]) if settings.heldout is None else settings.heldout
    targets = ([] if own else sets["targets"]) if settings.targets is None else settings.targets
    return tune, heldout, targets


def load_set(paths, horizon=None):
    """Load scenario files (all validated before anything runs); optionally truncate them."""
    scenarios = []
    for path in paths:
        if not Path(path).is_file():
            raise UserError(f"{path}: no such scenario file")
        s = load_scenario(path)
        if horizon is not None:
            s = s.with_(duration=min(s.duration, horizon))
        scenarios.append(s)
    names = [s.name for s in scenarios]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise UserError(f"scenario names must be unique; repeated: {', '.join(dup)}")
    return scenarios


def bounds(settings):
    """(lower, upper) of the gains' part of the decision vector; `UserError` when the box is empty.

    Examples
    --------
    >>> from tuning.settings import TuningSettings
    >>> lower, upper = bounds(TuningSettings())
    >>> round(float(np.exp(lower[0])), 12), float(upper[4]), float(upper[5])
    (0.001, 4.0, 0.999)
    """
    eps = EXPONENT_EPS
    checks = [("--gain-min/--gain-max", settings.gain_min, settings.gain_max),
              ("--c-min/--c-max", settings.c_min, settings.c_max)]
    for name, lo, hi in checks:
        if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
            raise UserError(f"infeasible bounds {name}: need 0 < min < max, got {lo:g}, {hi:g}")
    if not (math.isfinite(settings.alpha_max) and settings.alpha_max > 1 + eps):
        raise UserError(f"infeasible bounds --alpha-max {settings.alpha_max:g}: alpha > 1 needs --alpha-max > "
                        f"{1 + eps:g}")
    if not (math.isfinite(settings.den_min) and 0 < settings.den_min < 1):
        raise UserError(f"--den-min {settings.den_min:g}: expected a number in (0, 1)")
    lg, hg, lc, hc = (math.log(v) for v in (settings.gain_min, settings.gain_max, settings.c_min, settings.c_max))
    lower = np.array([lg, lg, lg, lg, 1 + eps, eps, lc])
    upper = np.array([hg, hg, hg, hg, settings.alpha_max, 1 - eps, hc])
    return lower, upper


def estimator_bounds(settings, names=ESTIMATOR_TUNABLE):
    """(lower, upper) of the decision tail z = log(1 - lambda) of the tuned estimator parameters."""
    boxes = {"lambda_sigma": ("--lambda-sigma", settings.lambda_sigma), "lambda_p": ("--lambda-p", settings.lambda_p)}
    lower, upper = [], []
    for name in names:
        flag, (lo, hi) = boxes[name]
        if not 0 < lo < hi < 1:
            raise UserError(f"infeasible bounds {flag}: need 0 < min < max < 1, got {lo:g}, {hi:g}")
        lower.append(math.log1p(-hi))  # z falls as lambda rises
        upper.append(math.log1p(-lo))
    return np.array(lower), np.array(upper)


def start_points(first, count, seed, lower, upper):
    """``first`` (clipped into the box) and ``count - 1`` seeded random points in a moderate box."""
    rng = np.random.default_rng(seed)
    z0 = np.clip(z_from_gains(first), lower, upper)
    points = [z0]
    # Random points: gains log-uniform in [0.3, 20], c in [0.5, 5], alpha in [1.1, 2.5], beta in [0.2, 0.8].
    lo = np.array([math.log(0.3)] * 4 + [1.1, 0.2, math.log(0.5)])
    hi = np.array([math.log(20.0)] * 4 + [2.5, 0.8, math.log(5.0)])
    for _ in range(count - 1):
        points.append(np.clip(lo + rng.random(7) * (hi - lo), lower, upper))
    return points


def weights(settings):
    """The weighted objective's weights: ``--weights`` (or the defaults), then each ``--w-*`` given."""
    w = load_weights(settings.weights) if settings.weights else Weights()
    over = {k: getattr(settings, f"w_{k}") for k in w.as_dict() if getattr(settings, f"w_{k}") is not None}
    return Weights.from_mapping({**w.as_dict(), **over}, where="--w-*") if over else w


def check_settings(settings):
    """Refuse settings no run can use, before any file is read (``settings`` resolved)."""
    check_variant(settings.variant)
    if settings.reaching == "all":
        if settings.objective != "requirements":
            raise UserError("--reaching all compares the reaching laws on requirements; drop --objective weights")
    else:
        check_reaching(settings.reaching)
    bounds(settings)
    estimator_bounds(settings)  # bad --lambda-* bounds fail before anything runs
    if settings.starts < 1 or settings.max_iter < 1 or settings.substeps < 1 or settings.threads < 1:
        raise UserError("--starts, --max-iter, --substeps and --threads must be >= 1")
    if settings.horizon is not None and not settings.horizon > 0:
        raise UserError(f"--horizon {settings.horizon:g}: must be > 0")
    if settings.population < 1 or settings.polish < 0 or settings.audit < 0:
        raise UserError("--population must be >= 1, --polish and --audit >= 0")


@dataclass(frozen=True)
class TuningProblem:
    """What a run tunes: resolved settings, the scenario sets (full length), the starting point,
    the online estimator's tuned parameters and the box.

    ``tune_full``, ``heldout``, ``targets``: the loaded sets (their files in ``files``);
    ``first``: the starting gains; ``est_base``: the estimator parameters the untuned ones keep,
    ``est_start``: where the tuned ones ``est_names`` start; ``lower``, ``upper``: the gains' box.
    """

    settings: object
    files: tuple
    tune_full: list
    heldout: list
    targets: list
    first: Gains
    est_base: EstimatorParams
    est_start: EstimatorParams
    est_names: tuple
    weights: Weights
    lower: np.ndarray
    upper: np.ndarray

    @property
    def est_before(self):
        """The tuned estimator parameters at the start ({name: value}), or None without any."""
        return {n: getattr(self.est_start, n) for n in self.est_names} or None

    @property
    def tune(self):
        """The tuning set as the tuner's model runs it: truncated to ``--horizon`` when given."""
        horizon = self.settings.horizon
        return [s.with_(duration=min(s.duration, horizon)) for s in self.tune_full] if horizon else self.tune_full

    def with_law(self, reaching):
        """The problem with ``settings.reaching = reaching`` and the tuned law in every scenario
        (everything else, rate, slip, limits, stays the file's)."""
        law = {"variant": self.settings.variant, "reaching": reaching}
        return replace(self, settings=replace(self.settings, reaching=reaching),
                       **{name: [s.with_(controller=law) for s in getattr(self, name)]
                          for name in ("tune_full", "heldout", "targets")})

    def full_box(self):
        """(lower, upper) of the whole decision vector: the gains' box and the tuned estimator tail."""
        lo_e, hi_e = estimator_bounds(self.settings, self.est_names)
        return np.r_[self.lower, lo_e], np.r_[self.upper, hi_e]

    def start_z(self):
        """The decision vector of the starting point (gains and tuned estimator parameters)."""
        return np.r_[z_from_gains(self.first.as_tuple()), z_from_estimator(self.est_start.as_dict(), self.est_names)]

    def objective(self):
        """The weighted CasADi objective of the (truncated) tuning set and its starting points:
        (objective, starts), the first start being ``first``, the others seeded random points."""
        s = self.settings
        datas = [scenario_data(x, s.substeps) for x in self.tune]
        objective = build_objective(datas, self.weights, s.variant, s.reaching, s.substeps, SMOOTHING, s.threads > 1,
                                    not s.no_jit, self.est_names)
        z_est = z_from_estimator(self.est_start.as_dict(), self.est_names)  # empty if not tuned
        starts = [np.r_[z, z_est] for z in start_points(self.first.as_tuple(), s.starts, s.seed, self.lower,
                                                         self.upper)]
        return objective, starts


def load_problem(settings):
    """Weights, starting point and scenario sets of ``settings`` (resolved, checked), all validated."""
    lower, upper = bounds(settings)
    w = weights(settings)
    first = start_gains(settings.start_gains) if settings.start_gains else DEFAULT_GAINS
    files = scenario_files(settings)
    tune_full, heldout, targets = (load_set(paths) for paths in files)
    for s in tune_full:
        if s.controller.variant == "kanayama":
            raise UserError(f"{s.name}: controller.variant = kanayama has no gains to tune")
    # The online estimator: its forgetting factors are tuned with the gains when a tuning scenario runs it.
    online = [s for s in tune_full if s.estimate.mode == "online"]
    est_base = online[0].estimate.online if online else DEFAULT_ESTIMATOR
    est_start = start_estimator(settings.start_gains, est_base)
    tuned = online and not settings.fixed_estimator and settings.objective == "requirements"
    return TuningProblem(settings, files, tune_full, heldout, targets, first, est_base, est_start,
                         ESTIMATOR_TUNABLE if tuned else (), w, lower, upper)
