"""Campaigns (`verify.campaign`): a small one on a two-worker LocalCluster, resume, outputs, bad specs."""
import json
import math
import textwrap

import pytest

from common.cli import run
from verify.campaign.__main__ import main, run_campaign
from verify.campaign.runner import ResultStore, make_tasks
from verify.campaign.spec import load_spec
from verify.sim.metrics import batch_metrics
from verify.sim.scenario import load_scenario
from verify.sim.simulate import simulate_batch

SMALL = """
name = "small"
kind = "monte_carlo"
runs = 8
seed = 3
chunk = 2

[base]
duration = 3.0
trajectory = { kind = "circle", radius = 3.0, omega = 0.4 }
initial_pose = { x = 0.0, y = 3.0, theta_deg = 0.0 }
controller = { variant = "exact", reaching = "tanh", rate_hz = 50.0, recovery = { mode = "blend" } }

[parameters]
sigma_deg = { uniform = [0.0, 8.0] }
start_offset = { uniform = [0.0, 1.0] }
start_bearing_deg = { values = [0, 90, 180, 270] }
noise_std = { uniform = [0.0, 0.003] }
estimate_error = { normal = [0.0, 0.2] }

[pass]
metric = "final_err"
limit = 0.05

[report]
metrics = ["final_err", "ss_peak", "max_off_path", "peak_wheel_speed"]
plot = ["sigma_deg", "start_offset"]
worst = 2
"""


