"""The record a tuning run writes: gains.json (`tuning.gains_file` format), the requirement table
beside it and the figures.

`gains_record` assembles the record from the problem, the solver runs and the exact re-evaluation;
`write_outputs` validates it and writes every file, gains.json atomically and last, so a run that
fails earlier leaves the previous file untouched. This is the only place that writes gains.json.
"""
import math

import numpy as np

from common.errors import UserError
from common.files import check_writable, write_atomic
from common.schema import parse
from derivations.estimator_numeric import DEFAULT_ESTIMATOR, EstimatorParams
from derivations.numeric import law_sha256
from derivations.symbols import GAIN_NAMES
from tuning.gains_file import tuned_for_record, tuning_files, write_tuning_files
from tuning.objective import gains_from_z
from tuning.problem import EXPONENT_EPS, SMOOTHING
from tuning.reevaluation import targets
from tuning.settings import rel

WHEEL_LIMIT_HANDLING = ("smooth_penalty: the plant's common-factor saturation is modelled (smoothed) in the "
                        "loop, and the commanded excess over the limit is penalised (weight 'excess')")
SINGULAR_HANDLING = ("constraint: per scenario, a smooth lower bound (soft-min) of 1 + c X_e over the run "
                     ">= den_min; 1/(1 + c X_e) is regularised in the tuning copy only")


def check_outputs(settings):
    """Refuse, before any work, a gains file, requirement table or figure folder that cannot be written."""
    check_writable(settings.out_path())
    if settings.objective == "requirements":
        check_writable(settings.table_path())
    if not settings.no_figures:
        check_writable(settings.figures_path() / "cost_convergence.png")


def estimator_record(names, start, tuned, settings, base):
    """The ``estimator`` entry of gains.json: every parameter of the online estimator codegen writes
    as ASMC_TUNED_ESTIMATOR_PARAMS (``base`` with the tuned ``names`` replaced), which were tuned,
    their bounds and start."""
    params = parse(EstimatorParams, {**base.as_dict(), **(tuned or {})}, "tuned estimator parameters")
    bounds = {"lambda_sigma": list(settings.lambda_sigma), "lambda_p": list(settings.lambda_p)}
    return {"params": params.as_dict(), "tuned": list(names), "start": {n: start[n] for n in names},
            "bounds": {n: bounds[n] for n in names},
            "source": ("tuned with the gains on the online tuning scenarios" if names else
                       "not tuned (no online tuning scenario, or --fixed-estimator): " +
                       ("the first online scenario's estimate.online" if base != DEFAULT_ESTIMATOR
                        else "derivations.estimator_numeric.DEFAULT_ESTIMATOR"))}


def _mean(values):
    return float(np.mean(values)) if values else math.nan


def gains_record(problem, tuned, est_after, best, results, model_cost_start, evaluation, found=None):
    """gains.json's content: the tuned gains and law, the solver runs, the settings, the exact
    re-evaluation (``evaluation``, `tuning.reevaluation.ReEvaluation`) and, for a requirement search
    (``found``, `tuning.requirement_search.requirement_search`), its requirement entries."""
    s = problem.settings
    tune_paths, heldout_paths, target_paths = problem.files
    ev = evaluation
    result = {
        "law": s.variant,
        "reaching": s.reaching,
        "law_sha256": law_sha256(s.variant, s.reaching),
        "gains": tuned.as_dict(),
        "start_gains": problem.first.as_dict(),
        "estimator": estimator_record(problem.est_names, problem.est_start.as_dict(), est_after, s, problem.est_base),
        "wheel_speed_limit_handling": WHEEL_LIMIT_HANDLING,
        "singular_set_handling": SINGULAR_HANDLING,
        "solver": {"name": "ipopt", "hessian": "exact", "status": best["status"],
                   "iterations": best["iterations"], "model_cost": best["cost"],
                   "model_cost_start": model_cost_start,
                   "starts": [{"status": r["status"], "model_cost": r["cost"], "iterations": r["iterations"],
                               "start": dict(zip(GAIN_NAMES, gains_from_z(r["start"]).tolist())),
                               "gains": dict(zip(GAIN_NAMES, gains_from_z(r["z"]).tolist()))} for r in results]},
        "scenario_set": [x.name for x in problem.tune_full],
        "heldout_set": [x.name for x in problem.heldout],
        "weights": problem.weights.as_dict(),
        "settings": {"quick": s.quick, "starts": s.starts, "seed": s.seed, "max_iter": s.max_iter, "tol": s.tol,
                     "tuning_substeps": s.substeps, "horizon": s.horizon, "den_min": s.den_min,
                     "smoothing": {"abs_eps": SMOOTHING.abs_eps, "den_eps": SMOOTHING.den_eps,
                                   "sat_eps": SMOOTHING.sat_eps},
                     "bounds": {"gain_min": s.gain_min, "gain_max": s.gain_max, "c_min": s.c_min,
                                "c_max": s.c_max, "alpha_min": 1 + EXPONENT_EPS, "alpha_max": s.alpha_max,
                                "beta_min": EXPONENT_EPS, "beta_max": 1 - EXPONENT_EPS},
                     "scenario_files": [rel(p) for p in tune_paths],
                     "heldout_files": [rel(p) for p in heldout_paths],
                     "target_files": [rel(p) for p in target_paths]},
        "cost_exact": {"before": _mean([m["cost"] for m in ev.before.values()]),
                       "after": _mean([m["cost"] for m in ev.after.values()]),
                       "heldout_before": _mean([m["cost"] for m in ev.heldout_before.values()]),
                       "heldout_after": _mean([m["cost"] for m in ev.heldout_after.values()])},
        "scenarios": {n: {"before": ev.before[n], "after": ev.after[n]} for n in ev.before},
        "heldout": {n: {"before": ev.heldout_before[n], "after": ev.heldout_after[n]} for n in ev.heldout_before},
        "targets": targets(ev.targets_before, ev.targets_after),
        "tuned_for": tuned_for_record(problem.tune_full, [rel(p) for p in tune_paths]),
    }
    if found:
        result.update(found["record"])
        result["solver"]["name"] = "latin hypercube + ipopt (minimax of normalised requirements)"
        result["solver"]["hessian"] = "limited-memory"
    return result


def write_or_fail(path, data):
    """`common.files.write_atomic`, with an OS failure as a one-line `UserError`."""
    try:
        write_atomic(path, data)
    except OSError as err:
        raise UserError(f"{path}: cannot write: {err.strerror or err}") from None


def write_outputs(settings, result, results, evaluation, table_text=None):
    """Validate the record, draw the figures, write the requirement table (``table_text``) and, last,
    the gains file and its tuning record; `UserError` (the previous files untouched) if the record is not a
    valid one."""
    from tuning.plots import plot_convergence, plot_tracking

    out = settings.out_path()
    files = tuning_files(result, out)  # the gains file and its tuning record, validated
    if not settings.no_figures:
        figures = settings.figures_path()
        plot_convergence(results, figures / "cost_convergence.png")
        ev = evaluation  # the target runs when there are any, else your own tuning scenarios
        plot_tracking(*((ev.target_runs_before, ev.target_runs_after) if ev.target_runs_after else
                        (ev.runs_before, ev.runs_after)), figures / "tracking.png")
    if table_text is not None:
        write_or_fail(settings.table_path(), table_text)
    write_tuning_files(files)  # last: nothing before this touched the previous files
