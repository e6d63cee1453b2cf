"""Scenario files: every shipped file loads, round trip, and one-line errors naming file and field."""
import math
from pathlib import Path

import numpy as np
import pytest

from common.errors import UserError
from tests.conftest import run_main
from verify.sim.scenario import dump_scenario, load_scenario, parse_scenario, shipped_scenarios

ROOT = Path(__file__).resolve().parents[1]

GOOD = """\
name = "t"
duration = 5.0
[trajectory]
kind = "circle"
[initial_pose]
x = 0.5
y = 0.5
theta_deg = 45.0
[controller]
variant = "exact"
reaching = "tanh"
rate_hz = 100.0
[slip]
sigma = { kind = "constant", value = 0.0875 }
"""


def test_shipped_scenarios_load_and_span_the_field_range():
    paths = shipped_scenarios()
    names = {p.stem for p in paths}
    assert {"paper_noslip_circle", "paper_slip_uncompensated", "paper_slip_compensated", "paper_slip_exact"} <= names
    scenarios = [load_scenario(p) for p in paths]
    assert all(s.name == p.stem for s, p in zip(scenarios, paths))
    kinds = {s.trajectory.kind for s in scenarios}
    assert kinds == {"circle", "figure_eight", "waypoints", "line", "line_arc"}
    profile_kinds = {s.slip[c].kind for s in scenarios for c in ("sigma", "i_L", "i_R")}
    assert profile_kinds == {"constant", "step", "sinusoid", "random_walk"}
    assert {s.estimate.mode for s in scenarios} >= {"exact", "scaled", "biased", "none"}
    # Field range: longitudinal slip up to 15 %, lateral slip angles up to 8 deg.
    i_max = max(max(s.slip[c].params.get(k, 0.0) for k in ("value", "after", "max")) for s in scenarios
                for c in ("i_L", "i_R") if s.slip[c].kind != "sinusoid")
    assert i_max == pytest.approx(0.15)
    deg = [s.slip["sigma"] for s in scenarios if s.slip["sigma"].unit == "deg"]
    assert max(max(p.params.get(k, 0.0) for k in ("value", "after", "max")) for p in deg) == pytest.approx(8.0)


@pytest.mark.parametrize("path", shipped_scenarios(), ids=lambda p: p.stem)
def test_round_trip(path, tmp_path):
    s = load_scenario(path)
    out = tmp_path / "again.toml"
    out.write_text(dump_scenario(s))
    again = load_scenario(out)
    assert again.table() == s.table()
    assert dump_scenario(again) == dump_scenario(s)


def test_defaults_and_units():
    import tomllib
    s = parse_scenario(tomllib.loads(GOOD))
    assert s.initial_pose == (0.5, 0.5, pytest.approx(math.pi / 4))
    assert s.simulation.substeps == 10 and s.vehicle.wheel_speed_limit == 2.5
    assert s.estimate.mode == "exact" and s.slip["i_L"].params == {"value": 0.0}


BAD = [
    ("malformed", "name = \n", "syntax"),
    ("no_trajectory", GOOD.replace('[trajectory]\nkind = "circle"\n', ""), "trajectory"),
    ("unknown_trajectory", GOOD.replace('"circle"', '"spiral"'), "trajectory.kind"),
    ("unknown_variant", GOOD.replace('"exact"', '"magic"'), "controller.variant"),
    ("negative_duration", GOOD.replace("duration = 5.0", "duration = -1.0"), "duration"),
    ("negative_rate", GOOD.replace("rate_hz = 100.0", "rate_hz = -100.0"), "controller.rate_hz"),
    ("missing_duration", GOOD.replace("duration = 5.0\n", ""), "duration"),
    ("unknown_profile", GOOD.replace('kind = "constant"', 'kind = "chaos"'), "slip.sigma.kind"),
    ("bad_gain", GOOD + "[controller.gains]\nxi1 = 1.0\n", "controller.gains"),
    ("typo_key", GOOD.replace("theta_deg", "theta_dg"), "initial_pose.theta_dg"),
    ("waypoints_repeat",
     GOOD.replace('kind = "circle"', 'kind = "waypoints"\npoints = [[0, 0], [1, 0], [1, 1], [0, 0]]'),
     "trajectory.points"),
    ("negative_inner_slip_too_low", GOOD + 'i_R = { kind = "constant", value = -0.6 }\n', "slip.i_R"),
    ("slip_walk_unbounded", GOOD + 'i_L = { kind = "random_walk", start = 0.1, std = 0.01, seed = 1 }\n', "slip.i_L"),
    ("heading_typo", GOOD + 'heading = { sigma_cs = 0.1 }\n', "slip.heading.sigma_cs"),
    ("heading_too_large", GOOD + 'heading = { sigma_sin = 0.9 }\n', "slip.heading.sigma_sin"),
    ("creep_v0_zero", GOOD + 'heading = { creep_sin = 0.1, creep_v0 = 0.0 }\n', "slip.heading.creep_v0"),
    ("slope_without_direction", GOOD + 'slope = { creep_speed = 0.1 }\n', "slip.slope.downhill_deg"),
    ("slope_and_heading", GOOD + 'slope = { downhill_deg = 0.0 }\nheading = { sigma_sin = 0.1 }\n', "slip.slope"),
    ("icr_expansion_zero", GOOD + '[vehicle]\nicr_expansion = 0.0\n', "vehicle.icr_expansion"),
    ("icr_belief_text", GOOD + '[estimate]\nicr_expansion = "2"\n', "estimate.icr_expansion"),
    ("line_start", GOOD.replace('kind = "circle"', 'kind = "line"\nstart = [0.0]'), "trajectory.start"),
    ("circle_center", GOOD.replace('kind = "circle"', 'kind = "circle"\ncenter = [0.0, "a"]'), "trajectory.center"),
    ("pose_filter_outside_field_loop", GOOD + '[estimate.pose_filter]\nposition_gain = 0.2\n',
     "estimate.pose_filter: part of the field loop"),
    ("pose_filter_gain_above_one", GOOD + '[estimate]\nmode = "imu"\n[estimate.pose_filter]\nheading_gain = 1.5\n',
     "estimate.pose_filter.heading_gain"),
    ("slope_settings_outside_field_loop", GOOD + '[estimate.slope]\nlat_floor = 3e-4\n', "estimate.slope: part of"),
    ("slope_setting_negative", GOOD + '[estimate]\nmode = "imu"\n[estimate.slope]\nfwd_floor = -1e-3\n',
     "estimate.slope.fwd_floor"),
    ("open_path_too_short", GOOD.replace('kind = "circle"', 'kind = "waypoints"\npoints = [[0, 0], [1, 0], [1, 1]]\n'
                                                                  'closed = false'), "duration"),
]


