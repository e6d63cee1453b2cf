"""Tune xi1, xi2, k1, k2, alpha, beta, c over slip scenarios with CasADi + IPOPT; write gains.json.

``python tuning/optimize.py [--quick] [--quiet] [--variant exact] [--scenarios PATHS...]
[--out tuning/gains.json]``

The closed loop of every scenario (`tuning.closed_loop`) is one CasADi graph, so IPOPT gets
exact first and second derivatives. Decision variables: log xi1, log xi2, log k1, log k2, log c
(positivity by construction, bounded), alpha in [1 + eps, alpha_max] and beta in [eps, 1 - eps]
(the paper's alpha > 1, 0 < beta < 1). The wheel-speed limit is modelled as the plant's
saturation (smoothed) plus a smooth penalty on the commanded excess (weight ``excess``);
the singular set 1 + c X_e = 0 is kept away by one smooth constraint per scenario,
softmin_k (1 + c X_e) >= den_min. Multi-start from the default gains and seeded random points.
Every result is re-evaluated on the exact, unsmoothed law by `verify.sim.simulate`, on the tuning
set, a held-out set and three target runs scored against the paper's goals; ``gains.json`` is written atomically
last, so a failed run leaves the previous file untouched. ``--quick`` writes
build/gains_quick.json unless ``--out`` says otherwise.
"""
import argparse
import math
import sys
import time
from pathlib import Path

if __name__ == "__main__" and not __package__:
    # Run as `python tuning/<script>.py`: import the checkout this file sits in (not the tuning/
    # folder itself, nor another tree an editable install may point at).
    sys.path[0] = str(Path(__file__).resolve().parents[1])

# first: a Python without the project's packages stops with one line, before NumPy's traceback
import derivations  # noqa: F401

# isort: split

import casadi as ca
import numpy as np

from common import cli
from common.cli import run
from common.errors import UserError
from common.files import check_writable, write_atomic
from common.schema import parse
from common.validate import option
from derivations.control_law import VARIANTS, check_variant
from derivations.estimator_numeric import DEFAULT_ESTIMATOR, EstimatorParams
from derivations.gains import DEFAULT_GAINS, Gains
from derivations.numeric import law_sha256
from derivations.reaching_law import REACHING_LAWS, check_reaching
from derivations.symbols import GAIN_NAMES
from tuning.closed_loop import Smoothing
from tuning.gains_file import start_estimator, start_gains, tuned_for_record, tuning_files, write_tuning_files
from tuning.objective import (
    ESTIMATOR_TUNABLE,
    Weights,
    build_objective,
    exact_costs,
    gains_from_z,
    load_weights,
    scenario_data,
    total_cost,
    z_from_estimator,
    z_from_gains,
)
from tuning.plots import plot_convergence, plot_tracking
from tuning.requirements import with_estimator
from verify.sim.metrics import batch_metrics
from verify.sim.scenario import load_scenario
from verify.sim.simulate import simulate

ROOT = Path(__file__).resolve().parent.parent
SCENARIO_DIR = ROOT / "tuning" / "scenarios"
DEFAULT_OUT = ROOT / "tuning" / "gains.json"
QUICK_OUT = ROOT / "build" / "gains_quick.json"
WHEEL_LIMIT_HANDLING = ("smooth_penalty: the plant's common-factor saturation is modelled (smoothed) in the "
                        "loop, and the commanded excess over the limit is penalised (weight 'excess')")
SINGULAR_HANDLING = ("constraint: per scenario, a smooth lower bound (soft-min) of 1 + c X_e over the run "
                     ">= den_min; 1/(1 + c X_e) is regularised in the tuning copy only")
EXPONENT_EPS = 1e-3
"""Margin of alpha >= 1 + eps and eps <= beta <= 1 - eps."""
LAMBDA_SIGMA_BOUNDS = (0.8, 0.9995)
"""Default bounds of lambda_sigma: a memory T / (1 - lambda) of 5 to 2000 periods (0.05 to 20 s at 100 Hz)."""
LAMBDA_P_BOUNDS = (0.95, 0.9999)
"""Default bounds of lambda_p: 20 to 10000 periods (the longitudinal slip changes slower; its rows are noisier)."""


def _sets():
    return {name: sorted((SCENARIO_DIR / name).glob("*.toml")) for name in ("tune", "heldout", "targets")}


