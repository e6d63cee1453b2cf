"""Tune xi1, xi2, k1, k2, alpha, beta, c over slip scenarios with CasADi + IPOPT; write gains.json.

``python tuning/optimize.py [--quick] [--quiet] [--variant exact] [--scenarios PATHS...]
[--out tuning/gains.json]``

The command only: its options, with their defaults from `tuning.settings.TuningSettings`, become
the settings of one `tuning.run.run_tuning`. The closed loop of every scenario
(`tuning.closed_loop`) is one CasADi graph, so IPOPT gets exact derivatives; by default a
Latin-hypercube population and IPOPT polishes minimise the worst normalised requirement
(`tuning.requirement_search`), with ``--objective weights`` IPOPT minimises a weighted sum from
several starts (`tuning.ipopt`). Every result is re-evaluated on the exact, unsmoothed law by
`verify.sim.simulate`, on the tuning set, a held-out set and three target runs scored against the
paper's goals; ``gains.json`` is written atomically last (`tuning.record`), so a failed run leaves
the previous file untouched. ``--quick`` writes build/gains_quick.json unless ``--out`` says otherwise.

``--physics FILES...`` runs the physics-in-the-loop stage instead (`verify.physics.tuning_stage`:
CMA-ES on the MuJoCo plant, seeded by the kinematic stage's gains; ``--physics --help`` lists its
options). This front imports the checks layer for it, which is why it ranks last in tests/test_layers.py.
"""
import argparse
import math
import sys
from pathlib import Path

if __name__ == "__main__" and not __package__:
    # Run as `python tuning/<script>.py`: import the checkout this file sits in (not the tuning/
    # folder itself, nor another tree an editable install may point at).
    sys.path[0] = str(Path(__file__).resolve().parents[1])

# first: a Python without the project's packages stops with one line, before NumPy's traceback
import derivations  # noqa: F401

# isort: split

from common import cli
from common.cli import run
from common.validate import option
from derivations.control_law import VARIANTS
from derivations.reaching_law import REACHING_LAWS
from tuning.objective import COMPONENTS
from tuning.run import run_tuning
from tuning.settings import BY_PROFILE, QUICK_HORIZON, TuningSettings

DEFAULTS = TuningSettings()


def _profile(name, what):
    full, quick = BY_PROFILE[name]
    return f"{what} (default {full}; quick {quick})"


