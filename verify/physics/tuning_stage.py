"""Physics-in-the-loop tuning: CMA-ES over the seven gains on the MuJoCo plant, beside a random search.

``python tuning/optimize.py --physics FILES... [--quick] [--budget N] [--scheduler ADDRESS] [--resume]
[--out GAINS.json]`` (every option: ``--physics --help``). Each candidate gain set runs every tuning
scenario on the physics plant (`verify.physics.run`: the generated C in the loop): the physics
scenario files and `verify.physics.variants` of them. Its requirement values are those of the
kinematic stage (`tuning.requirements`: the same TOML, hard or soft, value / bound, the metrics of
`verify.sim.metrics` on the physics `BatchResult`), a requirement without a scenario taking the worst
over the set and one naming a base file the worst over it and its variants; relative bounds are
factors on the start gains' values here. The score is `tuning.requirements.score`.

* CMA-ES (`cma`) searches z = (log xi1, log xi2, log k1, log k2, alpha, beta, log c) inside the
  tuner's box (`tuning.problem.bounds`), from the start gains (``--gains``, default the shipped
  tuning/gains.json, the kinematic stage's result), initial spread `SIGMA0` x `SPREAD`.
* ``--estimator NAMES`` adds slope-estimator settings to z (`verify.physics.estimator_search`, log values, set
  in each run's ``[estimate.slope]``); ``--fixed-gains`` holds the gains at the start's.
* The baseline: a random search with the same budget and seed, log-normal around the start with
  the same spread (clipped to the box).
* After the search the start, CMA's best and the random search's best run a held-out set of
  variants; every requirement's worst normalised value there is reported.

Runs are Dask tasks (one scenario, one gain set each) on a `LocalCluster` (`verify.campaign.runner.connect`)
or ``--scheduler``; every finished run goes to a journal beside ``--out`` (JSON, written atomically),
and ``--resume`` reuses it: the seeded searches ask for the same candidates again and find them there.
``--out`` (a gains file, start file's law and estimator) and a record (``*_record.json``,
`verify.physics.tuning_report`) are written last.
"""
import argparse
import math
import sys
import time
import tomllib
from pathlib import Path

import numpy as np

from common import cli
from common.errors import UserError
from common.files import write_atomic
from common.validate import option
from derivations.gains import GAIN_NAMES, Gains, GainsFile, load_gains
from tuning import requirements as R
from tuning.gains_file import SHIPPED_GAINS, dumps
from tuning.objective import gains_from_z, z_from_gains
from tuning.problem import bounds
from tuning.settings import ROOT, TuningSettings
from verify.sim.scenario import dump_scenario, load_scenario, parse_scenario

from .closed_loop import _check as check_controller
from .estimator_search import ESTIMATOR_RANGE, ESTIMATOR_SETTINGS, parse_settings, settings_table, start_settings
from .tuning_journal import Journal, run_key
from .tuning_report import make_record, report
from .variants import HELDOUT, TUNING, sample_variants

PROFILES = {"full": {"population": 8, "budget": 80, "duration": None, "variants": 2, "heldout": 3},
            "quick": {"population": 6, "budget": 12, "duration": 10.0, "variants": 1, "heldout": 1}}
"""Defaults of the options that ``--quick`` changes (duration None: the files' own)."""
SIGMA0 = 0.5
SPREAD = np.array([1.0, 1.0, 0.5, 0.5, 0.3, 0.15, 0.3])
"""Initial spread of each z entry (times `SIGMA0`): a factor e^0.5 on xi1, xi2; e^0.25 on k1, k2; 0.15 on
alpha, 0.075 on beta, e^0.15 on c (the domain radius 1/c moves least)."""
FAILED = 1e9
"""Score CMA-ES is told for a candidate whose score is not finite (a diverged run)."""


