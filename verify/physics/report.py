"""The physics report: model checks and closed-loop runs on the MuJoCo plant, written to
``verify/physics/generated/`` (``physics.md`` and PNG figures).

Every closed-loop case (the scenario files in ``verify/physics/scenarios``, run with the shipped
gains ``ASMC_TUNED_GAINS`` from ``tuning/gains.json``) runs three ways on the physics plant:

* **uncompensated**: the controller is told sigma = i_L = i_R = 0 (the file as shipped);
* **identified**: constant (sigma, i_L, i_R) identified by `tuning.slip_identification` (the
  code behind ``tuning/identify.py``) from the uncompensated run's log after the start
  (pose measured at the controller ticks, commanded wheel speeds), then told to the controller;
* **known sigma**: the ``oracle`` estimate, the sigma measured on the plant over the previous
  period (low-pass filtered), as if a perfect estimator existed (i_L = i_R = 0: a measured
  longitudinal slip fed back drifts, see `verify.physics.closed_loop`);
* **online**: the case's ``*_online.toml`` file: the generated C estimator (``asmc_estimator_update``)
  running in the loop, sigma not given; the file believes the skid-steer's effective track
  (``estimate.icr_expansion = 2``, the model check's 2.0 m), holds the i prior (``P0_p`` tiny,
  ``lambda_p = 1``) and uses the recovery blend (``asmc_control_recover``); **online, b = 1 m**:
  the same with the geometric track believed; **online, hard stop**: with ``asmc_control``;

once on the paper's kinematic plant (`verify.sim.simulate`) with the identified constant
slip as its true slip and no compensation: what the project's own model predicts for the
uncompensated run; and once on the physics plant with the naive baseline, Kanayama's tracker
(`verify.sim.kanayama`, default gains, no slip model): a miss both share is the plant's, not
the sliding-mode law's. The standing start also runs with its start-up aids (``standing_start_15deg_mu04_aids.toml``:
soft-start reference, ``asmc_turn_limit``, ``asmc_ramp``, ``asmc_control_recover``, online estimate), once
per aid removed or changed, and every online run and the aids run repeat with the
previous gains (``previous_gains.json``) as a diagnostic. The turning paths also run with a heading-dependent
sigma identified from the log, with the shipped and a halved lateral gain (`verify.physics.heading_study`).
Steady state: the last third of each 40 s run. The off-path error is the
robot's offset normal to the reference heading, e = -(X - X_d) sin theta_d + (Y - Y_d) cos theta_d.

The runs are data: ``verify/physics/report.toml``, a ``kind = "plan"`` campaign spec (cases x gains x
variants), run on the campaign runner (`verify.campaign.plan.run_plan`: a result store that resumes, Dask
workers if asked). The prose is ``templates/physics.md.j2``; `verify.physics.report_context` computes its numbers.

``python -m verify.physics report [--out DIR] [--store DIR] [--workers N]`` regenerates it (about 6 min on 2 cores).
"""
import sys
import tempfile
import time
from pathlib import Path

from common.files import save_png, write_atomic
from common.templates import render
from verify.campaign.plan import load_plan, run_plan
from verify.campaign.runner import ResultStore, connect

from . import checks, heading_study
from .report_context import SCALED, context
from .report_figures import figures
from .report_runs import (
    GENERATED,
    OPEN_LOOP_RAMPS,
    PLAN,
    SCENARIOS,
    base_scenario,
    off_path,
    open_loop_start,
    shipped_gains,
    steady,
    summary,
)

__all__ = ["GENERATED", "PLAN", "SCENARIOS", "base_scenario", "off_path", "shipped_gains", "steady", "summary",
           "generate"]
"""The report's names other modules and the tests use (the run helpers live in `verify.physics.report_runs`)."""
TEMPLATES = Path(__file__).resolve().parent / "templates"


def _log(msg):
    print(msg, file=sys.stderr, flush=True)


def _runs(plan, store, workers):
    """The plan's runs: on a local Dask cluster of ``workers`` processes, or in this process (None)."""
    client = cluster = None
    if workers:
        client, cluster = connect(None, workers)
    try:
        with tempfile.TemporaryDirectory() as tmp:  # no store given: a fresh one, every run computed
            folder = Path(store) if store is not None else Path(tmp)
            folder.mkdir(parents=True, exist_ok=True)
            return run_plan(plan, ResultStore(folder), client, lambda m: _log(f"[physics] {m}"))
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()


def generate(outdir=GENERATED, store=None, workers=None):
    """Run the model checks and the plan's runs; write ``physics.md`` and the figures to ``outdir``.

    ``store``: a folder that keeps every finished run (a second call reuses them); ``workers``: run on a
    local Dask cluster of that many processes."""
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    t_start = time.perf_counter()
    plan = load_plan(PLAN)
    _log("[physics] model checks ...")
    rows = checks.model_checks(lambda m: _log(f"[physics] check {m}"))
    creep = [checks.straight(v, checks.CREEP_SLOPE, checks.TIMESTEPS[0])[1] for v in checks.CREEP_SPEEDS]
    open_loop = {a: open_loop_start(a) for a in OPEN_LOOP_RAMPS}
    stiff = plan.plan.variants["aids, stiff tyre"].set["physics"]["tyre_compliance"]
    flat_ramp = {label: checks.slow_start(**kw) for label, kw in (
        ("1 ms, tyre compliance 0.2 s", {}), ("0.5 ms", {"timestep": 0.0005}),
        (f"tyre compliance {stiff:g} s", {"tyre_compliance": stiff}))}
    _log(f"[physics] {len(plan.keys())} closed-loop runs of {PLAN.name} ...")
    runs, slips = _runs(plan, store, workers)
    names = figures(outdir, plan, runs, creep)
    ctx = context(plan, runs, slips, rows, creep, open_loop, flat_ramp, plan.gains("shipped"), plan.gains("previous"))
    circle = ctx["heading"]["circle"]
    long = {label: runs[(circle, g, "sigma(theta) identified, 70 s")].result
            for label, g in (("shipped", "shipped"), ("scaled", SCALED))}
    heading_study.figure(long, ctx["heading"]["sweep"], ctx["heading"]["scale"], outdir / "heading_slip.png", save_png)
    names.append("heading_slip.png")
    write_atomic(outdir / "physics.md", render(TEMPLATES, "physics.md.j2", ctx))
    _log(f"[physics] wrote {outdir / 'physics.md'} and {len(names)} figures in "
         f"{time.perf_counter() - t_start:.0f} s")
    return runs