def parse_args(argv):
    p = argparse.ArgumentParser(prog="python tuning/optimize.py", description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true",
                   help="a short tuning (4 s horizon, 2 starts); writes build/gains_quick.json")
    p.add_argument("--quiet", action="store_true", help="no live progress (the summary is still printed)")
    p.add_argument("--variant", default="exact", help=f"law variant ({', '.join(VARIANTS)})")
    p.add_argument("--reaching", default="tanh", help=f"reaching law ({', '.join(REACHING_LAWS)})")
    p.add_argument("--scenarios", nargs="+", metavar="PATH", help="tuning scenarios (default tuning/scenarios/tune)")
    p.add_argument("--heldout", nargs="*", metavar="PATH",
                   help="held-out scenarios (default: tuning/scenarios/heldout without --scenarios, none with it)")
    p.add_argument("--targets", nargs="*", metavar="PATH",
                   help="target runs scored against the paper's goals (default: tuning/scenarios/targets "
                        "without --scenarios, none with it)")
    p.add_argument("--out", help="gains file (default tuning/gains.json; build/gains_quick.json with --quick)")
    p.add_argument("--figures", help="figure folder (default: figures/ beside --out; with --quick build/figures_quick)")
    p.add_argument("--no-figures", action="store_true", help="do not plot")
    p.add_argument("--weights", metavar="TOML", help="objective weights from a TOML file ([weights] table)")
    for name in ("position", "heading", "effort", "chattering", "excess", "steady"):
        p.add_argument(f"--w-{name}", type=option(low=0), metavar="W", help=f"weight of the {name} term (>= 0)")
    p.add_argument("--starts", type=option(integer=True, low=1), help="multi-start count (default 3; quick 2)")
    p.add_argument("--seed", type=option(integer=True, low=0), default=0, help="seed of the random starting points")
    p.add_argument("--start-gains", metavar="JSON", help="first starting point: a gains.json or {xi1: ..} JSON file")
    p.add_argument("--max-iter", type=option(integer=True, low=1),
                   help="IPOPT iterations per start (default 100; quick 60)")
    p.add_argument("--tol", type=option(low=0, low_open=True), default=1e-6, help="IPOPT tolerance (> 0)")
    p.add_argument("--substeps", type=option(integer=True, low=1), default=1,
                   help="RK4 substeps in the tuning model (default 1; the exact re-evaluation uses the scenario's)")
    positive = option(low=0, low_open=True)
    count = option(integer=True, low=0)
    p.add_argument("--horizon", type=positive, help="truncate tuning runs to this many seconds (quick: 4)")
    p.add_argument("--gain-min", type=positive, default=1e-3, help="lower bound of xi1, xi2, k1, k2")
    p.add_argument("--gain-max", type=positive, default=1e3, help="upper bound of xi1, xi2, k1, k2")
    p.add_argument("--c-min", type=positive, default=1e-3, help="lower bound of c")
    p.add_argument("--c-max", type=positive, default=50.0, help="upper bound of c")
    p.add_argument("--alpha-max", type=option(low=1, low_open=True), default=4.0, help="upper bound of alpha (> 1)")
    lam = option(low=0, high=1, low_open=True, high_open=True)
    p.add_argument("--lambda-sigma", type=lam, nargs=2, metavar=("MIN", "MAX"), default=list(LAMBDA_SIGMA_BOUNDS),
                   help="bounds of the online estimator's sigma forgetting factor, tuned with the gains when a "
                        "tuning scenario runs the estimator (estimate.mode = online); default %(default)s")
    p.add_argument("--lambda-p", type=lam, nargs=2, metavar=("MIN", "MAX"), default=list(LAMBDA_P_BOUNDS),
                   help="bounds of its (p_L, p_R) forgetting factor; default %(default)s")
    p.add_argument("--fixed-estimator", action="store_true",
                   help="do not tune the online estimator: online scenarios keep their estimate.online parameters")
    p.add_argument("--objective", choices=("requirements", "weights"), default="requirements",
                   help="requirements: population + IPOPT minimax on --requirements (default); "
                        "weights: IPOPT on the weighted sum (--weights, --w-*)")
    p.add_argument("--requirements", metavar="TOML", help="requirements file (default tuning/requirements/default.toml)")
    p.add_argument("--population", type=option(integer=True, low=1),
                   help="Latin-hypercube population size (default 2048; quick 256)")
    p.add_argument("--polish", type=count, help="IPOPT polishes of the best population points (default 2; quick 1)")
    p.add_argument("--audit", type=count, help="random gain sets of the dominance audit (default 2000; quick 100; 0: none)")
    p.add_argument("--table", help="full requirement table (default requirements_table.md beside --out)")
    p.add_argument("--pick", type=count, metavar="K",
                   help="write row K of the Pareto front (settle time / chattering / wrong-estimate error) as the gains")
    p.add_argument("--sweep", type=_sweep_option, metavar="METRIC=B1,B2,...",
                   help="epsilon-constraint trade-off: the best settle time (the first settle_time requirement) "
                        "with the first METRIC requirement bounded by each B in turn (hard), e.g. "
                        "peak_command=5,10,20,40; a table, a figure and gains.json's epsilon_front")
    p.add_argument("--no-physical-limit", action="store_true",
                   help="skip the minimum-time intercept that settle times are compared with")
    p.add_argument("--den-min", type=option(low=0, high=1, low_open=True, high_open=True), default=0.1,
                   help="keep 1 + c X_e above this (in (0, 1))")
    p.add_argument("--threads", type=option(integer=True, low=1), default=2,
                   help="threads for the scenario map (1: serial)")
    p.add_argument("--no-jit", action="store_true", help="do not compile the loop to C (slower, no compiler needed)")
    p.add_argument("--max-seconds", type=positive, help="IPOPT wall-time limit per start (s, > 0)")
    return cli.parse_args(p, argv)


def _sweep_option(text):
    """``METRIC=B1,B2,...`` -> (metric, [B1, B2, ...]) with every B a positive finite number."""
    import argparse

    from tuning.requirements import METRICS

    metric, sep, values = text.partition("=")
    if not sep or metric not in METRICS:
        raise argparse.ArgumentTypeError(f"expected METRIC=B1,B2,... with METRIC one of {', '.join(METRICS)}, "
                                         f"got {text!r}")
    try:
        out = [float(v) for v in values.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"bounds must be numbers, got {values!r}") from None
    if not out or not all(math.isfinite(v) and v > 0 for v in out):
        raise argparse.ArgumentTypeError(f"bounds must be positive finite numbers, got {values!r}")
    return metric, out


def bounds(args):
    """(lower, upper) of the decision vector; `UserError` when the box is empty."""
    eps = EXPONENT_EPS
    checks = [("--gain-min/--gain-max", args.gain_min, args.gain_max), ("--c-min/--c-max", args.c_min, args.c_max)]
    for name, lo, hi in checks:
        if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
            raise UserError(f"infeasible bounds {name}: need 0 < min < max, got {lo:g}, {hi:g}")
    if not (math.isfinite(args.alpha_max) and args.alpha_max > 1 + eps):
        raise UserError(f"infeasible bounds --alpha-max {args.alpha_max:g}: alpha > 1 needs --alpha-max > {1 + eps:g}")
    if not (math.isfinite(args.den_min) and 0 < args.den_min < 1):
        raise UserError(f"--den-min {args.den_min:g}: expected a number in (0, 1)")
    lg, hg, lc, hc = (math.log(v) for v in (args.gain_min, args.gain_max, args.c_min, args.c_max))
    lower = np.array([lg, lg, lg, lg, 1 + eps, eps, lc])
    upper = np.array([hg, hg, hg, hg, args.alpha_max, 1 - eps, hc])
    return lower, upper