def _spec(tmp_path, text=SMALL, name="spec.toml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text), encoding="utf-8")
    return path


def test_spec_expands_deterministically(tmp_path):
    a, b = load_spec(_spec(tmp_path)), load_spec(_spec(tmp_path))
    assert [r.params for r in a.runs] == [r.params for r in b.runs]
    assert [t.hash for t in make_tasks(a)] == [t.hash for t in make_tasks(b)]
    assert len({r.params["sigma_deg"] for r in a.runs}) == 8
    # more runs keep the first ones (each run has its own generator)
    bigger = load_spec(_spec(tmp_path, SMALL.replace("runs = 8", "runs = 12"), "bigger.toml"))
    assert [r.params for r in bigger.runs[:8]] == [r.params for r in a.runs]


@pytest.mark.slow  # make verify; a cheaper test covers this hop in make test
def test_small_campaign_on_two_workers_matches_in_process(tmp_path):
    spec_path = _spec(tmp_path)
    spec, summary, stats = run_campaign(spec_path, out=tmp_path / "dask", workers=2, log=lambda _: None)
    assert stats["submitted"] == 4 and summary["runs"] == 8
    _, local, _ = run_campaign(spec_path, out=tmp_path / "local", local=True, log=lambda _: None)
    assert summary["table"] == local["table"]
    for name in ("summary.md", "percentiles.json", "runs.csv", "histograms.png", "failure_region.png"):
        assert (tmp_path / "dask" / name).stat().st_size > 0
    assert len(list((tmp_path / "dask" / "worst").glob("*.toml"))) == 2


def test_resume_skips_finished_tasks(tmp_path):
    spec_path = _spec(tmp_path)
    out = tmp_path / "out"
    _, summary, stats = run_campaign(spec_path, out=out, local=True, max_tasks=3, log=lambda _: None)
    assert summary is None and stats["submitted"] == 3 and stats["missing"] == 1
    stamps = {p.name: p.stat().st_mtime_ns for p in (out / "store").glob("*.json")}
    _, summary, stats = run_campaign(spec_path, out=out, local=True, log=lambda _: None)
    assert stats == {**stats, "submitted": 1, "reused": 3, "missing": 0}
    assert summary["runs"] == 8
    for name, stamp in stamps.items():  # finished tasks were not written again
        assert (out / "store" / name).stat().st_mtime_ns == stamp
    # a damaged store file is computed again, not trusted
    victim = sorted((out / "store").glob("*.json"))[0]
    victim.write_text("{", encoding="utf-8")
    _, _, stats = run_campaign(spec_path, out=out, local=True, log=lambda _: None)
    assert stats["submitted"] == 1 and json.loads(victim.read_text())["version"] == 1


def test_worst_case_file_reproduces_its_metric(tmp_path):
    spec_path = _spec(tmp_path)
    spec, summary, _ = run_campaign(spec_path, out=tmp_path / "o", local=True, log=lambda _: None)
    index, path, value = summary["worst"][0]
    scenario = load_scenario(path)
    again = batch_metrics(simulate_batch([scenario]))
    from verify.campaign.runner import extra_metrics
    again.update(extra_metrics(simulate_batch([scenario])))
    assert math.isclose(float(again[spec.worst_metric][0]), value, rel_tol=1e-12, abs_tol=1e-15)


def test_store_ignores_results_of_another_spec(tmp_path):
    out = tmp_path / "o"
    run_campaign(_spec(tmp_path), out=out, local=True, log=lambda _: None)
    other = load_spec(_spec(tmp_path, SMALL.replace("duration = 3.0", "duration = 2.0"), "other.toml"))
    store = ResultStore(out / "store")
    assert not any(store.has(t) for t in make_tasks(other))


@pytest.mark.parametrize("change, message", [
    (("kind = \"monte_carlo\"", "kind = \"sideways\""), "kind: unknown kind 'sideways'"),
    (("sigma_deg = { uniform", "sigma = { uniform"), "parameters.sigma: unknown key"),
    (("runs = 8", "runs = -1"), "runs: must be > 0"),
    (("[0.0, 8.0]", "[8.0, 0.0]"), "parameters.sigma_deg.uniform: needs low <= high"),
    (("metric = \"final_err\"", "metric = \"fun\""), "pass.metric: unknown metric 'fun'"),
    (("plant", "plant"), "plant: unknown plant 'mujoco'"),
    (("rate_hz = 50.0", "rate_hz = -5.0"), "base: controller.rate_hz: must be > 0"),
    (("plot = [\"sigma_deg\", \"start_offset\"]", "plot = [\"speed\", \"start_offset\"]"),
     "report.plot[0]: 'speed' is not a numeric parameter"),
    (("name = \"small\"", "name = 3"), "name: expected a string, got 3"),
])
def test_bad_specs_are_one_line_errors(tmp_path, capsys, change, message):
    text = SMALL.replace(*change) if change[0] != "plant" else SMALL + '\nplant = "mujoco"\n'
    if change[0] == "plant":  # a top-level key must come before the tables
        text = 'plant = "mujoco"\n' + SMALL
    code = run(main, [str(_spec(tmp_path, text)), "--local", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_bad_options_and_files_are_one_line_errors(tmp_path, capsys):
    assert run(main, [str(tmp_path / "missing.toml")]) == 2
    assert "cannot read" in capsys.readouterr().err
    bad = _spec(tmp_path, "name = [", "bad.toml")
    assert run(main, [str(bad)]) == 2
    assert "malformed TOML" in capsys.readouterr().err
    assert run(main, [str(_spec(tmp_path)), "--workers", "0"]) == 2
    assert "--workers: must be >= 1" in capsys.readouterr().err
    assert run(main, [str(_spec(tmp_path)), "--scheduler", "localhost:1"]) == 2
    assert "--scheduler: expected an address" in capsys.readouterr().err


def test_shipped_specs_load():
    from verify.campaign.spec import SPEC_DIR
    for path in sorted(SPEC_DIR.glob("*.toml")):
        spec = load_spec(path)
        assert spec.runs, path


def test_physics_plant_campaign_dispatches_to_verify_physics(tmp_path):
    """plant = "physics": each run goes through verify.physics.run (MuJoCo + the generated C)."""
    pytest.importorskip("mujoco")
    text = """
    name = "physics_smoke"
    kind = "grid"
    plant = "physics"
    chunk = 2

    [base]
    duration = 1.0
    trajectory = { kind = "circle", radius = 5.0, omega = 0.2 }
    initial_pose = { x = 0.0, y = 5.0, theta_deg = 0.0 }

    [parameters]
    slope_deg = { values = [0.0, 10.0] }
    """
    spec, summary, stats = run_campaign(_spec(tmp_path, text), out=tmp_path / "o", local=True, log=lambda _: None)
    assert stats["submitted"] == 1 and summary["runs"] == 2
    assert all(r.scenario.ground.slope_deg == r.params["slope_deg"] for r in spec.runs)
    rows = (tmp_path / "o" / "runs.csv").read_text().splitlines()
    assert len(rows) == 3
    # the two slopes give different physics runs (the kinematic plant would ignore the ground)
    table = summary["table"]["max_off_path"]
    assert table["max"] > table["p5"]


def test_turn_limit_parameter_sets_the_controller_fields():
    """``turn_limit_per_speed`` sets the turn limit with none at rest; a negative value is a one-line error."""
    from common.errors import UserError
    from verify.campaign.spec import apply_parameters
    from verify.sim.scenario import parse_scenario
    base = {"name": "t", "duration": 1.0, "trajectory": {"kind": "line"},
            "initial_pose": {"x": 0.0, "y": 0.0, "theta_deg": 0.0}, "controller": {"variant": "exact"}}
    s = parse_scenario(apply_parameters(base, {"turn_limit_per_speed": 0.05}, {}))
    assert (s.controller.turn_limit, s.controller.turn_limit_per_speed) == (0.0, 0.05)
    assert parse_scenario(apply_parameters(base, {}, {})).controller.turn_limit == math.inf
    from verify.campaign.spec import _check_value
    with pytest.raises(UserError, match="turn_limit_per_speed must be >= 0"):
        _check_value("turn_limit_per_speed", -0.1, "parameters.turn_limit_per_speed")


def test_gains_file_replaces_the_specs_gains_and_the_table_names_units(tmp_path, capsys):
    """``--gains FILE``: every run uses its gains (and its tasks hash apart); the printed table is in the
    simulator's labels and units (ss peak in mm)."""
    from derivations.gains import DEFAULT_GAINS

    gains = {"law": "exact", "reaching": "tanh", "gains": {**DEFAULT_GAINS.as_dict(), "k2": 3.25}}
    gains_file = tmp_path / "mine.json"
    gains_file.write_text(json.dumps(gains))
    spec_path = _spec(tmp_path, SMALL.replace("runs = 8", "runs = 2"))
    plain, mine = load_spec(spec_path), load_spec(spec_path, gains=gains_file)
    assert {r.scenario.controller.gains.k2 for r in mine.runs} == {3.25} != \
        {r.scenario.controller.gains.k2 for r in plain.runs}
    assert {t.hash for t in make_tasks(mine)}.isdisjoint(t.hash for t in make_tasks(plain))
    assert run(main, [str(spec_path), "--gains", str(gains_file), "--local", "--out", str(tmp_path / "o")]) == 0
    out = capsys.readouterr().out
    assert "  ss peak [mm]" in out and "  final_err [m]" in out
    assert "| ss peak [mm] | `ss_peak` |" in (tmp_path / "o" / "summary.md").read_text()
    assert run(main, [str(spec_path), "--gains", str(tmp_path / "none.json"), "--local"]) == 2
    assert "none.json" in capsys.readouterr().err
