"""The physics tuning stage (`verify.physics.tuning_stage`, ``tuning/optimize.py --physics``): a tiny search
on a 2 s physics run, its journal and resume, and its one-line refusals."""
import json
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

pytest.importorskip("mujoco")
pytest.importorskip("cma")

from common.errors import UserError
from derivations.gains import load_gains
from tuning import optimize
from tuning.gains_file import SHIPPED_GAINS
from tuning.requirements import Requirement
from tuning.surrogates import goal_expression
from verify.physics import run, tuning_stage
from verify.physics.variants import HELDOUT, RANGES, sample_variants
from verify.sim.metrics import off_path_error, oscillation, position_error, steady_peak
from verify.sim.scenario import load_scenario
from verify.sim.slope_estimator_settings import slope_estimator_params

ROOT = Path(__file__).resolve().parents[1]
FLAT = ROOT / "verify" / "physics" / "scenarios" / "circle5m_flat_uncompensated.toml"
REQUIREMENTS = """
[[requirement]]
metric = "steady_peak"
bound = 0.01

[[requirement]]
metric = "oscillation"
scenario = "circle5m_flat_uncompensated"
bound = 0.002

[[requirement]]
metric = "singular_time"
bound = 0.01
kind = "hard"

[[requirement]]
metric = "chattering"
bound = 1.0
relative = true
"""
TINY = ["--duration", "2", "--budget", "2", "--population", "2", "--variants", "0", "--heldout", "1", "--local"]


def _stage(tmp_path, *extra):
    out = tmp_path / "gains.json"
    reqs = tmp_path / "requirements.toml"
    reqs.parent.mkdir(parents=True, exist_ok=True)
    reqs.write_text(REQUIREMENTS)
    assert optimize.main(["--physics", str(FLAT), *TINY, "--requirements", str(reqs), "--out", str(out), *extra]) == 0
    return out, json.loads(out.with_name("gains_record.json").read_text())


def test_a_tiny_stage_writes_gains_a_record_and_a_journal_and_resumes_from_it(tmp_path, capsys):
    out, record = _stage(tmp_path)
    assert record["cma"]["candidates"] == record["random"]["candidates"] == 2
    assert record["runs"] == 1 + 2 + 2 + 3  # start, two searches of two, three gain sets on one held-out run
    n = len(record["requirements"])
    for method in ("start", "cma", "random"):
        assert len(record[method]["normalised"]) == len(record[method]["heldout_worst_normalised"]) == n
    # the start's values are those of a direct physics run of the start gains; its relative bound is its own value
    start = run(load_scenario(FLAT).with_(duration=2.0, controller={"gains": load_gains(SHIPPED_GAINS).gains}))
    peak, wobble = steady_peak(start.t, position_error(start))[0], oscillation(start.t, off_path_error(start))[0]
    assert record["start"]["normalised"] == pytest.approx([peak / 0.01, wobble / 0.002, 0.0, 1.0])
    gains = json.loads(out.read_text())
    written = record[record["written"]]["gains"]
    assert gains["gains"] == pytest.approx(written) and gains["law"] == "exact"
    assert record["written"] == "start" or record["cma"]["score"] < record["start"]["score"]
    journal = json.loads(out.with_name("gains_journal.json").read_text())
    assert len(journal["runs"]) == record["runs"]
    assert "| **score** |" in capsys.readouterr().out
    # resumed: every run is in the journal, the searches ask for the same candidates, nothing runs again
    _, again = _stage(tmp_path, "--resume")
    assert again["runs"] == 0 and again["reused_runs"] == record["runs"]
    for method in ("start", "cma", "random"):
        assert again[method]["gains"] == record[method]["gains"]
        assert again[method]["normalised"] == pytest.approx(record[method]["normalised"])


def test_the_kinematic_tuner_refuses_the_physics_only_metric():
    with pytest.raises(UserError, match="oscillation has no smooth stand-in"):
        goal_expression(Requirement("oscillation", 0.01), None, None)


def test_variants_stay_in_their_ranges_and_the_held_out_set_differs():
    base = load_scenario(FLAT)
    tune = sample_variants([base], 5, seed=3)
    held = sample_variants([base], 5, seed=3, stream=HELDOUT)
    for _, s, _ in tune + held:
        assert RANGES["mass"][1] <= s.vehicle.mass / base.vehicle.mass <= RANGES["mass"][2]
        assert RANGES["com_height"][1] <= s.vehicle.com_height <= RANGES["com_height"][2]
        assert RANGES["friction"][1] <= s.ground.friction <= RANGES["friction"][2]
        assert 0.5 <= s.physics.tyre_compliance / base.physics.tyre_compliance <= 2.0
    assert not {s.vehicle.mass for _, s, _ in tune} & {s.vehicle.mass for _, s, _ in held}


