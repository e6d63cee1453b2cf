"""tuning/settings.py: the tuner's one defaults registry is what its command line starts from, and what
--quick changes; the benchmarks' and tests' way of getting defaults is the same object."""
import dataclasses
from pathlib import Path

import pytest

from tuning import optimize
from tuning.settings import BY_PROFILE, DEFAULT_OUT, QUICK_OUT, TuningSettings

ROOT = Path(__file__).resolve().parents[1]


def _actions():
    return [a for a in optimize.parser()._actions if a.dest != "help"]


def test_settings_defaults_are_the_command_lines():
    """No option given: the settings are TuningSettings() field by field, and every option is one
    field (and every field one option), so a default cannot be set in two places."""
    assert optimize.parse_args([]) == TuningSettings()
    fields = {f.name: f.default for f in dataclasses.fields(TuningSettings)}
    # --physics is not a setting: it hands the whole command line to the physics stage before parsing
    dests = {a.dest: a.default for a in _actions() if a.dest != "physics"}
    assert sorted(dests) == sorted(fields)
    for name, default in dests.items():
        assert default == fields[name], name


def test_options_reach_the_settings_as_given():
    s = optimize.parse_args(["--quick", "--seed", "3", "--lambda-sigma", "0.9", "0.99", "--scenarios", "a.toml",
                             "b.toml", "--sweep", "peak_command=5,10", "--w-effort", "0.5"])
    assert (s.quick, s.seed, s.lambda_sigma, s.scenarios, s.sweep, s.w_effort) == (
        True, 3, (0.9, 0.99), ("a.toml", "b.toml"), ("peak_command", (5.0, 10.0)), 0.5)
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.seed = 4  # settings are not passed down to be changed


@pytest.mark.parametrize("quick", [False, True])
def test_quick_chooses_the_profile_defaults_and_an_option_overrides_them(quick):
    s = TuningSettings(quick=quick).resolved()
    assert {name: getattr(s, name) for name in BY_PROFILE} == {name: pair[quick] for name, pair in BY_PROFILE.items()}
    assert s.horizon is None  # the requirement search runs the scenarios at full length
    assert TuningSettings(quick=quick, objective="weights").resolved().horizon == (4.0 if quick else None)
    given = TuningSettings(quick=quick, starts=7, polish=0, horizon=2.0).resolved()
    assert (given.starts, given.polish, given.horizon) == (7, 0, 2.0)


def test_output_paths_follow_out_and_quick(tmp_path):
    assert TuningSettings().out_path() == DEFAULT_OUT
    assert TuningSettings(quick=True).out_path() == QUICK_OUT
    assert TuningSettings(quick=True).figures_path() == ROOT / "build" / "figures_quick"
    mine = TuningSettings(quick=True, out=str(tmp_path / "g.json"))
    assert (mine.out_path(), mine.figures_path(), mine.table_path()) == (
        tmp_path / "g.json", tmp_path / "figures", tmp_path / "requirements_table.md")
    assert TuningSettings(table="t.md", figures="f").table_path() == Path("t.md")
