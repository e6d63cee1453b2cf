"""Run a campaign's runs as Dask tasks, keep every finished task in a results store, resume.

A Dask task is a chunk of consecutive runs (``chunk`` in the spec) simulated together by the
plant (`PLANT_RUNNERS`): the kinematic plant vectorises a chunk into one batch. Chunks are cut
from the run list in order, so a task's content, and so its hash, depend only on the spec;
the scheduler (a `LocalCluster`, or any ``tcp://`` scheduler) only decides where it runs.

The store (`ResultStore`) is a folder with one JSON file per finished task, named by the
task's hash and written atomically by the client as each task completes: an interrupted
campaign, restarted, loads what is there and submits only the missing tasks. A recording task
(a plan's, `verify.campaign.plan`) keeps its runs' signals and logs (``<task hash>.npz``) instead
of their metrics.
"""
import hashlib
import importlib.util
import io
import json
import math
import sys
import time
import tomllib
from pathlib import Path

import numpy as np

from common.errors import UserError
from common.files import write_atomic
from verify.sim.metrics import batch_metrics, position_error
from verify.sim.scenario import dump_scenario, parse_scenario

STORE_VERSION = 1
"""Bumped when what a task computes changes, so old results are not reused."""
NEAR_THRESHOLD = 0.5
"""1 + c X_e below this counts as near the singular set (for ``max_dwheel_near``)."""


def run_hash(plant, scenario_text):
    """SHA-256 of what decides a run's result: the plant, the scenario text, the store version.

    Examples
    --------
    >>> run_hash("kinematic", "name = 'a'") == run_hash("kinematic", "name = 'a'") != run_hash("physics", "name = 'a'")
    True
    """
    return hashlib.sha256(f"{STORE_VERSION}\n{plant}\n{scenario_text}".encode()).hexdigest()


class Task:
    """A chunk of runs: their indices, scenario texts and the task hash.

    ``record``: the task keeps every signal of its runs and the physics plant's per-period log
    (`record_runs`, a report's figures), not only their metrics."""

    def __init__(self, plant, runs, record=False):
        self.plant = plant
        self.record = record
        self.indices = [r.index for r in runs]
        self.texts = [dump_scenario(r.scenario) for r in runs]
        self.run_hashes = [run_hash(plant, t) for t in self.texts]
        self.hash = hashlib.sha256(("record\n" if record else "").encode() + "\n".join(self.run_hashes).encode()
                                   ).hexdigest()


def make_tasks(spec):
    """The spec's runs cut into `Task` s of ``spec.chunk`` runs, in run order."""
    return [Task(spec.plant, spec.runs[i:i + spec.chunk]) for i in range(0, len(spec.runs), spec.chunk)]


# ------------------------------------------------------------------------------ on the worker
def extra_metrics(batch):
    """The campaign's metrics beyond `verify.sim.metrics.METRICS`, each an (N,) array."""
    e = position_error(batch)
    wheel = batch.wheel_radius[:, None] * np.stack([batch.wl, batch.wr])  # (2, N, n_t)
    gains = np.array([s.controller.gains.c for s in batch.scenarios])[:, None]
    est = np.nan_to_num(batch.sigma_est)
    dx, dy = batch.xd - batch.x, batch.yd - batch.y
    xe = (np.cos(batch.theta) + est * np.sin(batch.theta)) * dx + (np.sin(batch.theta) - est * np.cos(batch.theta)) * dy
    near = (1 + gains * xe) < NEAR_THRESHOLD
    near_step = near[:, 1:] | near[:, :-1]
    dwheel = np.max(np.abs(np.diff(wheel, axis=-1)), axis=0)
    n = len(batch)
    zeros = np.zeros((n, 1), dtype=bool)
    return {
        "recovering_steps": np.sum(batch.recovering if batch.recovering is not None else zeros, axis=-1).astype(float),
        "ramped_steps": np.sum(batch.ramped if batch.ramped is not None else zeros, axis=-1).astype(float),
        "max_spin": np.max(batch.spin, axis=-1),
        "max_dv": np.max(np.abs(np.diff(batch.v, axis=-1)), axis=-1),
        "max_dw": np.max(np.abs(np.diff(batch.w, axis=-1)), axis=-1),
        "max_dwheel_near": np.max(np.where(near_step, dwheel, 0.0), axis=-1),
        "final_err": e[:, -1],
        "max_off_path": np.max(e, axis=-1),
    }


def run_kinematic(texts):
    """Metrics (list of dicts) of scenario texts on the kinematic plant (`verify.sim.simulate`)."""
    from verify.sim.simulate import simulate

    scenarios = [parse_scenario(tomllib.loads(t)) for t in texts]
    out, cache = [], {}
    for batch, j in simulate(scenarios):
        if id(batch) not in cache:
            cache[id(batch)] = {**batch_metrics(batch), **extra_metrics(batch)}
        out.append({k: float(v[j]) for k, v in cache[id(batch)].items()})
    return out


