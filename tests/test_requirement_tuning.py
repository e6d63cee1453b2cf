"""The requirement-based tuner (tuning/search.py through tuning/optimize.py) on small problems:
it meets a hard requirement its start violates, its audit tells a poor gain set from the tuned
one, and a tight bound is flagged in gains.json."""
import contextlib
import io
import json
import tomllib
from pathlib import Path

import numpy as np
import pytest

from tuning import audit, optimize, polish
from tuning import requirements as R
from tuning.gains_file import record_path
from tuning.ipopt import status_line
from tuning.objective import z_from_gains
from tuning.problem import bounds, load_set
from tuning.settings import TuningSettings

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "tuning" / "scenarios" / "tune" / "circle_sigma5deg.toml"
POOR = {"xi1": 0.05, "xi2": 0.05, "k1": 0.1, "k2": 0.1, "alpha": 2.5, "beta": 0.9, "c": 0.2}
REQUIREMENTS = """
[[requirement]]
metric = "steady_peak"
scenario = "circle_sigma5deg"
bound = 0.01
kind = "hard"

[[requirement]]
metric = "error_at"
scenario = "circle_sigma5deg"
at = 2.0
bound = 0.02
kind = "soft"
"""


def _run(tmp_path, *extra):
    return _run_printed(tmp_path, *extra)[0]


def _run_printed(tmp_path, *extra):
    """(gains.json's content, what the tuner printed on stdout) of a small tuning."""
    req = tmp_path / "req.toml"
    req.write_text(REQUIREMENTS)
    start = tmp_path / "poor.json"
    start.write_text(json.dumps(POOR))
    out = tmp_path / "gains.json"
    argv = ["--quiet", "--scenarios", str(SCENARIO), "--heldout", "--targets", "--horizon", "6",
            "--requirements", str(req), "--start-gains", str(start), "--population", "64", "--polish", "1",
            "--max-iter", "30", "--audit", "0", "--no-physical-limit", "--no-figures", "--out", str(out), *extra]
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        assert optimize.main(argv) == 0
    record = {**json.loads(record_path(out).read_text()), "gains": json.loads(out.read_text())["gains"]}
    return record, printed.getvalue()


@pytest.fixture(scope="module")
def tuned_run(tmp_path_factory):
    return _run_printed(tmp_path_factory.mktemp("tune"))


@pytest.fixture(scope="module")
def tuned(tuned_run):
    return tuned_run[0]


def test_the_summary_says_once_how_the_polishes_ended(tuned_run):
    """One line for the IPOPT runs (here the one polish, 30 iterations at most), agreeing with the
    status gains.json records; IPOPT's own status names are not printed."""
    data, printed = tuned_run
    [status] = [r["status"] for r in data["solver"]["starts"]]
    assert [line for line in printed.splitlines() if line.startswith("IPOPT")] == [
        status_line([status], 30, "polish")]
    assert status not in printed and "Maximum_Iterations_Exceeded" not in printed


def test_the_printed_tables_say_their_units_in_the_simulators_words(tuned_run):
    _, printed = tuned_run
    lines = printed.splitlines()
    header = next(line for line in lines if line.startswith("scenario "))
    for column in ("cost [-]", "ss peak [mm]", "err@0.6s [mm]", "peak wheel [m/s]", "TV omega [rad/s]",
                   "saturated [steps]"):
        assert column in header
    assert "chattering" not in header  # the requirement metric (m/s per s) is the only one called that
    assert next(line for line in lines if line.startswith("polish ")).split("  ")[2:] == ["surrogate score [-]",
                                                                                         "time [s]"]
    assert next(line for line in lines if line.startswith("requirement ")).split()[2] == "unit"


def test_tuner_meets_a_hard_requirement_the_start_violates(tuned):
    hard = [q for q in tuned["requirements"] if q["kind"] == "hard"][0]
    assert hard["before"] > hard["bound"]  # the poor start misses it ...
    assert hard["after"] <= hard["bound"] and hard["met"]  # ... the tuned gains meet it (exact law)
    assert tuned["requirement_score"]["after"] < tuned["requirement_score"]["before"]
    assert set(tuned["gains"]) == {"xi1", "xi2", "k1", "k2", "alpha", "beta", "c"}


def test_audit_flags_a_poor_gain_set_and_passes_the_tuned_one(tuned):
    reqs = R.parse_requirements(tomllib.loads(REQUIREMENTS))
    scenarios = load_set([SCENARIO], horizon=6.0)
    gains = np.array([[POOR[k] for k in ("xi1", "xi2", "k1", "k2", "alpha", "beta", "c")],
                      [tuned["gains"][k] for k in ("xi1", "xi2", "k1", "k2", "alpha", "beta", "c")]])
    values = R.evaluate(reqs, scenarios, gains)
    lower, upper = bounds(TuningSettings())
    poor, _, _ = audit.audit(reqs, scenarios, values[0], lower, upper, n=60, seed=3)
    good, _, _ = audit.audit(reqs, scenarios, values[1], lower, upper, n=60, seed=3)
    assert poor["dominated"] and poor["dominating"] > 0
    assert not good["dominated"]


