"""``python -m verify.physics``: model checks, scenario runs on either plant, the physics report.

* ``checks [--out FILE]``: the model checks (`verify.physics.checks`) as a table, printed and
  written to FILE (default ``build/physics/checks.md``);
* ``run FILE.toml ... [--gains G.json] [--json OUT] [--plot OUT.png] [--log OUT.csv]``: simulate
  scenario files, each on the plant it names (``plant = "kinematic"`` through `verify.sim.simulate`,
  ``"physics"`` through `verify.physics.run`), and print their metrics in the table of ``python -m
  verify.sim.simulate`` (same labels and units, `verify.sim.summary`); the options are simulate's
  (`verify.sim.run_outputs`): the log is the one a robot would record, so ``tuning/identify.py``
  identifies the slip of a physics run from it;
* ``report [--out DIR] [--store DIR] [--workers N]``: regenerate ``verify/physics/generated/`` (about 6 min
  on 2 cores); the runs of ``verify/physics/report.toml`` on the campaign runner (a store resumes, N Dask workers).
"""
import argparse
import sys
from pathlib import Path

from common.cli import parse_args, run
from common.errors import UserError
from common.files import write_atomic
from verify.sim import run_outputs
from verify.sim.scenario import load_scenario
from verify.sim.simulate import simulate
from verify.sim.summary import COLUMNS_HELP

from . import run as run_physics
from .checks import checks_table, model_checks
from .model import require_mujoco
from .report import GENERATED, generate

ROOT = Path(__file__).resolve().parents[2]


def _write(path, text):
    try:
        write_atomic(path, text)
    except OSError as err:
        raise UserError(f"{path}: cannot write: {err.strerror or err}") from None


def _progress(tag):
    return lambda f: print(f"[{tag}] {100 * f:3.0f} %" if isinstance(f, float) else f"[{tag}] {f}",
                           file=sys.stderr, flush=True)


def run_files(paths, args=None):
    """Simulate scenario files on their own plants: print the metric table, write ``args``' outputs.

    ``args`` holds the `verify.sim.run_outputs` options (``gains``, ``json_out``, ``plot``, ``log``;
    None: none of them). Returns {name: {"plant": ..., metric: value}}.
    """
    args = args or argparse.Namespace(gains=None, json_out=None, plot=None, log=None)
    run_outputs.check_outputs(args, len(paths))  # before the run, not after it
    scenarios = run_outputs.with_gains([load_scenario(p) for p in paths], args.gains)  # all validated first
    kinematic = [j for j, s in enumerate(scenarios) if s.plant == "kinematic"]
    results = dict(zip(kinematic, simulate([scenarios[j] for j in kinematic], progress=_progress("simulate"))))
    for j, s in enumerate(scenarios):
        if s.plant == "physics":
            results[j] = (run_physics(s, progress=_progress(f"physics {s.name}")), 0)
    results = [results[j] for j in range(len(scenarios))]
    table = {s.name: {"plant": s.plant, **row}
             for s, row in zip(scenarios, run_outputs.metric_table(scenarios, results).values())}
    run_outputs.write_outputs(args, scenarios, results, table)
    return table


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m verify.physics",
                                     description="Model checks, scenario runs on either plant, the physics report.")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("checks", help="model checks: straight slip, effective track, slope creep",
                       description="Run the physics plant's model checks (straight slip, effective track, slope "
                                   "creep, ...) and print them as a table.")
    p.add_argument("--out", type=Path, default=ROOT / "build" / "physics" / "checks.md",
                   help="the table's file (default build/physics/checks.md)")
    p = sub.add_parser("run", help="simulate scenario files (kinematic or physics plant)", epilog=COLUMNS_HELP,
                       description="Simulate scenario files, each on the plant it names, and print their metrics "
                                   "with units (the table of python -m verify.sim.simulate).")
    p.add_argument("scenarios", nargs="+", metavar="FILE.toml", help="scenario TOML files")
    run_outputs.add_options(p)
    p = sub.add_parser("report", help="regenerate verify/physics/generated/",
                       description="Regenerate the physics report, verify/physics/generated/ (about 6 min on 2 "
                                   "cores).")
    p.add_argument("--out", type=Path, default=None, help="folder (default verify/physics/generated)")
    p.add_argument("--store", type=Path, default=None, help="keep every finished run in this folder; a second "
                   "report with the same folder reuses them (default: none, every run computed)")
    p.add_argument("--workers", type=int, default=None, help="run on a local Dask cluster of N worker processes "
                   "(default: in this process)")
    args = parse_args(parser, argv)
    require_mujoco()
    if args.command == "checks":
        try:
            args.out.parent.mkdir(parents=True, exist_ok=True)
        except OSError as err:
            raise UserError(f"{args.out}: cannot write: {err.strerror or err}") from None
        text = checks_table(model_checks(_progress("checks")))
        print(text)
        _write(args.out, text + "\n")
        print(f"wrote {args.out}", file=sys.stderr)
    elif args.command == "run":
        run_files(args.scenarios, args)
    else:
        out = args.out or GENERATED
        try:
            out.mkdir(parents=True, exist_ok=True)
        except OSError as err:
            raise UserError(f"{out}: cannot write: {err.strerror or err}") from None
        if args.workers is not None and args.workers < 1:
            raise UserError(f"--workers: must be >= 1, got {args.workers}")
        generate(out, args.store, args.workers)
    return 0


if __name__ == "__main__":
    sys.exit(run(main))
