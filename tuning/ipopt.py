"""IPOPT as the tuner runs it: the shared options, the weighted-sum solve from several starts, and
what the runs' return statuses add up to.

`solve` minimises the weighted objective of `tuning.objective.build_objective` (``--objective
weights``; exact Hessian, live progress on stderr). The requirement search's polish
(`tuning.search.polish`) takes its options from `options` too. Every run's return status can be
collected in a list (``statuses``), which `status_line` turns into the one line the summary prints
(for example how many runs stopped at the iteration limit) instead of a status per run.
"""
import math
import sys
import time
from collections import Counter

import numpy as np

from common.errors import UserError

ITERATION_LIMIT = "Maximum_Iterations_Exceeded"
SUCCESS = ("Solve_Succeeded", "Solved_To_Acceptable_Level")
USABLE = SUCCESS + (ITERATION_LIMIT,)
"""A start that ran out of iterations still counts if it is feasible and better than where it began."""
OUTCOMES = {"Solve_Succeeded": "converged", "Solved_To_Acceptable_Level": "converged to the acceptable level",
            ITERATION_LIMIT: "stopped at the iteration limit", "Maximum_WallTime_Exceeded":
            "stopped at the wall-time limit (--max-seconds)"}
"""IPOPT's return statuses in the summary's words; any other status is printed as it is."""


def options(max_iter, tol, hessian, max_seconds=None, **extra):
    """nlpsol options: IPOPT silent (its banner and per-run messages off; a failed run is a status,
    not an exception), ``hessian`` "exact" or "limited-memory", a wall-time limit per run if given.

    Examples
    --------
    >>> o = options(60, 1e-6, "limited-memory", max_seconds=5)
    >>> o["ipopt.max_iter"], o["ipopt.print_level"], o["ipopt.max_wall_time"], o["error_on_fail"]
    (60, 0, 5.0, False)
    """
    opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes", "ipopt.max_iter": max_iter,
            "ipopt.tol": tol, "ipopt.hessian_approximation": hessian, "error_on_fail": False, **extra}
    if max_seconds:
        opts["ipopt.max_wall_time"] = float(max_seconds)
    return opts


def status_line(statuses, max_iter, noun="run"):
    """One line saying how the IPOPT runs of a tuning ended (``None`` without any run).

    ``max_iter`` is the ``--max-iter`` the runs had; ``noun`` what a run is ("start", "polish").

    Examples
    --------
    >>> status_line(["Maximum_Iterations_Exceeded", "Solve_Succeeded", "Maximum_Iterations_Exceeded"], 60, "polish")
    'IPOPT, 3 polishes: 2 stopped at the iteration limit (--max-iter 60), 1 converged'
    >>> status_line([], 60) is None
    True
    """
    if not statuses:
        return None
    counts = Counter(OUTCOMES.get(s, s) for s in statuses)
    parts = [f"{n} {outcome}" + (f" (--max-iter {max_iter})" if outcome == OUTCOMES[ITERATION_LIMIT] else "")
             for outcome, n in counts.most_common()]
    plural = noun + ("es" if noun.endswith("sh") else "s") if len(statuses) != 1 else noun
    return f"IPOPT, {len(statuses)} {plural}: " + ", ".join(parts)


class _Progress:
    """Live progress lines: start, iteration, cost, constraint violation, elapsed."""

    def __init__(self, quiet, den_min):
        self.quiet, self.den_min = quiet, den_min
        self.t0 = time.perf_counter()
        self.history = []
        self.label = ""

    def __call__(self, f, g):
        viol = float(np.max(np.maximum(self.den_min - g, 0.0), initial=0.0))
        it = len(self.history)
        elapsed = time.perf_counter() - self.t0
        self.history.append((it, f, viol, elapsed))
        if not self.quiet:
            print(f"  {self.label} iter {it:3d}  cost {f:.6e}  singular-set constraint violation {viol:.1e}  "
                  f"elapsed {elapsed:6.1f} s",
                  file=sys.stderr, flush=True)