def parser():
    p = argparse.ArgumentParser(prog="python tuning/optimize.py --physics", description=cli.description(__doc__))
    full, quick = PROFILES["full"], PROFILES["quick"]
    count = option(integer=True, low=1)
    p.add_argument("files", nargs="+", metavar="FILE.toml", help='physics scenario files (plant = "physics")')
    p.add_argument("--quick", action="store_true",
                   help=f"a short stage: population {quick['population']}, budget {quick['budget']}, "
                        f"{quick['duration']:g} s runs, {quick['variants']} tuning and {quick['heldout']} held-out "
                        "variant per file")
    p.add_argument("--budget", type=count, help=f"candidates per method, whole generations (default "
                                                f"{full['budget']}; quick {quick['budget']})")
    p.add_argument("--population", type=count, help=f"CMA-ES population, also the random search's batch (default "
                                                    f"{full['population']}; quick {quick['population']})")
    p.add_argument("--duration", type=option(low=0, low_open=True),
                   help="run length (s) of every scenario (default the files'; quick 10)")
    p.add_argument("--variants", type=option(integer=True, low=0),
                   help=f"robot variants per file in the tuning set, beside the file (default {full['variants']})")
    p.add_argument("--heldout", type=option(integer=True, low=0),
                   help=f"held-out variants per file, reported after the search (default {full['heldout']})")
    p.add_argument("--gains", metavar="JSON", help="start gains: a gains file (default tuning/gains.json)")
    p.add_argument("--estimator", type=parse_settings, default=(), metavar="NAMES",
                   help="comma-separated slope-estimator settings searched beside the gains (estimate.mode = "
                        f'"imu" files; [estimate.slope]): any of {", ".join(ESTIMATOR_SETTINGS)}')
    p.add_argument("--fixed-gains", action="store_true", help="search only the --estimator settings")
    p.add_argument("--requirements", metavar="TOML",
                   help="requirements file (default: tuning/requirements/any_robot.toml unless default.toml fits)")
    p.add_argument("--seed", type=option(integer=True, low=0), default=0, help="seed of both searches and the variants")
    p.add_argument("--scheduler", metavar="ADDRESS", help="a running Dask scheduler (tcp://HOST:PORT)")
    p.add_argument("--workers", type=count, default=2, help="local cluster worker processes (default 2)")
    p.add_argument("--local", action="store_true", help="no Dask: run in this process")
    p.add_argument("--resume", action="store_true", help="reuse the journal beside --out")
    p.add_argument("--out", help="gains file written (default build/gains_physics.json; quick "
                                 "build/gains_physics_quick.json)")
    return p


# ------------------------------------------------------------------------------ on a worker
def run_values(text, gains, requirements):
    """Raw values of every requirement on one scenario (TOML text) run with ``gains``; inf where not finite."""
    from verify import physics

    scenario = parse_scenario(tomllib.loads(text)).with_(controller={"gains": Gains(*gains)})
    try:
        with np.errstate(all="ignore"):
            batch = physics.run(scenario)
            values = [float(R.metric_value(r, batch)[0]) for r in requirements]
    except (RuntimeError, ValueError, FloatingPointError):
        return [math.inf] * len(requirements)  # a run the C refused or the integration lost: failed
    return [v if math.isfinite(v) else math.inf for v in values]


