"""The physics report: model checks and closed-loop runs on the MuJoCo plant, written to
``verify/physics/generated/`` (``physics.md`` and PNG figures).

Every closed-loop case (the scenario files in ``verify/physics/scenarios``, run with the shipped
gains ``ASMC_TUNED_GAINS`` from ``tuning/gains.json``) runs three ways on the physics plant:

* **uncompensated**: the controller is told sigma = i_L = i_R = 0 (the file as shipped);
* **identified**: constant (sigma, i_L, i_R) identified by `tuning.slip_identification` (the
  code behind ``tuning/identify.py``) from the uncompensated run's log after `IDENTIFY_FROM` s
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
per aid removed or changed (`AIDS_VARIANTS`), and every online run and the aids run repeat with the
previous gains (`PREVIOUS_GAINS`) as a diagnostic. The turning paths also run with a heading-dependent
sigma identified from the log, with the shipped and a halved lateral gain (`verify.physics.heading_study`).
Steady state: the last third of each 40 s run. The off-path error is the
robot's offset normal to the reference heading, e = -(X - X_d) sin theta_d + (Y - Y_d) cos theta_d.

``python -m verify.physics report [--out DIR]`` regenerates it (about 6 min on 2 cores).
"""
import sys
import time
from pathlib import Path

from common.files import write_atomic

from . import checks, heading_study
from .closed_loop import run
from .report_figures import _figures, _save
from .report_runs import (
    CASES,
    GENERATED,
    IDENTIFY_FROM,
    OPEN_LOOP_RAMPS,
    SCENARIOS,
    STIFF_TYRE,
    TIMESTEP_CHECK,
    base_scenario,
    off_path,
    open_loop_start,
    run_case,
    run_diagnostic,
    shipped_gains,
    steady,
    summary,
)
from .report_text import markdown

__all__ = ["CASES", "GENERATED", "IDENTIFY_FROM", "SCENARIOS", "base_scenario", "off_path", "shipped_gains", "steady",
           "summary", "generate"]
"""The report's names other modules and the tests use (the runs live in `verify.physics.report_runs`)."""


def _log(msg):
    print(msg, file=sys.stderr, flush=True)


def generate(outdir=GENERATED):
    """Run the model checks and every case; write ``physics.md`` and the figures to ``outdir``."""
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    t_start = time.perf_counter()
    _log("[physics] model checks ...")
    rows = checks.model_checks(lambda m: _log(f"[physics] check {m}"))
    creep = [checks.straight(v, checks.CREEP_SLOPE, checks.TIMESTEPS[0])[1] for v in checks.CREEP_SPEEDS]
    gains = shipped_gains()
    results = {}
    for n, case in enumerate(CASES):
        _log(f"[physics] case {n + 1}/{len(CASES)}: {case}")
        results[case] = run_case(case, gains, lambda m: _log(f"[physics]   {m}"))
    _log("[physics] standing start with aids, previous gains (diagnostic) ...")
    diagnostic = run_diagnostic(gains, lambda m: _log(f"[physics]   {m}"))
    diagnostic["open loop"] = {a: open_loop_start(a) for a in OPEN_LOOP_RAMPS}
    diagnostic["flat ramp"] = {label: checks.slow_start(**kw) for label, kw in (
        ("1 ms, tyre compliance 0.2 s", {}), ("0.5 ms", {"timestep": 0.0005}),
        (f"tyre compliance {STIFF_TYRE:g} s", {"tyre_compliance": STIFF_TYRE}))}
    fine = {}
    for case in TIMESTEP_CHECK:
        s = base_scenario(case, gains)
        r = run(s.with_(physics={"timestep": 0.0005}))
        fine[case] = summary(r)
        _log(f"[physics] {case} at 0.5 ms done")
    _log("[physics] sloped turns: sigma(theta) identified, the lateral gain ...")
    diagnostic["heading"] = heading_study.run_study(gains, lambda m: _log(f"[physics]   {m}"))
    figures = _figures(outdir, results, creep, diagnostic)
    heading_study.figure(diagnostic["heading"], outdir / "heading_slip.png", _save)
    figures.append("heading_slip.png")
    md = markdown(rows, results, fine, gains, figures, creep, diagnostic)
    write_atomic(outdir / "physics.md", md)
    _log(f"[physics] wrote {outdir / 'physics.md'} and {len(figures)} figures in "
         f"{time.perf_counter() - t_start:.0f} s")
    return results
