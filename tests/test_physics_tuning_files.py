"""The physics stage's field-loop tuning set (tuning/scenarios/physics/, tuning/requirements/physics_field_loop.toml)
is the field-loop study's cases, as files: the same scenario for each, the study's targets as soft bounds."""
from pathlib import Path

import pytest

pytest.importorskip("mujoco")

from tuning import requirements as R
from verify.physics import field_loop_study as fls
from verify.sim.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
FILES = sorted((ROOT / "tuning" / "scenarios" / "physics").glob("*.toml"))
REQUIREMENTS = ROOT / "tuning" / "requirements" / "physics_field_loop.toml"


def _table(scenario):
    t = scenario.table()
    return {k: v for k, v in t.items() if k not in ("name", "description")}


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.stem)
def test_each_file_is_its_study_case(path):
    s = load_scenario(path)
    assert s.name == path.stem and s.plant == "physics" and s.estimate.mode == "imu"
    assert _table(s) == _table(fls.scenarios(fls.CASE_BY_NAME[s.name])[0])


def test_requirements_bound_each_case_by_its_study_target():
    names = [p.stem for p in FILES]
    requirements, _ = R.requirements_for(REQUIREMENTS, names)
    soft = {r.scenario: r.bound for r in requirements if r.kind == "soft"}
    assert sorted(soft) == sorted(names)
    for name, bound in soft.items():
        target = fls.CASE_BY_NAME[name].target  # "<= 5 mm", "<= 0.2 m, slip <= 10 %"
        number, unit = target.split(",")[0].split()[1:3]
        assert bound == pytest.approx(float(number) * {"mm": 1e-3, "m": 1.0}[unit]), name
    assert {r.metric for r in requirements if r.kind == "hard"} == {"singular_time", "chattering", "peak_command",
                                                                   "domain_use"}