def estimator_bounds(args, names=ESTIMATOR_TUNABLE):
    """(lower, upper) of the decision tail z = log(1 - lambda) of the tuned estimator parameters."""
    boxes = {"lambda_sigma": ("--lambda-sigma", args.lambda_sigma), "lambda_p": ("--lambda-p", args.lambda_p)}
    lower, upper = [], []
    for name in names:
        flag, (lo, hi) = boxes[name]
        if not 0 < lo < hi < 1:
            raise UserError(f"infeasible bounds {flag}: need 0 < min < max < 1, got {lo:g}, {hi:g}")
        lower.append(math.log1p(-hi))  # z falls as lambda rises
        upper.append(math.log1p(-lo))
    return np.array(lower), np.array(upper)


def estimator_record(names, start, tuned, args, base):
    """The ``estimator`` entry of gains.json: every parameter of the online estimator codegen writes
    as ASMC_TUNED_ESTIMATOR_PARAMS (``base`` with the tuned ``names`` replaced), which were tuned,
    their bounds and start."""
    params = parse(EstimatorParams, {**base.as_dict(), **(tuned or {})}, "tuned estimator parameters")
    bounds = {"lambda_sigma": list(args.lambda_sigma), "lambda_p": list(args.lambda_p)}
    return {"params": params.as_dict(), "tuned": list(names), "start": {n: start[n] for n in names},
            "bounds": {n: bounds[n] for n in names},
            "source": ("tuned with the gains on the online tuning scenarios" if names else
                       "not tuned (no online tuning scenario, or --fixed-estimator): " +
                       ("the first online scenario's estimate.online" if base != DEFAULT_ESTIMATOR
                        else "derivations.estimator_numeric.DEFAULT_ESTIMATOR"))}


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


class _Progress:
    """Live progress lines: start, iteration, cost, constraint violation, elapsed."""

    def __init__(self, quiet, den_min):
        self.quiet, self.den_min = quiet, den_min
        self.t0 = time.perf_counter()
        self.history = []
        self.label = ""

    def __call__(self, f, g):
        viol = float(np.max(np.maximum(self.den_min - g, 0.0), initial=0.0))
        it = len(self.history)
        elapsed = time.perf_counter() - self.t0
        self.history.append((it, f, viol, elapsed))
        if not self.quiet:
            print(f"  {self.label} iter {it:3d}  cost {f:.6e}  singular-set constraint violation {viol:.1e}  "
                  f"elapsed {elapsed:6.1f} s",
                  file=sys.stderr, flush=True)


def _callback(nx, ng, report):

    class IterationCallback(ca.Callback):
        """IPOPT's per-iteration hook (CasADi ``iteration_callback``)."""

        def __init__(self):
            ca.Callback.__init__(self)
            self.construct("progress", {})

        def get_n_in(self):
            return ca.nlpsol_n_out()

        def get_n_out(self):
            return 1

        def get_name_in(self, i):
            return ca.nlpsol_out(i)

        def get_name_out(self, i):
            return "ret"

        def get_sparsity_in(self, i):
            name = ca.nlpsol_out(i)
            if name == "f":
                return ca.Sparsity.scalar()
            if name in ("x", "lam_x"):
                return ca.Sparsity.dense(nx)
            if name in ("g", "lam_g"):
                return ca.Sparsity.dense(ng)
            return ca.Sparsity(0, 0)

        def eval(self, arg):
            report(float(arg[1]), np.array(arg[2], dtype=float).ravel())
            return [0]

    return IterationCallback()


SUCCESS = ("Solve_Succeeded", "Solved_To_Acceptable_Level")
USABLE = SUCCESS + ("Maximum_Iterations_Exceeded",)
"""A start that ran out of iterations still counts if it is feasible and better than where it began."""


def solve(objective, starts, lower, upper, den_min, max_iter, tol, quiet, max_seconds=None):
    """Run IPOPT from every start. Returns a list of dicts (status, z, cost, iterations, history,
    seconds, setup_seconds: building the solver, i.e. its derivatives, once for all starts).

    The objective is scaled by 1 / J(first start), so IPOPT's tolerance is relative.
    """

    j0 = float(objective(starts[0])[0])
    if not math.isfinite(j0) or j0 <= 0:
        raise UserError(f"the objective at the first starting point is {j0}; check the scenarios and start gains")
    z = ca.MX.sym("z", 7)
    J, g, _ = objective(z)
    ng = g.shape[0]
    results = []
    progress = _Progress(quiet, den_min)
    cb = _callback(7, ng, progress)
    opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes", "ipopt.max_iter": max_iter,
            "ipopt.tol": tol, "ipopt.obj_scaling_factor": 1.0 / j0, "ipopt.hessian_approximation": "exact",
            "iteration_callback": cb, "error_on_fail": False}
    if max_seconds is not None:
        opts["ipopt.max_wall_time"] = float(max_seconds)
    t_setup = time.perf_counter()
    solver = ca.nlpsol("tuning", "ipopt", {"x": z, "f": J, "g": g}, opts)
    t_setup = time.perf_counter() - t_setup
    for n, z0 in enumerate(starts):
        progress.label = f"start {n + 1}/{len(starts)}"
        progress.history = []
        t0 = time.perf_counter()
        try:
            sol = solver(x0=z0, lbx=lower, ubx=upper, lbg=den_min, ubg=np.inf)
        except RuntimeError as err:  # an evaluation error IPOPT could not recover from
            results.append({"status": f"error: {str(err).splitlines()[0]}", "z": z0, "cost": math.inf,
                            "iterations": 0, "history": list(progress.history),
                            "seconds": time.perf_counter() - t0, "start": z0, "setup_seconds": t_setup})
            continue
        stats = solver.stats()
        zs = np.array(sol["x"], dtype=float).ravel()
        results.append({"status": stats["return_status"], "z": zs, "cost": float(sol["f"]),
                        "iterations": int(stats["iter_count"]), "history": list(progress.history),
                        "seconds": time.perf_counter() - t0, "start": z0, "setup_seconds": t_setup,
                        "g_min": float(np.min(np.array(sol["g"]))) if ng else math.inf})
    return results


