"""One tuning run, from `tuning.settings.TuningSettings` to the files it writes and the summary it prints.

The steps, each in its own module: check the settings and that every output can be written; load the
problem (`tuning.problem`); with ``--reaching all`` compare the reaching laws
(`tuning.requirement_search.compare_reaching`); build the CasADi loop; search on requirements
(`tuning.requirement_search`) or minimise the weighted sum (`tuning.ipopt.solve`); re-evaluate on
the exact law (`tuning.reevaluation`); write the record (`tuning.record`); print the summary
(`tuning.summary`). Progress goes to stderr (none with ``quiet``), the summary to stdout.
"""
import math
import sys
import time

import numpy as np

from common.errors import UserError
from derivations.gains import Gains
from tuning import ipopt
from tuning.objective import gains_from_z
from tuning.problem import check_settings, load_problem
from tuning.record import check_outputs, gains_record, write_outputs
from tuning.reevaluation import reevaluate
from tuning.requirement_search import compare_reaching, requirement_search
from tuning.summary import reaching_table, requirement_markdown, requirement_summary, run_summary


def progress_log(quiet):
    """The progress printer: lines on stderr, or nothing with ``quiet``."""
    return (lambda *a: None) if quiet else (lambda *a: print(*a, file=sys.stderr, flush=True))


def run_tuning(settings):
    """Tune as ``settings`` say; write gains.json (last) and the files beside it; print the summary.
    Returns 0; bad settings, files or a failed solve raise `UserError` with the previous gains file
    untouched."""
    t_start = time.perf_counter()
    settings = settings.resolved()
    check_settings(settings)
    check_outputs(settings)
    out = settings.out_path()
    problem = load_problem(settings)
    log = progress_log(settings.quiet)
    statuses = []  # every IPOPT run's return status: one summary line at the end
    comparison = None
    reaching = settings.reaching
    if reaching == "all":
        requirements, comparison = compare_reaching(problem, log, statuses)
        print(reaching_table(requirements, comparison))
        reaching = min(comparison, key=lambda k: comparison[k]["score"])
        log(f"reaching-law comparison: {reaching} scores best; tuning it in full")
    problem = problem.with_law(reaching)
    s = problem.settings
    on_requirements = s.objective == "requirements"
    log(f"building the CasADi closed loop: {len(problem.tune)} scenarios, law {s.variant}/{s.reaching}, "
        f"{s.substeps} RK4 substeps")
    objective, starts = problem.objective()
    t_build = time.perf_counter() - t_start
    log(f"  built in {t_build:.1f} s" + ("" if on_requirements else
                                          f"; IPOPT (exact Hessian) from {len(starts)} starts"))
    if on_requirements:
        found = requirement_search(problem, log, None if s.no_figures else s.figures_path() / "pareto.png",
                                   statuses)
        if comparison:
            found["record"]["reaching_comparison"] = comparison
        results = found["results"]
        best = found["best"]
    else:
        found = None
        results = ipopt.solve(objective, starts, problem.lower, problem.upper, s.den_min, s.max_iter, s.tol,
                              s.quiet, s.max_seconds, statuses)
        best = ipopt.best_start(results, objective, s.den_min)
        if best is None:
            raise UserError(f"IPOPT failed from every start ({', '.join(sorted({r['status'] for r in results}))}); "
                            f"{out} left unchanged")
    t_solve = time.perf_counter() - t_start - t_build
    tuned = Gains(*[float(v) for v in gains_from_z(best["z"])])
    est_after = found["estimator"] if found else None
    try:
        tuned.check("tuned gains")
    except UserError as err:
        raise UserError(f"{err}; {out} left unchanged") from None
    model_cost_start = float(objective(starts[0])[0])
    comps_model = np.array(objective(best["z"])[2])
    model_costs = None if s.horizon is not None else {
        x.name: float(problem.weights.vector() @ comps_model[:, j]) for j, x in enumerate(problem.tune_full)}

    log("re-evaluating on the exact, unsmoothed law (verify.sim.simulate)")
    evaluation = reevaluate(problem, tuned, est_after, model_costs)
    if not all(math.isfinite(m["cost"]) for m in evaluation.after.values()):
        raise UserError(f"the tuned gains give a non-finite exact cost; {out} left unchanged")
    t_total = time.perf_counter() - t_start

    result = gains_record(problem, tuned, est_after, best, results, model_cost_start, evaluation, found)
    table_text = requirement_markdown(result) if found else None
    write_outputs(s, result, results, evaluation, table_text)

    line = ipopt.status_line(statuses, s.max_iter, "polish" if on_requirements else "start")
    if line and len(statuses) > len(results):  # the table lists the final search's polishes only
        line += " (every polish of the run: the reaching-law comparison and the sweep included)"
    print(run_summary(result, results, (t_build, t_solve, t_total), out, line))
    if table_text is not None:
        print(requirement_summary(result, s.table_path()))
    return 0