def run_physics(texts):
    """Metrics of scenario texts on the physics plant: the dispatch point for `verify.physics`.

    ``verify.physics.run(scenario)`` closes the loop with the generated C on MuJoCo and
    returns a `verify.sim.simulate.BatchResult`, so the metrics are computed exactly as for
    the kinematic plant (signals the physics run does not record, such as the recovery blend,
    come back as zeros).
    """
    from verify import physics

    out = []
    for text in texts:
        table = tomllib.loads(text)
        table["plant"] = "physics"
        batch = physics.run(parse_scenario(table))
        metrics = {**batch_metrics(batch), **extra_metrics(batch)}
        out.append({k: float(v[0]) for k, v in metrics.items()})
    return out


PLANT_RUNNERS = {"kinematic": run_kinematic, "physics": run_physics}


def record_runs(plant, texts):
    """Every array of each run: ``t``, the `BatchResult` fields, ``signal.NAME`` and (physics) ``log.NAME``
    (`verify.physics.closed_loop.run`'s log); `unpack_record` turns one back into (result, log)."""
    from verify.sim.simulate import simulate

    out = []
    for text in texts:
        scenario = parse_scenario(tomllib.loads(text))
        log = {}
        if plant == "physics":
            from verify import physics

            batch = physics.run(scenario, log=log)
        else:
            [(batch, _)] = simulate([scenario])
        row = {"t": batch.t, "singular": batch.singular, "saturated": batch.saturated,
               "wheel_radius": batch.wheel_radius}
        row.update({k: getattr(batch, k) for k in ("recovering", "ramped", "gains") if getattr(batch, k) is not None})
        row.update({f"signal.{k}": v for k, v in batch.signals.items()})
        row.update({f"log.{k}": np.asarray(v) for k, v in log.items()})
        out.append(row)
    return out


def unpack_record(row, scenario):
    """(`verify.sim.simulate.BatchResult`, log dict) of one row of `record_runs`."""
    from verify.sim.simulate import BatchResult

    signals = {k.partition(".")[2]: v for k, v in row.items() if k.startswith("signal.")}
    log = {k.partition(".")[2]: v for k, v in row.items() if k.startswith("log.")}
    batch = BatchResult([scenario], row["t"], signals, row["singular"], row["saturated"], row["wheel_radius"],
                        row.get("recovering"), row.get("ramped"), row.get("gains"))
    return batch, log


def check_plant(plant):
    """`UserError` unless the plant's runner can be used on this checkout."""
    if plant == "physics" and importlib.util.find_spec("verify.physics") is None:
        raise UserError("plant = physics: verify.physics is not in this checkout (use plant = kinematic)")
    if plant == "physics":
        from verify import physics

        if not hasattr(physics, "run"):
            raise UserError("plant = physics: verify.physics has no run(scenario) entry point")
        if importlib.util.find_spec("mujoco") is None:
            raise UserError("plant = physics: mujoco is not installed (pip install -e '.[physics]')")


def run_task(plant, texts, record=False):
    """What a Dask worker runs: the metrics of one task's runs (plain floats, JSON-ready), or with
    ``record`` their arrays (`record_runs`)."""
    if record:
        return record_runs(plant, texts)
    rows = PLANT_RUNNERS[plant](texts)
    return [{k: (v if math.isfinite(v) else str(v)) for k, v in row.items()} for row in rows]


# ------------------------------------------------------------------------------ on the client
class ResultStore:
    """Finished tasks in ``folder/<task hash>.json`` ({"runs": {run hash: metrics}}), atomic writes; a
    recording task's arrays in ``folder/<task hash>.npz`` (``<j>/<name>``: run j of the task)."""

    def __init__(self, folder):
        self.folder = Path(folder)

    def path(self, task):
        return self.folder / f"{task.hash}.{'npz' if task.record else 'json'}"

    def has(self, task):
        return self.path(task).is_file()

    def load(self, task):
        if task.record:
            try:
                with np.load(self.path(task)) as z:
                    arrays = {name: z[name] for name in z.files}
            except (OSError, ValueError, KeyError):
                return None
            rows = [{k.partition("/")[2]: v for k, v in arrays.items() if k.partition("/")[0] == str(j)}
                    for j in range(len(task.indices))]
            return rows if all(rows) else None
        try:
            data = json.loads(self.path(task).read_text(encoding="utf-8"))
            rows = [data["runs"][h] for h in task.run_hashes]
        except (OSError, ValueError, KeyError):
            return None  # unreadable or foreign: computed again
        return [{k: float(v) for k, v in row.items()} for row in rows]

    def save(self, task, rows):
        if task.record:
            buf = io.BytesIO()
            np.savez_compressed(buf, **{f"{j}/{k}": v for j, row in enumerate(rows) for k, v in row.items()})
            content = buf.getvalue()
        else:
            content = json.dumps({"version": STORE_VERSION, "plant": task.plant, "indices": task.indices,
                                  "runs": dict(zip(task.run_hashes, rows))}, sort_keys=True) + "\n"
        try:
            write_atomic(self.path(task), content)
        except OSError as err:
            raise UserError(f"{self.path(task)}: cannot write: {err.strerror or err}") from None