def evaluate(scenarios, gains, weights, estimator=None):
    """Exact (unsmoothed) re-evaluation: cost, components and `verify.sim.metrics` per scenario
    (online scenarios with the estimator parameters ``estimator``, a dict, when given)."""
    return evaluate_many([(scenarios, gains, estimator)], weights)[0]


def evaluate_many(jobs, weights):
    """`evaluate` of several (scenarios, gains, estimator) jobs in one simulation call (runs that
    share rate and duration share one vectorised loop): a list of (metrics, runs), one per job."""
    flat, owner, rows = [], [], []
    for n, (scenarios, gains, estimator) in enumerate(jobs):
        for s in scenarios:
            flat.append(with_estimator(s, estimator))
            owner.append(n)
            rows.append(np.asarray(gains, dtype=float))
    outs = [({}, {}) for _ in jobs]
    if not flat:
        return outs
    results = simulate(flat, gains=np.array(rows))
    cache = {}
    for s, n, (batch, j) in zip(flat, owner, results):
        if id(batch) not in cache:
            cache[id(batch)] = batch_metrics(batch)
        m = cache[id(batch)]
        comps = exact_costs(batch, j, s)
        entry = {name: float(m[name][j]) for name in m}
        entry.update({f"cost_{k}": v for k, v in comps.items()})
        entry["cost"] = total_cost(comps, weights)
        outs[n][0][s.name] = entry
        outs[n][1][s.name] = (batch, j)
    return outs


TARGETS = {
    "paper_circle_noslip": ("pos_err_0.6", 0.002, "position error at 0.6 s without slip"),
    "paper_circle_sigma5deg": ("ss_peak", 0.001, "steady-state peak error, known 5 deg slip"),
    "paper_circle_sigma5deg_est70": ("ss_peak", 0.010, "steady-state peak error, estimate 30 % low"),
}


def _targets(before, after):
    out = {}
    for name, (metric, goal, what) in TARGETS.items():
        if name in after:
            out[name] = {"metric": metric, "goal": goal, "what": what, "before": before[name][metric],
                         "after": after[name][metric], "met": bool(after[name][metric] <= goal),
                         "peak_wheel_speed_after": after[name]["peak_wheel_speed"],
                         "saturated_steps_after": after[name]["saturated_steps"]}
    return out


def _weights(args):

    w = load_weights(args.weights) if args.weights else Weights()
    over = {k: getattr(args, f"w_{k}") for k in w.as_dict() if getattr(args, f"w_{k}") is not None}
    return Weights.from_mapping({**w.as_dict(), **over}, where="--w-*") if over else w


def _table(rows, header):
    widths = [max(len(str(r[i])) for r in [header] + rows) for i in range(len(header))]
    lines = ["  ".join(str(c).ljust(w) for c, w in zip(header, widths))]
    lines.append("  ".join("-" * w for w in widths))
    lines += ["  ".join(str(c).ljust(w) for c, w in zip(r, widths)) for r in rows]
    return "\n".join(lines)