def parser():
    """The argument parser; every default is `TuningSettings`'s."""
    d = DEFAULTS
    p = argparse.ArgumentParser(prog="python tuning/optimize.py", description=cli.description(__doc__))
    starts, polish, iters, population, audit = (BY_PROFILE[n][1] for n in ("starts", "polish", "max_iter",
                                                                            "population", "audit"))
    p.add_argument("--quick", action="store_true",
                   help=f"a short tuning (population {population}, {polish} polish, {iters} IPOPT iterations, "
                        f"audit of {audit}; with --objective weights {starts} starts and a {QUICK_HORIZON:g} s "
                        "horizon); writes build/gains_quick.json")
    p.add_argument("--physics", nargs="+", metavar="FILE",
                   help="the physics-in-the-loop stage on these physics scenario files (CMA-ES on the MuJoCo plant, "
                        "seeded by the kinematic stage's gains); its own options: --physics --help")
    p.add_argument("--quiet", action="store_true", help="no live progress (the summary is still printed)")
    p.add_argument("--variant", default=d.variant, help=f"law variant ({', '.join(VARIANTS)})")
    p.add_argument("--reaching", default=d.reaching, help=f"reaching law ({', '.join(REACHING_LAWS)}), or all: "
                                                          "compare them on the requirements and tune the best")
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
    for name in COMPONENTS:
        p.add_argument(f"--w-{name}", type=option(low=0), metavar="W", help=f"weight of the {name} term (>= 0)")
    p.add_argument("--starts", type=option(integer=True, low=1), help=_profile("starts", "multi-start count"))
    p.add_argument("--seed", type=option(integer=True, low=0), default=d.seed,
                   help="seed of the random starting points")
    p.add_argument("--start-gains", metavar="JSON", help="first starting point: a gains.json or {xi1: ..} JSON file")
    p.add_argument("--max-iter", type=option(integer=True, low=1),
                   help=_profile("max_iter", "IPOPT iterations per start"))
    p.add_argument("--tol", type=option(low=0, low_open=True), default=d.tol, help="IPOPT tolerance (> 0)")
    p.add_argument("--substeps", type=option(integer=True, low=1), default=d.substeps,
                   help=f"RK4 substeps in the tuning model (default {d.substeps}; the exact re-evaluation uses the "
                        "scenario's)")
    positive = option(low=0, low_open=True)
    count = option(integer=True, low=0)
    p.add_argument("--horizon", type=positive,
                   help="truncate tuning runs to this many seconds (quick with --objective weights: "
                        f"{QUICK_HORIZON:g})")
    p.add_argument("--gain-min", type=positive, default=d.gain_min, help="lower bound of xi1, xi2, k1, k2")
    p.add_argument("--gain-max", type=positive, default=d.gain_max, help="upper bound of xi1, xi2, k1, k2")
    p.add_argument("--c-min", type=positive, default=d.c_min, help="lower bound of c")
    p.add_argument("--c-max", type=positive, default=d.c_max, help="upper bound of c")
    p.add_argument("--alpha-max", type=option(low=1, low_open=True), default=d.alpha_max,
                   help="upper bound of alpha (> 1)")
    lam = option(low=0, high=1, low_open=True, high_open=True)
    p.add_argument("--lambda-sigma", type=lam, nargs=2, metavar=("MIN", "MAX"), default=d.lambda_sigma,
                   help="bounds of the online estimator's sigma forgetting factor, tuned with the gains when a "
                        "tuning scenario runs the estimator (estimate.mode = online); default %(default)s")
    p.add_argument("--lambda-p", type=lam, nargs=2, metavar=("MIN", "MAX"), default=d.lambda_p,
                   help="bounds of its (p_L, p_R) forgetting factor; default %(default)s")
    p.add_argument("--fixed-estimator", action="store_true",
                   help="do not tune the online estimator: online scenarios keep their estimate.online parameters")
    p.add_argument("--objective", choices=("requirements", "weights"), default=d.objective,
                   help="requirements: population + IPOPT minimax on --requirements (default); "
                        "weights: IPOPT on the weighted sum (--weights, --w-*)")
    p.add_argument("--requirements", metavar="TOML",
                   help="requirements file (default tuning/requirements/default.toml)")
    p.add_argument("--population", type=option(integer=True, low=1),
                   help=_profile("population", "Latin-hypercube population size"))
    p.add_argument("--polish", type=count, help=_profile("polish", "IPOPT polishes of the best population points"))
    p.add_argument("--audit", type=count, help=_profile("audit", "random gain sets of the dominance audit (0: none)"))
    p.add_argument("--table", help="full requirement table (default requirements_table.md beside --out)")
    p.add_argument("--pick", type=count, metavar="K",
                   help="write row K of the Pareto front (settle time / chattering / wrong-estimate error) as the "
                        "gains")
    p.add_argument("--sweep", type=_sweep_option, metavar="METRIC=B1,B2,...",
                   help="epsilon-constraint trade-off: the best settle time (the first settle_time requirement) "
                        "with the first METRIC requirement bounded by each B in turn (hard), e.g. "
                        "peak_command=5,10,20,40; a table, a figure and gains.json's epsilon_front")
    p.add_argument("--no-physical-limit", action="store_true",
                   help="skip the minimum-time intercept that settle times are compared with")
    p.add_argument("--den-min", type=option(low=0, high=1, low_open=True, high_open=True), default=d.den_min,
                   help="keep 1 + c X_e above this (in (0, 1))")
    p.add_argument("--threads", type=option(integer=True, low=1), default=d.threads,
                   help="threads for the scenario map (1: serial)")
    p.add_argument("--no-jit", action="store_true", help="do not compile the loop to C (slower, no compiler needed)")
    p.add_argument("--max-seconds", type=positive, help="IPOPT wall-time limit per start (s, > 0)")
    return p


def _sweep_option(text):
    """``METRIC=B1,B2,...`` -> (metric, (B1, B2, ...)) with every B a positive finite number."""
    from tuning.requirements import METRICS

    metric, sep, values = text.partition("=")
    if not sep or metric not in METRICS:
        raise argparse.ArgumentTypeError(f"expected METRIC=B1,B2,... with METRIC one of {', '.join(METRICS)}, "
                                         f"got {text!r}")
    try:
        out = tuple(float(v) for v in values.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"bounds must be numbers, got {values!r}") from None
    if not out or not all(math.isfinite(v) and v > 0 for v in out):
        raise argparse.ArgumentTypeError(f"bounds must be positive finite numbers, got {values!r}")
    return metric, out


def parse_args(argv):
    """`TuningSettings` of a command line (a bad option is a one-line `common.errors.UserError`)."""
    return TuningSettings.from_options(cli.parse_args(parser(), argv))


def main(argv=None):
    argv = sys.argv[1:] if argv is None else list(argv)
    if "--physics" in argv:  # the physics stage parses its own options (the files without the flag)
        from verify.physics.tuning_stage import main as physics_main

        argv.remove("--physics")
        return physics_main(argv)
    return run_tuning(parse_args(argv))


if __name__ == "__main__":
    sys.exit(run(main))
