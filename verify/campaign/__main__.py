"""``python -m verify.campaign SPEC.toml``: a robustness campaign on Dask (see ``verify/campaign/README.md``).

Runs on a new local cluster (``--workers`` processes, nothing to set up) or on a running
scheduler (``--scheduler tcp://HOST:PORT``). Results go to ``--out`` (default
``build/campaign/<name>``); a second start with the same spec and folder reuses every finished
task. Progress on stderr; a short table on stdout; everything else in files.
"""
import argparse
import os
import sys
from pathlib import Path

from common.cli import parse_args, run
from common.errors import UserError
from verify.sim.summary import metric_column

from .report import write_outputs
from .runner import ResultStore, check_plant, connect, execute, make_tasks
from .spec import ALL_METRICS, Spec, load_spec

ROOT = Path(__file__).resolve().parents[2]
SHOWN = 4
"""Metrics printed on stdout (the rest are in summary.md)."""


def run_campaign(spec_path, out=None, scheduler=None, workers=None, max_tasks=None, local=False, log=None,
                 gains=None):
    """Run (or resume) a campaign and write its outputs; returns (spec, summary, stats).

    ``spec_path`` is a spec file or a loaded `Spec`; ``summary`` is None while runs are missing
    (``max_tasks`` stopped early); ``local`` runs without Dask, in this process; ``gains`` a gains
    file every run uses instead of the spec's gains.

    Examples
    --------
    >>> spec, summary, stats = run_campaign("spec.toml", out="build/x", workers=2)  # doctest: +SKIP
    """
    spec = spec_path if isinstance(spec_path, Spec) else load_spec(spec_path, gains)
    check_plant(spec.plant)
    out = Path(out) if out is not None else ROOT / "build" / "campaign" / spec.name
    try:
        (out / "store").mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise UserError(f"{out}: cannot create the output folder: {err.strerror or err}") from None
    if not os.access(out, os.W_OK):
        raise UserError(f"{out}: not writable")
    tasks = make_tasks(spec)
    store = ResultStore(out / "store")
    client = cluster = None
    if not local and any(not store.has(t) for t in tasks):
        client, cluster = connect(scheduler, workers or os.cpu_count() or 1)
    try:
        rows, stats = execute(tasks, store, client, log, max_tasks)
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    if len(rows) < len(spec.runs):
        return spec, None, stats
    return spec, write_outputs(spec, rows, out), stats


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m verify.campaign", description=__doc__.splitlines()[0])
    parser.add_argument("spec", help="campaign spec (TOML), e.g. verify/campaign/specs/recovery_grid.toml")
    parser.add_argument("--scheduler", help="address of a running Dask scheduler (tcp://HOST:PORT)")
    parser.add_argument("--workers", type=int, help="worker processes of the local cluster (default: CPU count)")
    parser.add_argument("--out", type=Path, help="output folder (default build/campaign/<name>)")
    parser.add_argument("--max-tasks", type=int, help="run at most this many new tasks now (resume later)")
    parser.add_argument("--local", action="store_true", help="no Dask: run the tasks in this process")
    parser.add_argument("--gains", metavar="GAINS.json", help="run every run with the seven gains of this gains file "
                        "(instead of the spec's gains; a run is reused from the store only with the same gains)")
    args = parse_args(parser, argv)
    if args.workers is not None and args.workers < 1:
        raise UserError(f"--workers: must be >= 1, got {args.workers}")
    if args.max_tasks is not None and args.max_tasks < 0:
        raise UserError(f"--max-tasks: must be >= 0, got {args.max_tasks}")
    if args.scheduler and (args.workers or args.local):
        raise UserError("--scheduler: the scheduler's workers run the tasks; drop --workers / --local")
    spec, summary, stats = run_campaign(args.spec, args.out, args.scheduler, args.workers, args.max_tasks, args.local,
                                        gains=args.gains)
    out = args.out or ROOT / "build" / "campaign" / spec.name
    if summary is None:
        print(f"{spec.name}: {stats['submitted']} tasks run now, {stats['reused']} reused; "
              f"{stats['missing']} still to run (start again to resume). Results in {out}")
        return 0
    print(f"{spec.name}: {summary['runs']} runs, {summary['failed']} failed "
          f"({stats['submitted']} tasks run, {stats['reused']} reused, {stats['seconds']:.1f} s)")
    for m, e in list(summary["table"].items())[:SHOWN]:
        label, scale = metric_column(m, ALL_METRICS[m][0])
        print(f"  {label:<22} p50 {e['p50'] * scale:.4g}  p95 {e['p95'] * scale:.4g}  max {e['max'] * scale:.4g}"
              + (f"  non-finite {e['nonfinite']}" if e["nonfinite"] else ""))
    print(f"tables, worst cases and plots in {out} (summary.md)")
    return 0


if __name__ == "__main__":
    sys.exit(run(main))