def _callback(nx, ng, report):
    import casadi as ca

    class IterationCallback(ca.Callback):
        """IPOPT's per-iteration hook (CasADi ``iteration_callback``)."""

        def __init__(self):
            ca.Callback.__init__(self)
            self.construct("progress", {})

        def get_n_in(self):
            return ca.nlpsol_n_out()

        def get_n_out(self):
            return 1

        def get_name_in(self, i):
            return ca.nlpsol_out(i)

        def get_name_out(self, i):
            return "ret"

        def get_sparsity_in(self, i):
            name = ca.nlpsol_out(i)
            if name == "f":
                return ca.Sparsity.scalar()
            if name in ("x", "lam_x"):
                return ca.Sparsity.dense(nx)
            if name in ("g", "lam_g"):
                return ca.Sparsity.dense(ng)
            return ca.Sparsity(0, 0)

        def eval(self, arg):
            report(float(arg[1]), np.array(arg[2], dtype=float).ravel())
            return [0]

    return IterationCallback()


def solve(objective, starts, lower, upper, den_min, max_iter, tol, quiet, max_seconds=None, statuses=None):
    """Run IPOPT from every start. Returns a list of dicts (status, z, cost, iterations, history,
    seconds, setup_seconds: building the solver, i.e. its derivatives, once for all starts).

    The objective is scaled by 1 / J(first start), so IPOPT's tolerance is relative. Each run's
    return status is appended to ``statuses`` when given (`status_line`).
    """
    import casadi as ca

    j0 = float(objective(starts[0])[0])
    if not math.isfinite(j0) or j0 <= 0:
        raise UserError(f"the objective at the first starting point is {j0}; check the scenarios and start gains")
    z = ca.MX.sym("z", 7)
    J, g, _ = objective(z)
    ng = g.shape[0]
    results = []
    progress = _Progress(quiet, den_min)
    cb = _callback(7, ng, progress)
    opts = options(max_iter, tol, "exact", max_seconds,
                   **{"ipopt.obj_scaling_factor": 1.0 / j0, "iteration_callback": cb})
    t_setup = time.perf_counter()
    solver = ca.nlpsol("tuning", "ipopt", {"x": z, "f": J, "g": g}, opts)
    t_setup = time.perf_counter() - t_setup
    for n, z0 in enumerate(starts):
        progress.label = f"start {n + 1}/{len(starts)}"
        progress.history = []
        t0 = time.perf_counter()
        try:
            sol = solver(x0=z0, lbx=lower, ubx=upper, lbg=den_min, ubg=np.inf)
        except RuntimeError as err:  # an evaluation error IPOPT could not recover from
            results.append({"status": f"error: {str(err).splitlines()[0]}", "z": z0, "cost": math.inf,
                            "iterations": 0, "history": list(progress.history),
                            "seconds": time.perf_counter() - t0, "start": z0, "setup_seconds": t_setup})
        else:
            stats = solver.stats()
            zs = np.array(sol["x"], dtype=float).ravel()
            results.append({"status": stats["return_status"], "z": zs, "cost": float(sol["f"]),
                            "iterations": int(stats["iter_count"]), "history": list(progress.history),
                            "seconds": time.perf_counter() - t0, "start": z0, "setup_seconds": t_setup,
                            "g_min": float(np.min(np.array(sol["g"]))) if ng else math.inf})
        if statuses is not None:
            statuses.append(results[-1]["status"])
    return results


def best_start(results, objective, den_min):
    """The best usable run of `solve`: the lowest cost among the converged ones, else among those
    that stopped at a limit feasible (singular-set constraint >= ``den_min``) and better than their
    start; ``None`` when no run is usable."""
    good = [r for r in results if r["status"] in SUCCESS and math.isfinite(r["cost"])]
    if not good:
        good = [r for r in results if r["status"] in USABLE and math.isfinite(r["cost"])
                and r.get("g_min", math.inf) >= den_min - 1e-6 and r["cost"] < float(objective(r["start"])[0])]
    return min(good, key=lambda r: r["cost"]) if good else None