# ------------------------------------------------------------------------------ on the client
class Evaluator:
    """Requirement values of gain sets on a set of runs ((base name, scenario) pairs), via the journal.

    ``connect``: a callable giving a Dask (client, cluster), called when the first run is missing from the
    journal (a resumed stage with every run there starts no cluster); None runs in this process.
    """

    def __init__(self, requirements, journal, connect=None, settings=()):
        self.requirements, self.journal, self._connect, self.settings = requirements, journal, connect, settings
        self.client = self.cluster = None
        self.labels = "|".join(r.label for r in requirements)
        self.runs_done = 0

    def close(self):
        for part in (self.client, self.cluster):
            if part is not None:
                part.close()

    def __call__(self, candidates, runs):
        """Raw values (candidates, requirements); a candidate is the 7 gains, then the ``settings`` values."""
        cands = [tuple(float(x) for x in c) for c in candidates]
        rows = [c[:len(GAIN_NAMES)] for c in cands]
        n = len(GAIN_NAMES)
        text = lambda c, s: dump_scenario(s.with_(estimate={"slope": dict(zip(self.settings, c[n:]))})
                                          if self.settings else s)
        texts = {(i, j): text(c, s) for i, c in enumerate(cands) for j, (_, s) in enumerate(runs)}
        keys = {(i, j): run_key(t, rows[i], self.labels) for (i, j), t in texts.items()}
        todo = {ij: k for ij, k in keys.items() if k not in self.journal.runs}
        unique = {k: ij for ij, k in todo.items()}  # a candidate asked twice runs once
        if unique and self._connect is not None and self.client is None:
            self.client, self.cluster = self._connect()
        if self.client is None:
            for k, (i, j) in unique.items():
                self._finish(k, run_values(texts[i, j], rows[i], self.requirements))
        elif unique:
            from dask.distributed import as_completed

            futures = {self.client.submit(run_values, texts[i, j], rows[i], self.requirements, key=f"physics-{k}",
                                          pure=False): k for k, (i, j) in unique.items()}
            for future in as_completed(futures):
                self._finish(futures[future], future.result())
        self.journal.save()
        out = np.full((len(rows), len(self.requirements)), -math.inf)
        for (i, j), k in keys.items():
            for r, (req, v) in enumerate(zip(self.requirements, self.journal.runs[k])):
                if req.scenario is None or req.scenario == runs[j][0]:
                    out[i, r] = max(out[i, r], v)
        return out

    def score(self, values):
        """`tuning.requirements.score` of rows of raw values."""
        return R.score(self.requirements, values)

    def _finish(self, key, values):
        self.journal.runs[key] = values
        self.runs_done += 1
        self.journal.save(force=False)


def load_runs(paths, duration):
    """(base name, scenario) of each physics scenario file, cut to ``duration`` s when given.

    Examples
    --------
    >>> [(n, s.duration) for n, s in load_runs(["verify/physics/scenarios/contour_10deg_online.toml"], 5.0)]
    [('contour_10deg_online', 5.0)]
    >>> load_runs(["tuning/scenarios/tune/circle_noslip.toml"], None)
    Traceback (most recent call last):
    ...
    common.errors.UserError: tuning/scenarios/tune/circle_noslip.toml: plant = 'kinematic': the physics stage \
tunes on physics scenario files (plant = "physics")
    """
    out = []
    for path in paths:
        s = load_scenario(path)
        if s.plant != "physics":
            raise UserError(f"{path}: plant = {s.plant!r}: the physics stage tunes on physics scenario files "
                            '(plant = "physics")')
        try:
            check_controller(s)  # what the generated C runs: refused here, not in a worker
        except UserError as err:
            raise UserError(f"{path}: {err}") from None
        out.append((s.name, s if duration is None else s.with_(duration=float(duration))))
    names = [n for n, _ in out]
    if len(set(names)) < len(names):
        raise UserError(f"two files share the scenario name {next(n for n in names if names.count(n) > 1)!r}")
    return out


def resolve_bounds(requirements, start_values):
    """Relative bounds made absolute with the start gains' values (as `tuning.requirements.resolve_relative`).

    Examples
    --------
    >>> from tuning.requirements import Requirement
    >>> r, = resolve_bounds([Requirement("chattering", 2.0, relative=True)], [0.5])
    >>> r.bound, r.relative, r.label
    (1.0, False, 'chattering all (<= 2 x start)')
    """
    out = []
    for r, value in zip(requirements, start_values):
        if r.relative:
            if not (math.isfinite(value) and value > 0):
                raise UserError(f"requirement {r.label!r}: the start gains give {value:g} {r.unit} on the physics "
                                "plant: a bound relative to them needs a finite, positive value")
            r = r.model_copy(update={"bound": r.bound * float(value), "relative": False, "name": r.label})
        out.append(r)
    return out


