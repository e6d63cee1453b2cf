"""tuning/ipopt.py: how the IPOPT runs of a tuning ended is one summary line, not a status per run."""
from tuning import ipopt


def test_iteration_limit_hits_are_one_counted_line():
    statuses = ["Maximum_Iterations_Exceeded", "Solve_Succeeded", "Maximum_Iterations_Exceeded",
                "Maximum_WallTime_Exceeded", "error: Invalid_Number_Detected"]
    line = ipopt.status_line(statuses, 60, "polish")
    assert "\n" not in line
    assert line.startswith("IPOPT, 5 polishes: 2 stopped at the iteration limit (--max-iter 60), ")
    assert "1 converged" in line and "1 stopped at the wall-time limit" in line
    assert "1 error: Invalid_Number_Detected" in line  # a status without a summary word is kept as it is
    assert "Maximum_Iterations_Exceeded" not in line


def test_one_run_and_no_run():
    assert ipopt.status_line(["Solve_Succeeded"], 100, "start") == "IPOPT, 1 start: 1 converged"
    assert ipopt.status_line(["Solved_To_Acceptable_Level"] * 2, 100, "start") == (
        "IPOPT, 2 starts: 2 converged to the acceptable level")
    assert ipopt.status_line([], 100) is None  # --polish 0: nothing to say


def test_both_ipopt_drivers_take_the_same_silent_options():
    opts = ipopt.options(25, 1e-8, "exact", max_seconds=2.0, **{"ipopt.obj_scaling_factor": 0.5})
    assert opts["ipopt.print_level"] == 0 and opts["ipopt.sb"] == "yes" and opts["print_time"] is False
    assert (opts["ipopt.max_iter"], opts["ipopt.tol"], opts["ipopt.max_wall_time"]) == (25, 1e-8, 2.0)
    assert opts["ipopt.obj_scaling_factor"] == 0.5 and opts["error_on_fail"] is False
    assert "ipopt.max_wall_time" not in ipopt.options(25, 1e-8, "limited-memory")