@pytest.mark.parametrize("args, message", [
    ([str(FLAT), "--budget", "-1"], "--budget: must be >= 1"),
    (["verify/physics/scenarios/no_such_file.toml"], "no_such_file.toml: no such scenario file"),
    ([str(ROOT / "tuning" / "scenarios" / "tune" / "circle_noslip.toml")], "plant = 'kinematic'"),
])
def test_bad_input_is_one_line(args, message):
    with pytest.raises(UserError, match=message):
        tuning_stage.main([*args, "--local"])


def test_a_law_the_generated_c_does_not_implement_is_refused_before_any_run(tmp_path):
    path = tmp_path / "sgn.toml"
    path.write_text(FLAT.read_text().replace('reaching = "tanh"', 'reaching = "sgn"'))
    with pytest.raises(UserError, match="sgn.toml: .*the generated C implements exact/tanh"):
        tuning_stage.main([str(path), "--local"])


def test_the_command_line_stops_with_one_line_and_writes_nothing(tmp_path):
    out = tmp_path / "g.json"
    proc = subprocess.run([sys.executable, "tuning/optimize.py", "--physics", str(FLAT), "--budget", "-1",
                           "--out", str(out)], cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1 and "--budget" in proc.stderr
    assert not out.exists()


@pytest.mark.slow
def test_the_stage_on_a_local_dask_cluster_gives_the_in_process_result(tmp_path):
    _, local = _stage(tmp_path / "local")
    out = tmp_path / "dask" / "gains.json"
    argv = ["--physics", str(FLAT), *[a for a in TINY if a != "--local"], "--workers", "2", "--out", str(out),
            "--requirements", str(tmp_path / "local" / "requirements.toml")]
    assert optimize.main(argv) == 0
    dask = json.loads(out.with_name("gains_record.json").read_text())
    for method in ("start", "cma", "random"):
        assert dask[method]["normalised"] == pytest.approx(local[method]["normalised"])


IMU_FLAT = ROOT / "tuning" / "scenarios" / "physics" / "circle_flat.toml"


def test_estimator_settings_are_searched_with_the_gains_held_and_written_as_a_scenario_table(tmp_path):
    out, reqs = tmp_path / "gains.json", tmp_path / "requirements.toml"
    reqs.write_text(REQUIREMENTS.replace("circle5m_flat_uncompensated", "circle_flat"))
    assert optimize.main(["--physics", str(IMU_FLAT), *TINY, "--requirements", str(reqs), "--out", str(out),
                          "--estimator", "lat_floor,head_floor", "--fixed-gains"]) == 0
    record = json.loads(out.with_name("gains_record.json").read_text())
    start = record["start"]
    assert start["estimator"] == {"lat_floor": 1e-3, "head_floor": 0.5e-3}  # the calibrated prior's
    for method in ("cma", "random"):
        assert record[method]["gains"] == start["gains"]  # held exactly
        assert record[method]["estimator"] != start["estimator"]
        assert all(0.1 <= record[method]["estimator"][k] / v <= 10 for k, v in start["estimator"].items())
    table = tomllib.loads(out.with_name("gains_estimate.toml").read_text())["estimate"]["slope"]
    assert table == pytest.approx(record[record["written"]]["estimator"])
    # the table is what a scenario file carries to the estimator the physics loop runs
    s = load_scenario(IMU_FLAT).with_(estimate={"slope": table})
    assert slope_estimator_params(s).lat_floor == pytest.approx(table["lat_floor"])


@pytest.mark.parametrize("args, message", [
    ([str(IMU_FLAT), "--estimator", "window"], "--estimator: 'window': give distinct names among"),
    ([str(IMU_FLAT), "--fixed-gains"], "--fixed-gains: name the settings to search with --estimator"),
    ([str(FLAT), "--estimator", "lat_floor"], 'estimate.mode = "imu" only'),
])
def test_bad_estimator_options_are_one_line(args, message):
    with pytest.raises(UserError, match=message):
        tuning_stage.main([*args, "--local"])