def candidate(z):
    """The gains of z's first 7 entries (`tuning.objective.gains_from_z`), then exp of the settings' log values."""
    n = len(GAIN_NAMES)
    return np.r_[gains_from_z(z[:n]), np.exp(z[n:])]


def search(method, evaluate, runs, z0, box, population, generations, seed, log, spread=SPREAD, fixed=()):
    """Candidates of one method: a list of (candidate, raw values) in the order asked, generation by generation.
    The candidates start with the values ``fixed`` (the gains, with ``--fixed-gains``); the search runs on the
    z entries after them."""
    held = np.asarray(fixed, dtype=float)
    n = len(held)
    z0, lower, upper, spread = z0[n:], box[0][n:], box[1][n:], spread[n:]
    if method == "cma":
        import cma

        es = cma.CMAEvolutionStrategy(z0, SIGMA0, {"bounds": [lower.tolist(), upper.tolist()],
                                                   "CMA_stds": spread.tolist(), "popsize": population,
                                                   "seed": seed + 1,  # cma takes seed 0 as "from the clock"
                                                   "verbose": -9})
    else:
        rng = np.random.default_rng(seed)
    out, best, start = [], math.inf, time.monotonic()
    for gen in range(generations):
        if method == "cma":
            zs = np.array(es.ask())
        else:
            zs = np.clip(z0 + SIGMA0 * spread * rng.standard_normal((population, len(z0))), lower, upper)
        gains = np.array([np.r_[held, np.exp(z)] if n else candidate(z) for z in zs])  # held: the gains
        values = evaluate(gains, runs)
        scores = evaluate.score(values)
        if method == "cma":
            es.tell(list(zs), [float(s) if math.isfinite(s) else FAILED for s in scores])
        out += list(zip(gains, values))
        best = min(best, float(np.min(scores)))
        log(f"[physics tuning] {method} generation {gen + 1}/{generations}: best score {best:.4g} "
            f"(this generation {np.min(scores):.4g}), {evaluate.runs_done} runs so far, "
            f"{time.monotonic() - start:.0f} s")
    return out


def _start(path):
    """(GainsFile of the start gains, its path)."""
    path = Path(path) if path else SHIPPED_GAINS
    return load_gains(path), path


def _paths(out, quick):
    out = Path(out) if out else ROOT / "build" / ("gains_physics_quick.json" if quick else "gains_physics.json")
    return out, out.with_name(out.stem + "_journal.json"), out.with_name(out.stem + "_record.json")