def main(argv=None):
    args = parse_args(argv)
    t_start = time.perf_counter()
    check_variant(args.variant)
    if args.reaching == "all":
        if args.objective != "requirements":
            raise UserError("--reaching all compares the reaching laws on requirements; drop --objective weights")
    else:
        check_reaching(args.reaching)
    lower, upper = bounds(args)
    estimator_bounds(args)  # bad --lambda-* bounds fail before anything runs
    quick = args.quick
    starts_n = args.starts if args.starts is not None else (2 if quick else 3)
    max_iter = args.max_iter if args.max_iter is not None else (60 if quick else 100)
    substeps = args.substeps
    horizon = args.horizon if args.horizon is not None else (4.0 if quick and args.objective == "weights" else None)
    if starts_n < 1 or max_iter < 1 or substeps < 1 or args.threads < 1:
        raise UserError("--starts, --max-iter, --substeps and --threads must be >= 1")
    if horizon is not None and not horizon > 0:
        raise UserError(f"--horizon {horizon:g}: must be > 0")
    out = Path(args.out) if args.out else (QUICK_OUT if quick else DEFAULT_OUT)
    figures = Path(args.figures) if args.figures else (
        ROOT / "build" / "figures_quick" if quick and not args.out else out.parent / "figures")
    check_writable(out)
    if args.objective == "requirements":
        check_writable(_table_path(args, out))
    if not args.no_figures:
        check_writable(figures / "cost_convergence.png")
    weights = _weights(args)
    first = start_gains(args.start_gains) if args.start_gains else DEFAULT_GAINS

    sets = _sets()
    tune_paths = args.scenarios if args.scenarios else sets["tune"]
    # Your own scenarios: held-out runs and targets are the ones you name, never the project's
    # (tuned for its 2.5 m/s, 100 Hz vehicle), unless you name those too.
    own = bool(args.scenarios)
    heldout_paths = ([] if own else sets["heldout"]) if args.heldout is None else args.heldout
    target_paths = ([] if own else sets["targets"]) if args.targets is None else args.targets
    tune_full = load_set(tune_paths)
    heldout = load_set(heldout_paths)
    targets = load_set(target_paths)
    for s in tune_full:
        if s.controller.variant == "kanayama":
            raise UserError(f"{s.name}: controller.variant = kanayama has no gains to tune")
    log = (lambda *a: None) if args.quiet else (lambda *a: print(*a, file=sys.stderr, flush=True))
    # The online estimator: its forgetting factors are tuned with the gains when a tuning scenario runs it.
    online = [s for s in tune_full if s.estimate.mode == "online"]
    est_base = online[0].estimate.online if online else DEFAULT_ESTIMATOR
    est_start = start_estimator(args.start_gains, est_base)
    est_names = ESTIMATOR_TUNABLE if online and not args.fixed_estimator and args.objective == "requirements" else ()
    args.estimator_names, args.estimator_start = est_names, est_start
    est_before = {n: getattr(est_start, n) for n in est_names} or None

    comparison = None
    if args.reaching == "all":
        comparison = _compare_reaching(args, tune_full, horizon, first, substeps, max_iter, log)
        args.reaching = min(comparison, key=lambda k: comparison[k]["score"])
        log(f"reaching-law comparison: {args.reaching} scores best; tuning it in full")
    # The tuned law replaces each file's controller; everything else (rate, slip, limits) stays.
    law = {"variant": args.variant, "reaching": args.reaching}
    tune_full = [s.with_(controller=law) for s in tune_full]
    heldout = [s.with_(controller=law) for s in heldout]
    targets = [s.with_(controller=law) for s in targets]
    tune = [s.with_(duration=min(s.duration, horizon)) for s in tune_full] if horizon else tune_full
    log(f"building the CasADi closed loop: {len(tune)} scenarios, law {args.variant}/{args.reaching}, "
        f"{substeps} RK4 substeps")
    smoothing = Smoothing()
    datas = [scenario_data(s, substeps) for s in tune]
    objective = build_objective(datas, weights, args.variant, args.reaching, substeps, smoothing, args.threads > 1,
                                not args.no_jit, est_names)
    starts = start_points(first.as_tuple(), starts_n, args.seed, lower, upper)
    z_est = z_from_estimator(est_start.as_dict(), est_names)  # the objective's estimator tail (empty if not tuned)
    starts = [np.r_[z, z_est] for z in starts]
    t_build = time.perf_counter() - t_start
    log(f"  built in {t_build:.1f} s" + ("" if args.objective == "requirements" else
                                          f"; IPOPT (exact Hessian) from {len(starts)} starts"))
    if args.objective == "requirements":
        found = _requirement_search(args, tune, lower, upper, first, substeps, max_iter, log,
                                    None if args.no_figures else figures / "pareto.png")
        if comparison:
            found["record"]["reaching_comparison"] = comparison
        results = found["results"]
    else:
        found = None
        results = solve(objective, starts, lower, upper, args.den_min, max_iter, args.tol, args.quiet,
                        args.max_seconds)
    t_solve = time.perf_counter() - t_start - t_build
    good = [found["best"]] if found else [r for r in results if r["status"] in SUCCESS and math.isfinite(r["cost"])]
    if not good:
        good = [r for r in results if r["status"] in USABLE and math.isfinite(r["cost"])
                and r.get("g_min", math.inf) >= args.den_min - 1e-6 and r["cost"] < float(objective(r["start"])[0])]
    if not good:
        statuses = ", ".join(sorted({r["status"] for r in results}))
        raise UserError(f"IPOPT failed from every start ({statuses}); {out} left unchanged")
    best = found["best"] if found else min(good, key=lambda r: r["cost"])
    tuned = Gains(*[float(v) for v in gains_from_z(best["z"])])
    est_after = found["estimator"] if found else None
    try:
        tuned.check("tuned gains")
    except UserError as err:
        raise UserError(f"{err}; {out} left unchanged") from None
    model_cost_start = float(objective(starts[0])[0])
    comps_model = np.array(objective(best["z"])[2])

    log("re-evaluating on the exact, unsmoothed law (verify.sim.simulate)")
    ((before, runs_before), (after, runs_after), (h_before, _), (h_after, _), (t_before, tr_before),
     (t_after, tr_after)) = evaluate_many([(sc, g.as_tuple(), est) for sc in (tune_full, heldout, targets)
                                           for g, est in ((first, est_before), (tuned, est_after))], weights)
    for j, s in enumerate(tune_full):
        if horizon is None:
            after[s.name]["model_cost"] = float(weights.vector() @ comps_model[:, j])
    if not all(math.isfinite(m["cost"]) for m in after.values()):
        raise UserError(f"the tuned gains give a non-finite exact cost; {out} left unchanged")
    t_total = time.perf_counter() - t_start

    result = {
        "law": args.variant,
        "reaching": args.reaching,
        "law_sha256": law_sha256(args.variant, args.reaching),
        "gains": tuned.as_dict(),
        "start_gains": first.as_dict(),
        "estimator": estimator_record(est_names, est_start.as_dict(), est_after, args, est_base),
        "wheel_speed_limit_handling": WHEEL_LIMIT_HANDLING,
        "singular_set_handling": SINGULAR_HANDLING,
        "solver": {"name": "ipopt", "hessian": "exact", "status": best["status"],
                   "iterations": best["iterations"], "model_cost": best["cost"],
                   "model_cost_start": model_cost_start,
                   "starts": [{"status": r["status"], "model_cost": r["cost"], "iterations": r["iterations"],
                               "start": dict(zip(GAIN_NAMES, gains_from_z(r["start"]).tolist())),
                               "gains": dict(zip(GAIN_NAMES, gains_from_z(r["z"]).tolist()))} for r in results]},
        "scenario_set": [s.name for s in tune_full],
        "heldout_set": [s.name for s in heldout],
        "weights": weights.as_dict(),
        "settings": {"quick": quick, "starts": starts_n, "seed": args.seed, "max_iter": max_iter, "tol": args.tol,
                     "tuning_substeps": substeps, "horizon": horizon, "den_min": args.den_min,
                     "smoothing": {"abs_eps": smoothing.abs_eps, "den_eps": smoothing.den_eps,
                                   "sat_eps": smoothing.sat_eps},
                     "bounds": {"gain_min": args.gain_min, "gain_max": args.gain_max, "c_min": args.c_min,
                                "c_max": args.c_max, "alpha_min": 1 + EXPONENT_EPS, "alpha_max": args.alpha_max,
                                "beta_min": EXPONENT_EPS, "beta_max": 1 - EXPONENT_EPS},
                     "scenario_files": [_rel(p) for p in tune_paths],
                     "heldout_files": [_rel(p) for p in heldout_paths],
                     "target_files": [_rel(p) for p in target_paths]},
        "cost_exact": {"before": _mean([m["cost"] for m in before.values()]),
                       "after": _mean([m["cost"] for m in after.values()]),
                       "heldout_before": _mean([m["cost"] for m in h_before.values()]),
                       "heldout_after": _mean([m["cost"] for m in h_after.values()])},
        "scenarios": {n: {"before": before[n], "after": after[n]} for n in before},
        "heldout": {n: {"before": h_before[n], "after": h_after[n]} for n in h_before},
        "targets": _targets(t_before, t_after),
        "tuned_for": tuned_for_record(tune_full, [_rel(p) for p in tune_paths]),
    }
    table_text = None
    if found:
        result.update(found["record"])
        result["solver"]["name"] = "latin hypercube + ipopt (minimax of normalised requirements)"
        result["solver"]["hessian"] = "limited-memory"
        table_text = _requirement_markdown(result)

    files = tuning_files(result, out)  # the gains file and its tuning record, validated
    if not args.no_figures:
        plot_convergence(results, figures / "cost_convergence.png")
        # The target runs when there are any, else your own tuning scenarios.
        plot_tracking(*((tr_before, tr_after) if tr_after else (runs_before, runs_after)), figures / "tracking.png")
    if table_text is not None:
        write_or_fail(_table_path(args, out), table_text)
    write_tuning_files(files)  # last: nothing before this touched the previous files

    print(_summary(result, results, t_build, t_solve, t_total, out))
    if table_text is not None:
        print(_requirement_summary(result, _table_path(args, out)))
    return 0