@pytest.mark.parametrize("name, text, field", BAD, ids=[b[0] for b in BAD])
def test_load_scenario_errors_name_file_and_field(name, text, field, tmp_path):
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    with pytest.raises(UserError) as err:
        load_scenario(path)
    msg = str(err.value)
    assert msg.startswith(f"{path}: {field}"), msg
    assert "\n" not in msg


@pytest.mark.parametrize("name, text, field", [BAD[0], BAD[2], BAD[3], BAD[4], BAD[5]], ids=lambda x: str(x)[:20])
def test_cli_errors_are_one_line_exit_2_nothing_written(name, text, field, tmp_path, capsys):
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    out = tmp_path / "metrics.json"
    from verify.sim.simulate import main

    code, _, err = run_main(main, [str(path), "--json", str(out)], capsys)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: {path}: {field}"), err
    assert not out.exists()
    assert list(tmp_path.iterdir()) == [path]


def test_missing_file_is_a_user_error(tmp_path):
    with pytest.raises(UserError, match="cannot read"):
        load_scenario(tmp_path / "nope.toml")


def test_every_shipped_scenario_runs_briefly():
    """Each shipped file simulates (3 s) without non-finite values or singular steps."""
    from verify.sim.simulate import simulate
    scenarios = [load_scenario(p).with_(duration=3.0) for p in shipped_scenarios()]
    for s, (batch, j) in zip(scenarios, simulate(scenarios)):
        assert np.all(np.isfinite(batch.x[j])) and np.all(np.isfinite(batch.y[j])), s.name
        assert not batch.singular[j].any(), s.name


@pytest.mark.slow
def test_field_scenarios_track_within_field_accuracy():
    """Full runs: with an exact slip estimate the exact law keeps the steady error under 5 cm
    (the field requirement); a blind or badly estimated controller is allowed more."""
    from verify.sim.metrics import batch_metrics
    from verify.sim.simulate import simulate
    scenarios = [load_scenario(p) for p in shipped_scenarios() if p.stem.startswith("field_")]
    for s, (batch, j) in zip(scenarios, simulate(scenarios)):
        m = batch_metrics(batch)
        assert m["singular_steps"][j] == 0, s.name
        if s.controller.variant == "exact" and s.estimate.mode == "exact":
            assert m["ss_peak"][j] < 0.05, (s.name, m["ss_peak"][j])
        assert m["peak_wheel_speed"][j] <= s.vehicle.wheel_speed_limit + 1e-9


def test_schema_document_names_every_field_a_scenario_file_can_hold():
    """The generated docs/reference/scenario.md lists every key that `Scenario.table()` writes (and so reads)."""
    readme = (ROOT / "docs" / "reference" / "scenario.md").read_text(encoding="utf-8")
    keys = set()

    def walk(table):
        for key, value in table.items():
            keys.add(key)
            if isinstance(value, dict):
                walk(value)

    for path in shipped_scenarios():
        walk(load_scenario(path).table())
    forms = ("`{}", "{}`", " {},", "[{}]", ".{}]")
    missing = sorted(k for k in keys if not any(f.format(k) in readme for f in forms))
    assert not missing, f"fields missing from the scenario schema: {missing}"
