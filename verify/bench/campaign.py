"""Benchmark: a kinematic campaign on one vs two local Dask workers, and on a separate scheduler.

Runs ``verify/campaign/specs/robustness.toml`` (``--runs`` of its Monte-Carlo draws, default
1,000) three times into fresh folders (no results reused):

1. a `LocalCluster` with 1 worker process, 2. one with 2 worker processes (target: at least
1.6x faster than 1), 3. a ``dask scheduler`` and two ``dask worker`` processes started here as
separate programs on 127.0.0.1 (``--scheduler tcp://...``), stopped afterwards; its per-run
results must equal the local ones bit for bit.

Times are the tasks' wall time after every worker has built the laws (`runner.execute`);
cluster start-up is printed apart. Machine: this one (2 cores, shared), so figures vary with load.
"""
import argparse
import dataclasses
import os
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from common.cli import parse_args, run
from common.errors import UserError
from common.validate import option
from verify.campaign.runner import ResultStore, connect, execute, make_tasks
from verify.campaign.spec import SPEC_DIR, load_spec

ROOT = Path(__file__).resolve().parents[2]
TARGET = 1.6
"""Speed-up of 2 local workers over 1 the campaign should reach."""


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _timed(tasks, folder, client):
    rows, stats = execute(tasks, ResultStore(folder), client, log=lambda _: None)
    return rows, stats["seconds"]


def local(tasks, folder, workers):
    """(rows, task seconds, start-up seconds) on a new LocalCluster."""
    t0 = time.monotonic()
    client, cluster = connect(None, workers)
    startup = time.monotonic() - t0
    try:
        rows, seconds = _timed(tasks, folder, client)
    finally:
        client.close()
        cluster.close()
    return rows, seconds, startup


def separate(tasks, folder, workers=2):
    """(rows, task seconds, start-up seconds) on a scheduler + workers started as programs."""
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    bindir = Path(sys.executable).parent
    procs = []
    t0 = time.monotonic()
    try:
        procs.append(subprocess.Popen([str(bindir / "dask"), "scheduler", "--host", "127.0.0.1", "--port", str(port),
                                       "--no-dashboard"], cwd=ROOT, env=env,
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        for _ in range(workers):
            procs.append(subprocess.Popen([str(bindir / "dask"), "worker", address, "--nworkers", "1", "--nthreads",
                                           "1", "--no-dashboard"], cwd=ROOT, env=env,
                                          stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        from dask.distributed import Client

        deadline = time.monotonic() + 60
        client = None
        while client is None:
            try:
                client = Client(address, timeout="5s")
            except (OSError, TimeoutError):
                if time.monotonic() > deadline:
                    raise UserError(f"no scheduler at {address} after 60 s") from None
                time.sleep(0.5)
        client.wait_for_workers(workers, timeout=60)
        startup = time.monotonic() - t0
        try:
            rows, seconds = _timed(tasks, folder, client)
        finally:
            client.close()
    finally:
        for p in reversed(procs):  # only the processes started here, by their handles
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
    return rows, seconds, startup


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m verify.bench.campaign", description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=option(integer=True, low=1), default=1000,
                        help="Monte-Carlo runs of the robustness spec (default 1000)")
    parser.add_argument("--no-separate", action="store_true", help="skip the separately started scheduler")
    args = parse_args(parser, argv)
    spec = load_spec(SPEC_DIR / "robustness.toml")
    spec = dataclasses.replace(spec, runs=spec.runs[:args.runs])
    tasks = make_tasks(spec)
    print(f"campaign {spec.name}: {len(spec.runs)} runs, {len(tasks)} tasks of {spec.chunk}, kinematic plant, "
          f"{spec.runs[0].scenario.duration:g} s at {spec.runs[0].scenario.controller.rate_hz:g} Hz each", flush=True)
    results = {}
    with tempfile.TemporaryDirectory(prefix="asmc-bench-campaign-") as tmp:
        for name, fn in (("1 local worker", lambda f: local(tasks, f, 1)),
                         ("2 local workers", lambda f: local(tasks, f, 2)),
                         ("scheduler + 2 workers (tcp)", lambda f: separate(tasks, f))):
            if name.startswith("scheduler") and args.no_separate:
                continue
            print(f"  running on {name} ...", file=sys.stderr, flush=True)
            results[name] = fn(Path(tmp) / name.replace(" ", "_"))
            print(f"  {name}: tasks {results[name][1]:.1f} s, start-up {results[name][2]:.1f} s", file=sys.stderr,
                  flush=True)
    one = results["1 local worker"][1]
    ref_rows = results["2 local workers"][0]
    print("| configuration | tasks wall time (s) | runs/s | speed-up vs 1 worker | start-up (s) "
          "| results equal 2 local |")
    print("|---|---|---|---|---|---|")
    for name, (rows, seconds, startup) in results.items():
        same = "yes" if rows == ref_rows else "NO"
        print(f"| {name} | {seconds:.1f} | {len(rows) / seconds:.1f} | {one / seconds:.2f}x | {startup:.1f} | {same} |")
    ratio = one / results["2 local workers"][1]
    print(f"2 local workers vs 1: {ratio:.2f}x (target >= {TARGET}x: {'met' if ratio >= TARGET else 'missed'})")
    return 0


if __name__ == "__main__":
    sys.exit(run(main))