def write_or_fail(path, data):
    """`common.files.write_atomic`, with an OS failure as a one-line `UserError`."""
    try:
        write_atomic(path, data)
    except OSError as err:
        raise UserError(f"{path}: cannot write: {err.strerror or err}") from None


def _mean(values):
    return float(np.mean(values)) if values else math.nan


def _rel(path):
    p = Path(path).resolve()
    try:
        return str(p.relative_to(ROOT))
    except ValueError:
        return str(path)


def _summary(result, results, t_build, t_solve, t_total, out):
    g = result["gains"]
    lines = ["", f"tuned {result['law']}/{result['reaching']}: " + ", ".join(f"{k}={g[k]:.4g}" for k in GAIN_NAMES)]
    est = result.get("estimator") or {}
    if est.get("tuned"):
        lines.append("tuned online estimator (with the gains): " +
                     ", ".join(f"{k}={est['params'][k]:.6g}" for k in est["tuned"]))
    rows = [[f"{n + 1}", r["status"], r["iterations"], f"{r['cost']:.5g}"] for n, r in enumerate(results)]
    lines += ["", _table(rows, ["start", "IPOPT status", "iter", "model cost"])]
    rows = []
    for part in ("scenarios", "heldout"):
        for name, e in result[part].items():
            b, a = e["before"], e["after"]
            pair = lambda key, scale=1.0, fmt=".3g": f"{b[key] * scale:{fmt}} -> {a[key] * scale:{fmt}}"
            rows.append([name + (" (held out)" if part == "heldout" else ""), pair("cost", fmt=".4g"),
                         pair("ss_peak", 1000), pair("pos_err_0.6", 1000), pair("peak_wheel_speed"),
                         pair("tv_w"), pair("saturated_steps", fmt=".0f")])
    lines += ["", "exact (unsmoothed) re-evaluation, each cell untuned -> tuned:",
              _table(rows, ["scenario", "cost", "ss peak (mm)", "err@0.6s (mm)", "peak wheel (m/s)",
                            "chattering TV omega (rad/s)", "saturated steps"])]
    if not result["heldout"]:
        lines.append("held-out runs: none named (add --heldout FILE ... to check the gains on runs they were not "
                     "tuned on)")
    rows = [[n, t["what"], f"{t['goal'] * 1000:g} mm", f"{t['before'] * 1000:.4g} mm", f"{t['after'] * 1000:.4g} mm",
             "yes" if t["met"] else "NO"] for n, t in result["targets"].items()]
    if rows:
        lines += ["", "targets (the paper's goals on the named target runs):",
                  _table(rows, ["run", "what", "goal", "untuned", "tuned", "met"])]
    c = result["cost_exact"]
    held = (f"; held out {c['heldout_before']:.5g} -> {c['heldout_after']:.5g}" if result["heldout"] else "")
    lines += ["", f"mean exact cost: tuning set {c['before']:.5g} -> {c['after']:.5g}{held}",
              f"time: build {t_build:.1f} s, IPOPT {t_solve:.1f} s, total {t_total:.1f} s; wrote {out}"]
    return "\n".join(lines)


def _table_path(args, out):
    return Path(args.table) if args.table else out.parent / "requirements_table.md"


def _compare_reaching(args, tune_full, horizon, first, substeps, max_iter, log):
    """Tune every reaching law (no audit) and print their requirement values side by side."""
    from derivations.reaching_law import REACHING_LAWS
    from tuning import requirements as R
    from tuning import search
    from tuning.objective import z_from_gains

    reqs, _ = R.requirements_for(args.requirements, [s.name for s in tune_full])
    names = args.estimator_names
    lower, upper = (np.r_[a, b] for a, b in zip(bounds(args), estimator_bounds(args, names)))
    start_z = np.r_[z_from_gains(first.as_tuple()), z_from_estimator(args.estimator_start.as_dict(), names)]
    out, cols = {}, []
    for fam in REACHING_LAWS:
        law = {"variant": args.variant, "reaching": fam}
        tune = [s.with_(controller=law) for s in tune_full]
        if horizon:
            tune = [s.with_(duration=min(s.duration, horizon)) for s in tune]
        log(f"reaching law {fam}:")
        pop = args.population if args.population is not None else (256 if args.quick else 2048)
        pol = args.polish if args.polish is not None else (1 if args.quick else 2)
        r = search.tune(tune, reqs, lower, upper, start_z,
                        args.variant, fam, substeps, args.den_min, pop, pol, max_iter=max_iter, audit_samples=0,
                        seed=args.seed, threads=args.threads, jit=not args.no_jit, log=log, estimator_names=names)
        out[fam] = {"score": float(R.score(reqs, r["values_after"])[0]),
                    "gains": dict(zip(GAIN_NAMES, map(float, r["gains"]))),
                    **({"estimator": r["estimator"]} if r["estimator"] else {}),
                    "values": {q.label: float(v) for q, v in zip(reqs, r["values_after"])}}
        cols.append(fam)
    rows = [[q.label, q.kind, f"{q.bound:.4g}"] + [f"{out[f]['values'][q.label]:.4g}" for f in cols] for q in reqs]
    rows.append(["score (max normalised soft; > 1e3: a hard one missed)", "", ""] +
                [f"{out[f]['score']:.4g}" for f in cols])
    print("\nreaching laws compared (exact law, same requirements, scenarios and search):")
    print(_table(rows, ["requirement", "kind", "bound"] + cols))
    return out


