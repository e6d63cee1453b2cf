"""The requirement-based tuner (tuning/search.py through tuning/optimize.py) on small problems:
it meets a hard requirement its start violates, its audit tells a poor gain set from the tuned
one, and a tight bound is flagged in gains.json."""
import json
import tomllib
from pathlib import Path

import numpy as np
import pytest

from tuning import optimize
from tuning import requirements as R
from tuning import search
from tuning.objective import z_from_gains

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
    req = tmp_path / "req.toml"
    req.write_text(REQUIREMENTS)
    start = tmp_path / "poor.json"
    start.write_text(json.dumps(POOR))
    out = tmp_path / "gains.json"
    argv = ["--quiet", "--scenarios", str(SCENARIO), "--heldout", "--targets", "--horizon", "6",
            "--requirements", str(req), "--start-gains", str(start), "--population", "64", "--polish", "1",
            "--max-iter", "30", "--audit", "0", "--no-physical-limit", "--no-figures", "--out", str(out), *extra]
    assert optimize.main(argv) == 0
    return json.loads(out.read_text())


@pytest.fixture(scope="module")
def tuned(tmp_path_factory):
    return _run(tmp_path_factory.mktemp("tune"))


def test_tuner_meets_a_hard_requirement_the_start_violates(tuned):
    hard = [q for q in tuned["requirements"] if q["kind"] == "hard"][0]
    assert hard["before"] > hard["bound"]  # the poor start misses it ...
    assert hard["after"] <= hard["bound"] and hard["met"]  # ... the tuned gains meet it (exact law)
    assert tuned["requirement_score"]["after"] < tuned["requirement_score"]["before"]
    assert set(tuned["gains"]) == {"xi1", "xi2", "k1", "k2", "alpha", "beta", "c"}


def test_audit_flags_a_poor_gain_set_and_passes_the_tuned_one(tuned):
    reqs = R.parse_requirements(tomllib.loads(REQUIREMENTS))
    scenarios = optimize.load_set([SCENARIO], horizon=6.0)
    gains = np.array([[POOR[k] for k in ("xi1", "xi2", "k1", "k2", "alpha", "beta", "c")],
                      [tuned["gains"][k] for k in ("xi1", "xi2", "k1", "k2", "alpha", "beta", "c")]])
    values = R.evaluate(reqs, scenarios, gains)
    lower, upper = optimize.bounds(optimize.parse_args([]))
    poor, _, _ = search.audit(reqs, scenarios, values[0], lower, upper, n=60, seed=3)
    good, _, _ = search.audit(reqs, scenarios, values[1], lower, upper, n=60, seed=3)
    assert poor["dominated"] and poor["dominating"] > 0
    assert not good["dominated"]


def test_a_tight_bound_is_flagged(tmp_path):
    data = _run(tmp_path, "--gain-min", "1", "--gain-max", "1.005", "--polish", "0", "--population", "8")
    flagged = {f["gain"] for f in data["bound_flags"]}
    assert {"xi1", "xi2", "k1", "k2"} <= flagged
    assert search.bound_flags(z_from_gains([2, 2, 2, 2, 2.0, 0.5, 2]), *optimize.bounds(optimize.parse_args([]))) == []


def test_pick_outside_the_pareto_front_is_a_one_line_error(tmp_path):
    from derivations.cli import UserError

    with pytest.raises(UserError, match=r"--pick 5: the Pareto front has 0 rows"):
        _run(tmp_path, "--polish", "0", "--population", "8", "--pick", "5")
    assert not (tmp_path / "gains.json").exists()