def test_a_tight_bound_is_flagged(tmp_path):
    data = _run(tmp_path, "--gain-min", "1", "--gain-max", "1.005", "--polish", "0", "--population", "8")
    flagged = {f["gain"] for f in data["bound_flags"]}
    assert {"xi1", "xi2", "k1", "k2"} <= flagged
    assert audit.bound_flags(z_from_gains([2, 2, 2, 2, 2.0, 0.5, 2]), *bounds(TuningSettings())) == []


def test_pick_outside_the_pareto_front_is_a_one_line_error(tmp_path):
    from common.errors import UserError

    with pytest.raises(UserError, match=r"--pick 5: the Pareto front has 0 rows"):
        _run(tmp_path, "--polish", "0", "--population", "8", "--pick", "5")
    assert not (tmp_path / "gains.json").exists() and not (tmp_path / "tuning_record.json").exists()


SWEEP_REQUIREMENTS = REQUIREMENTS + """
[[requirement]]
metric = "settle_time"
scenario = "circle_sigma5deg"
band = 0.01
bound = 3.0
kind = "soft"

[[requirement]]
metric = "peak_command"
bound = 50.0
kind = "hard"
"""


@pytest.mark.slow  # the CLI end to end; make test runs the direct small problem below
def test_epsilon_front_trades_settle_time_for_the_command_bound(tmp_path):
    req = tmp_path / "req.toml"
    req.write_text(SWEEP_REQUIREMENTS)
    out = tmp_path / "gains.json"
    argv = ["--quiet", "--scenarios", str(SCENARIO), "--heldout", "--targets", "--horizon", "6",
            "--requirements", str(req), "--population", "64", "--polish", "0", "--max-iter", "30", "--audit", "0",
            "--no-physical-limit", "--out", str(out), "--figures", str(tmp_path / "fig"),
            "--sweep", "peak_command=30,2.5"]
    assert optimize.main(argv) == 0
    front = json.loads(record_path(out).read_text())["epsilon_front"]
    assert front["constrained"] == "peak_command all" and front["objective"].startswith("settle_time")
    rows = front["rows"]
    assert [q["bound"] for q in rows] == [2.5, 30.0]  # taken in increasing order
    for q in rows:
        if q["feasible"]:
            assert q["constrained"] <= q["bound"]  # exact law, not the surrogate
    # the looser bound starts from the tighter one's solution: never worse
    assert rows[0]["feasible"] and rows[1]["objective"] <= rows[0]["objective"], rows
    assert (tmp_path / "fig" / "epsilon_front.png").stat().st_size > 0


@pytest.mark.parametrize("value, message", [("nonsense=1", "METRIC one of"), ("peak_command=0", "positive"),
                                             ("peak_command=a", "numbers")])
def test_bad_sweep_option_is_a_one_line_error(value, message):
    from common.errors import UserError

    with pytest.raises(UserError, match=f"argument --sweep: .*{message}") as err:
        optimize.parse_args(["--sweep", value])
    assert "\n" not in str(err.value)


def test_peak_command_is_the_law_before_saturation_and_its_surrogate_follows_it():
    from tuning.objective import scenario_data
    from tuning.surrogates import build_goals
    from verify.sim.simulate import simulate_batch

    s = load_set([ROOT / "tuning" / "scenarios" / "tune" / "circle_noslip.toml"], horizon=2.0)
    hot = [200.0, 0.01, 20.0, 10.0, 2.0, 0.2, 5.0]  # commands far above the 2.5 m/s wheel limit
    b = simulate_batch(s, gains=np.array([hot]))
    applied = np.max(0.3 * np.maximum(np.abs(b.wl), np.abs(b.wr)))
    req = R.Requirement("peak_command", 10.0, "hard")
    exact = float(R.metric_value(req, b)[0])
    assert applied <= 2.5 + 1e-9 < exact  # saturation clips what the wheels get, not what the law asks
    fn, _ = build_goals([scenario_data(s[0], 1)], [req], jit=False)
    surrogate = float(np.array(fn(z_from_gains(hot))[0]).ravel()[0])
    assert surrogate == pytest.approx(1 + np.log(exact / req.bound), abs=0.15)


def test_epsilon_problem_roles_and_rebounded_goals():
    """What the sweep's polish solves: the constrained requirement hard at the new bound, the objective
    the only soft goal, the other soft ones off; goals re-normalised so that 1 is still the bound."""
    from tuning.surrogates import rebound

    reqs = R.parse_requirements(tomllib.loads(SWEEP_REQUIREMENTS))
    settle, peak = 2, 3  # settle_time, peak_command in SWEEP_REQUIREMENTS
    assert polish.roles(reqs, {peak: 5.0}, [settle]) == ["hard", "off", "soft", "hard"]
    assert polish.roles(reqs) == ["hard", "soft", "soft", "hard"]
    # peak_command's goal is 1 + log(peak / bound): 40 m/s is goal 1 + log(0.8) at 50 m/s, 1 + log(8) at 5
    goal = 1 + np.log(40.0 / 50.0)
    assert rebound(reqs[peak], goal, 5.0) == pytest.approx(1 + np.log(8.0))
    assert rebound(reqs[peak], goal, 40.0) == pytest.approx(1.0)
    assert rebound(reqs[0], 0.5, 0.005) == pytest.approx(1.0)  # linear goals: value / bound
