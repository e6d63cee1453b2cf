"""``python -m verify.physics``: model checks, scenario runs on either plant, the physics report.

* ``checks [--out FILE]``: the model checks (`verify.physics.checks`) as a table, printed and
  written to FILE (default ``build/physics/checks.md``);
* ``run FILE.toml ... [--json OUT]``: simulate scenario files, each on the plant it names
  (``plant = "kinematic"`` through `verify.sim.simulate`, ``"physics"`` through
  `verify.physics.run`), and print their metrics (`verify.sim.metrics`);
* ``report [--out DIR]``: regenerate ``verify/physics/generated/`` (about 6 min on 2 cores).
"""
import argparse
import sys
from pathlib import Path

from common.cli import parse_args, run
from common.errors import UserError
from common.files import json_text, write_atomic
from verify.sim.metrics import METRICS, batch_metrics
from verify.sim.scenario import load_scenario
from verify.sim.simulate import simulate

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


def run_files(paths, json_out=None):
    """Simulate scenario files on their own plants; {name: {metric: value}} (also printed)."""
    scenarios = [load_scenario(p) for p in paths]  # all validated before anything runs
    if json_out:
        Path(json_out).parent.mkdir(parents=True, exist_ok=True)
    kinematic = [j for j, s in enumerate(scenarios) if s.plant == "kinematic"]
    results = dict(zip(kinematic, simulate([scenarios[j] for j in kinematic], progress=_progress("simulate"))))
    for j, s in enumerate(scenarios):
        if s.plant == "physics":
            results[j] = (run_physics(s, progress=_progress(f"physics {s.name}")), 0)
    table = {}
    for i, s in enumerate(scenarios):
        batch, j = results[i]
        m = batch_metrics(batch)
        table[s.name] = {"plant": s.plant, **{name: float(m[name][j]) for name in METRICS}}
    width = max(len(s.name) for s in scenarios)
    for name, values in table.items():
        print(f"{name:<{width}}  " + "  ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}"
                                              for k, v in values.items()))
    if json_out:
        _write(json_out, json_text(table))
    return table


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m verify.physics",
                                     description="Model checks, scenario runs on either plant, the physics report.")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("checks", help="model checks: straight slip, effective track, slope creep")
    p.add_argument("--out", type=Path, default=ROOT / "build" / "physics" / "checks.md")
    p = sub.add_parser("run", help="simulate scenario files (kinematic or physics plant)")
    p.add_argument("scenarios", nargs="+", help="scenario TOML files")
    p.add_argument("--json", dest="json_out", help="also write the metrics to this JSON file")
    p = sub.add_parser("report", help="regenerate verify/physics/generated/")
    p.add_argument("--out", type=Path, default=None, help="folder (default verify/physics/generated)")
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
        run_files(args.scenarios, args.json_out)
    else:
        out = args.out or GENERATED
        try:
            out.mkdir(parents=True, exist_ok=True)
        except OSError as err:
            raise UserError(f"{out}: cannot write: {err.strerror or err}") from None
        generate(out)
    return 0


if __name__ == "__main__":
    sys.exit(run(main))