def _requirement_search(args, tune, lower, upper, first, substeps, max_iter, log, pareto_png=None):
    """The requirement-based search of `tuning.search` and what gains.json records of it."""
    from tuning import requirements as R
    from tuning import search
    from tuning.objective import z_from_gains

    reqs, used = R.requirements_for(args.requirements, [s.name for s in tune])
    log(f"requirements: {_rel(used)}")
    names = args.estimator_names
    lo_e, hi_e = estimator_bounds(args, names)
    lower, upper = np.r_[lower, lo_e], np.r_[upper, hi_e]
    start_z = np.r_[z_from_gains(first.as_tuple()), z_from_estimator(args.estimator_start.as_dict(), names)]
    if names:
        log(f"  tuning the online estimator's {', '.join(names)} with the gains")
    quick = args.quick
    pop = args.population if args.population is not None else (256 if quick else 2048)
    pol = args.polish if args.polish is not None else (1 if quick else 2)
    aud = args.audit if args.audit is not None else (100 if quick else 2000)
    if pop < 1 or pol < 0 or aud < 0:
        raise UserError("--population must be >= 1, --polish and --audit >= 0")
    log(f"requirements search: {len(reqs)} requirements, Latin hypercube of {pop}, {pol} IPOPT polishes, "
        f"audit of {aud}")
    sweep = None
    if args.sweep is not None:
        metric, eps = args.sweep
        settle = next((i for i, q in enumerate(reqs) if q.metric == "settle_time"), None)
        constrained = next((i for i, q in enumerate(reqs) if q.metric == metric), None)
        if settle is None or constrained is None or settle == constrained:
            raise UserError(f"--sweep {metric}: the requirements ({_rel(used)}) need a settle_time requirement "
                            f"and a {metric} requirement")
        sweep = (settle, constrained, eps)
    r = search.tune(tune, reqs, lower, upper, start_z, args.variant, args.reaching,
                    substeps, args.den_min, pop, pol, max_iter=max_iter, audit_samples=aud, seed=args.seed,
                    threads=args.threads, jit=not args.no_jit, max_seconds=args.max_seconds, log=log, sweep=sweep,
                    estimator_names=names)
    eps_front = None
    if sweep is not None:
        eps_front = {"objective": reqs[sweep[0]].label, "objective_unit": reqs[sweep[0]].unit,
                     "constrained": reqs[sweep[1]].label, "constrained_unit": reqs[sweep[1]].unit,
                     "rows": r["epsilon_front"]}
        if pareto_png is not None:
            from tuning.plots import plot_epsilon_front

            plot_epsilon_front(eps_front, pareto_png.with_name("epsilon_front.png"))
    front = _pareto(reqs, tune, r)
    if args.pick is not None:
        if front is None or not 0 <= args.pick < len(front["rows"]):
            size = 0 if front is None else len(front["rows"])
            raise UserError(f"--pick {args.pick}: the Pareto front has {size} rows (0..{size - 1})")
        row = front["rows"][args.pick]
        est = row.get("estimator")
        r.update(gains=np.array(row["gains_vector"]), estimator=est,
                 z=np.r_[z_from_gains(row["gains_vector"]), z_from_estimator(est or {}, names)],
                 values_after=np.array(row["values"]), origin=f"Pareto front row {args.pick}")
        r["bound_flags"] = search.bound_flags(r["z"], lower, upper, names=names)
    if front is not None:
        front["picked"] = args.pick
        written = [n for n, q in enumerate(front["rows"]) if np.allclose(q["gains_vector"], r["gains"], rtol=1e-12)
                   and q.get("estimator") == r["estimator"]]
        front["written_row"] = written[0] if written else None
        if pareto_png is not None and front["rows"]:  # empty when no evaluated set meets every hard requirement
            from tuning.plots import plot_pareto

            plot_pareto(np.array([[q[a] for a in ("transient", "chattering", "robustness")] for q in front["rows"]]),
                        front["labels"], front["written_row"], pareto_png)
        for q in front["rows"]:
            q.pop("gains_vector")
    score = float(R.score(reqs, r["values_after"])[0])
    results = [{"status": p["status"], "z": p["z"], "iterations": p["iterations"],
                "cost": p["history"][-1][1] if p["history"] else math.nan,  # the surrogate minimax value
                "history": p["history"],
                "start": p["start"], "seconds": p["seconds"]} for p in r["polish"]]
    best = {"status": f"chosen: {r['origin']}", "z": r["z"], "cost": score, "iterations":
            sum(p["iterations"] for p in r["polish"]), "start": z_from_gains(first.as_tuple())}
    record = {
        "requirements_file": _rel(used),
        "requirements": search.requirement_table(reqs, r["values_before"], r["values_after"]),
        "requirement_score": {"before": float(R.score(reqs, r["values_before"])[0]), "after": score},
        "audit": r.get("audit", {"samples": 0}),
        "bound_flags": r["bound_flags"],
        "search": {"population": r["population"], "candidates": r["candidates"], "seconds": r["seconds"]},
        "pareto": front,
    }
    if eps_front is not None:
        record["epsilon_front"] = eps_front
    if not args.no_physical_limit:
        record["physical_limit"] = _physical_limits(reqs, tune, r["values_after"], log)
    return {"results": results, "best": best, "record": record, "estimator": r["estimator"]}