def run_stage(args, log=None):
    """Run the stage for parsed options; returns the record (dict) also written beside ``--out``."""
    log = log or (lambda line: print(line, file=sys.stderr, flush=True))
    prof = PROFILES["quick" if args.quick else "full"]
    pick = lambda name: prof[name] if getattr(args, name) is None else getattr(args, name)
    population, budget, duration = pick("population"), pick("budget"), pick("duration")
    if args.scheduler and args.local:
        raise UserError("--scheduler: the scheduler's workers run the stage; drop --local")
    if budget < population:
        population = budget
    generations = budget // population
    start_file, start_path = _start(args.gains)
    base = load_runs(args.files, duration)
    tuning = base + [(n, s) for n, s, _ in sample_variants([s for _, s in base], pick("variants"), args.seed, TUNING)]
    heldout = [(n, s) for n, s, _ in sample_variants([s for _, s in base], pick("heldout"), args.seed, HELDOUT)]
    requirements, req_file = R.requirements_for(args.requirements, [n for n, _ in base])
    out, journal_path, record_path = _paths(args.out, args.quick)
    journal = Journal(journal_path, args.resume)
    lower, upper = bounds(TuningSettings())
    g0 = np.array(start_file.gains.as_tuple())
    z0 = np.clip(z_from_gains(g0), lower + 1e-6, upper - 1e-6)  # the shipped gains sit on three bounds
    s0 = start_settings(base, args.estimator)
    if args.fixed_gains and not args.estimator:
        raise UserError("--fixed-gains: name the settings to search with --estimator")
    lower, upper = (np.r_[lower, np.log(s0 / ESTIMATOR_RANGE)], np.r_[upper, np.log(s0 * ESTIMATOR_RANGE)])
    c0, z0, spread = np.r_[g0, s0], np.r_[z0, np.log(s0)], np.r_[SPREAD, np.ones(len(s0))]
    clock = time.monotonic()
    connect = None
    if not args.local:
        import importlib.util

        from verify.campaign import runner

        if importlib.util.find_spec("distributed") is None:
            raise UserError("the physics stage runs on Dask: pip install -e '.[campaign]', or run with --local")
        connect = lambda: runner.connect(args.scheduler, args.workers)
    evaluate = Evaluator(requirements, journal, connect, args.estimator)
    try:
        log(f"[physics tuning] {len(tuning)} tuning runs, {len(heldout)} held-out, {budget} candidates per method "
            f"({generations} x {population}); {journal.reused} runs in {journal_path}")
        start_values = evaluate([c0], tuning)[0]
        requirements = resolve_bounds(requirements, start_values)
        evaluate.requirements = requirements  # same metrics, absolute bounds: the journal keys are unchanged
        start_score = float(evaluate.score(start_values[None])[0])
        log(f"[physics tuning] start gains: score {start_score:.4g}")
        fixed = g0 if args.fixed_gains else ()
        found = {m: search(m, evaluate, tuning, z0, (lower, upper), population, generations, args.seed, log, spread,
                           fixed) for m in ("cma", "random")}
        best = {"start": (c0, start_values)}
        for m, cands in found.items():
            scores = evaluate.score(np.array([v for _, v in cands]))
            best[m] = cands[int(np.argmin(scores))]
        held = evaluate(np.array([g for g, _ in best.values()]), heldout) if heldout else None
    finally:
        evaluate.close()
    record = make_record(requirements, req_file, best, found, held, start_path, args, start_score,
                         (lower[:len(GAIN_NAMES)], upper[:len(GAIN_NAMES)]),
                         dict(population=population, generations=generations, budget=population * generations,
                              duration=duration, tuning=[s.name for _, s in tuning],
                              heldout=[s.name for _, s in heldout], runs=evaluate.runs_done,
                              reused_runs=journal.reused, seconds=time.monotonic() - clock))
    chosen = "cma" if record["cma"]["score"] < start_score else "start"
    record["written"] = chosen
    gains_file = GainsFile.model_validate({**start_file.as_json(), "tuned_for": None,
                                           "tuning_record": record_path.name,
                                           "gains": dict(zip(GAIN_NAMES, map(float, best[chosen][0])))})
    files = [(record_path, dumps(record)), (out, dumps(gains_file.as_json()))]
    if args.estimator:  # the settings, as the scenario table that carries them to the physics runs and codegen
        settings = best[chosen][0][len(GAIN_NAMES):]
        files.append((out.with_name(out.stem + "_estimate.toml"), settings_table(args.estimator, settings)))
    for path, text in files:
        try:
            write_atomic(path, text)
        except OSError as err:
            raise UserError(f"{path}: cannot write: {err.strerror or err}") from None
    print(report(record))
    log(f"wrote {', '.join(str(p) for p, _ in files[1:])} ({chosen}) and {record_path}")
    return record


def main(argv=None):
    """``python tuning/optimize.py --physics ...`` (``argv`` without the ``--physics`` flag itself)."""
    from verify.physics.model import require_mujoco

    args = cli.parse_args(parser(), argv)
    for path in args.files:
        if not Path(path).is_file():
            raise UserError(f"{path}: no such scenario file")
    require_mujoco()
    try:
        import cma  # noqa: F401
    except ImportError:
        raise UserError("the physics stage needs cma: pip install -e '.[physics]'") from None
    run_stage(args)
    return 0