def _progress(done, total, runs_done, runs_total, start, log):
    elapsed = time.monotonic() - start
    rate = runs_done / elapsed if elapsed > 0 else 0.0
    eta = (runs_total - runs_done) / rate if rate > 0 else math.inf
    log(f"[campaign] {done}/{total} tasks, {runs_done}/{runs_total} runs, {elapsed:.0f} s"
        + (f", about {eta:.0f} s left" if math.isfinite(eta) else ""))


def connect(scheduler=None, workers=2):
    """A Dask client: on ``scheduler`` (``tcp://HOST:PORT``) or on a new `LocalCluster`.

    The local cluster has ``workers`` single-threaded worker processes (the simulation is a
    Python loop over time steps: threads would share one interpreter lock). Returns
    (client, cluster or None); close both when done.
    """
    import logging

    from dask.distributed import Client, LocalCluster

    if scheduler:
        if not scheduler.startswith(("tcp://", "tls://", "inproc://", "ws://")):
            raise UserError(f"--scheduler: expected an address such as tcp://127.0.0.1:8786, got {scheduler!r}")
        try:
            return Client(scheduler, timeout="10s"), None
        except (OSError, TimeoutError) as err:
            raise UserError(f"--scheduler {scheduler}: cannot connect: {err}") from None
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                           silence_logs=logging.ERROR)
    return Client(cluster), cluster


def warm_up():
    """Build the lambdified laws once in this process (what every worker's first task would do)."""
    from derivations import numeric

    numeric.control_function("exact", "tanh")
    numeric.recovery_function("exact", "tanh")
    numeric.kanayama_function()
    return True


def execute(tasks, store, client, log=None, max_tasks=None):
    """Run every task the store does not hold yet on ``client``; returns (rows by run index, stats).

    Parameters
    ----------
    tasks : list of Task
    store : ResultStore
    client : dask.distributed.Client or None
        None runs the tasks in this process (no Dask), in order.
    log : callable, optional
        Progress lines (stderr by default).
    max_tasks : int, optional
        Submit at most this many new tasks, then stop (what an interruption leaves behind).

    Returns
    -------
    rows : dict
        Run index -> metrics, for every finished run.
    stats : dict
        ``submitted``, ``reused``, ``missing`` task counts and ``seconds`` (wall time of the
        tasks, after every worker has built the laws).
    """
    log = log or (lambda line: print(line, file=sys.stderr, flush=True))
    rows, todo = {}, []
    for task in tasks:
        got = store.load(task) if store.has(task) else None
        if got is None:
            todo.append(task)
        else:
            rows.update(zip(task.indices, got))
    reused = len(tasks) - len(todo)
    if max_tasks is not None:
        todo = todo[:max_tasks]
    runs_total = sum(len(t.indices) for t in tasks)
    if client is not None and todo:
        client.run(warm_up)  # every worker builds the laws before the clock starts
    start = time.monotonic()
    log(f"[campaign] {len(tasks)} tasks ({runs_total} runs): {reused} already in {store.folder}, {len(todo)} to run")
    done = reused
    last = 0.0

    def finish(task, result):
        nonlocal done, last
        rows_f = result if task.record else [{k: float(v) for k, v in r.items()} for r in result]
        store.save(task, result)
        rows.update(zip(task.indices, rows_f))
        done += 1
        now = time.monotonic()
        if now - last > 2.0 or done == len(tasks):
            _progress(done, len(tasks), len(rows), runs_total, start, log)
            last = now

    if client is None:
        for task in todo:
            finish(task, run_task(task.plant, task.texts, task.record))
    elif todo:
        from dask.distributed import as_completed

        futures = {client.submit(run_task, t.plant, t.texts, t.record, key=f"campaign-{t.hash}", pure=False): t
                   for t in todo}
        for future in as_completed(futures):
            finish(futures[future], future.result())
    stats = {"submitted": len(todo), "reused": reused, "missing": len(tasks) - reused - len(todo),
             "seconds": time.monotonic() - start}
    return rows, stats