def _pareto(reqs, tune, r):
    """Pareto front over (first settle-time, first chattering, first wrong-estimate steady-peak
    requirement) of every exactly evaluated gain set; None if the file lacks one of the three."""
    from tuning import search

    by_name = {s.name: s for s in tune}
    settle = next((i for i, q in enumerate(reqs) if q.metric == "settle_time"), None)
    chatter = next((i for i, q in enumerate(reqs) if q.metric == "chattering"), None)
    robust = next((i for i, q in enumerate(reqs) if q.metric == "steady_peak" and q.scenario in by_name
                   and by_name[q.scenario].estimate.mode != "exact"), None)
    if None in (settle, chatter, robust):
        return None
    gains, values = r["pool"]
    est = r.get("pool_estimator")
    axes = [settle, chatter, robust]
    idx = search.pareto_front(reqs, values, axes)
    rows = [{"transient": float(values[j, settle]), "chattering": float(values[j, chatter]),
             "robustness": float(values[j, robust]), "gains": dict(zip(GAIN_NAMES, map(float, gains[j]))),
             "gains_vector": [float(x) for x in gains[j]], "values": [float(x) for x in values[j]],
             **({"estimator": est[j]} if est else {})} for j in idx]
    labels = [f"{reqs[settle].label} [s]", f"{reqs[chatter].label} [m/s per s]", reqs[robust].label]
    return {"labels": labels, "rows": rows, "pool_size": int(len(values))}


def _physical_limits(reqs, tune, values, log):
    """Minimum-time intercept (pose and position) of each settle-time requirement's scenario."""
    from tuning.physical_limit import scenario_minimum_time

    by_name = {s.name: s for s in tune}
    out = {}
    for r, v in zip(reqs, values):
        if r.metric != "settle_time" or r.scenario is None or r.scenario in out:
            continue
        s = by_name[r.scenario]
        try:
            pose = scenario_minimum_time(s, "pose", with_slip=True).time
            position = scenario_minimum_time(s, "position", with_slip=True).time
        except UserError as err:
            log(f"  physical limit of {s.name}: {err}")
            continue
        out[r.scenario] = {"min_time_pose": pose, "min_time_position": position, "settle_time": float(v),
                           "band": r.band, "settle_over_min_time_pose": float(v) / pose}
        log(f"  physical limit of {s.name}: {pose:.3f} s to the pose, {position:.3f} s to the position")
    return out


def _requirement_rows(result):
    rows = []
    for q in result["requirements"]:
        rows.append([q["requirement"], q["kind"], q["unit"], f"{q['bound']:.4g}", f"{q['before']:.4g}",
                     f"{q['after']:.4g}", f"{q['margin_percent']:+.1f} %", "pass" if q["met"] else "FAIL"])
    return rows


REQ_HEADER = ["requirement", "kind", "unit", "bound", "before (start gains)", "after (tuned)", "margin", "result"]


def _requirement_summary(result, table_path):
    lines = ["", "requirements on the exact, unsmoothed law (margin = (bound - after) / bound):",
             _table(_requirement_rows(result), REQ_HEADER)]
    a = result["audit"]
    if a.get("samples"):
        lines.append(f"dominance audit: {a['samples']} random gain sets; "
                     + (f"{a['dominating']} beat the tuned gains on every requirement" if a["dominated"]
                        else "none beats the tuned gains on every requirement")
                     + (" (the best such sample was adopted)" if a.get("adopted_dominating_sample") else ""))
    flags = result["bound_flags"]
    lines.append("gains within 1 % of a bound: " + (", ".join(f"{f['gain']}={f['value']:.4g} ({f['side']} bound "
                                                             f"{f['bound']:.4g})" for f in flags) or "none"))
    for name, p in result.get("physical_limit", {}).items():
        lines.append(f"physical limit ({name}): minimum time {p['min_time_pose']:.3f} s to the pose, "
                     f"{p['min_time_position']:.3f} s to the position; tuned settle {p['settle_time']:.3f} s = "
                     f"{p['settle_over_min_time_pose']:.2f}x the pose limit")
    front = result.get("pareto")
    if front:
        mark = front.get("written_row")
        lines += ["", f"Pareto front ({len(front['rows'])} of {front['pool_size']} exactly evaluated sets; "
                  "--pick K writes row K" + (f"; row {mark} is the written gains" if mark is not None else
                                             "; the written gains are not on it") + "):",
                  _table([[str(n), f"{q['transient']:.3f}", f"{q['chattering']:.3g}", f"{q['robustness'] * 1000:.3g}"]
                          for n, q in enumerate(front["rows"])],
                         ["row", front["labels"][0], front["labels"][1], front["labels"][2] + " [mm]"])]
    eps = result.get("epsilon_front")
    if eps:
        lines += ["", f"epsilon-constraint trade-off: the best {eps['objective']} with {eps['constrained']} <= bound "
                  "(and every other hard requirement; exact law):",
                  _table([[f"{q['bound']:.4g}", f"{q['constrained']:.4g}", f"{q['objective']:.4g}",
                           "yes" if q["feasible"] else "NO (a hard requirement missed)"] for q in eps["rows"]],
                         [f"bound [{eps['constrained_unit']}]", f"{eps['constrained']} [{eps['constrained_unit']}]",
                          f"{eps['objective']} [{eps['objective_unit']}]", "feasible"])]
    lines.append(f"full table: {table_path}")
    return "\n".join(lines)


def _requirement_markdown(result):
    """The full requirement table as Markdown (written beside the gains file)."""
    g = result["gains"]
    lines = [f"# Requirements: {result['law']}/{result['reaching']}", "",
             "Values on the exact, unsmoothed law (verify.sim.simulate); margin = (bound - after) / bound.", "",
             "tuned gains: " + ", ".join(f"{k} = {g[k]:.6g}" for k in GAIN_NAMES), "",
             "| " + " | ".join(REQ_HEADER) + " |", "|" + "---|" * len(REQ_HEADER)]
    lines += ["| " + " | ".join(r) + " |" for r in _requirement_rows(result)]
    return "\n".join(lines) + "\n" + _requirement_summary(result, "this file").split("\n", 3)[-1] + "\n"


if __name__ == "__main__":
    sys.exit(run(main))
