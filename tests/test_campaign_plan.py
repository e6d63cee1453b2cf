"""Plan campaigns (`verify.campaign.plan`): named runs, a slip identified from another run, the store, bad plans."""
import textwrap

import numpy as np
import pytest

from common.errors import UserError
from verify.campaign.plan import load_plan, run_plan
from verify.campaign.runner import ResultStore
from verify.sim.scenario import SCENARIO_DIR

PLAN = f"""
name = "small_plan"
kind = "plan"
chunk = 1

[plan]
scenarios = "{SCENARIO_DIR.as_posix()}"

[plan.gains]
shipped = {{}}
soft = {{ k2_scale = 0.5 }}

[plan.identify]
constant = {{ source = "uncompensated", model = "constant", icr_expansion = 1.0, after_s = 2.0 }}

[plan.variants.uncompensated]
file = "uncompensated"
set = {{ duration = 6.0, controller = {{ variant = "exact", rate_hz = 100.0 }}, simulation = {{ substeps = 1 }} }}

[plan.variants.again]
file = "uncompensated"
set = {{ duration = 6.0, controller = {{ variant = "exact", rate_hz = 100.0 }}, simulation = {{ substeps = 1 }} }}

[plan.variants.identified]
file = "uncompensated"
identify = "constant"
set = {{ duration = 6.0, controller = {{ variant = "exact", rate_hz = 100.0 }}, estimate = {{ mode = "exact" }} }}

[[plan.groups]]
name = "main"
cases = ["paper_slip"]
gains = ["shipped", "soft"]
variants = ["uncompensated", "again", "identified"]
"""


def _plan(tmp_path, text=PLAN):
    path = tmp_path / "plan.toml"
    path.write_text(textwrap.dedent(text))
    return load_plan(path)


def test_plan_runs_identify_the_slip_and_resume_from_the_store(tmp_path):
    plan = _plan(tmp_path)
    assert len(plan.keys()) == 6
    assert plan.scenario(("paper_slip", "soft", "again")).controller.gains.k2 == pytest.approx(
        plan.gains("shipped").k2 / 2)
    lines = []
    store = ResultStore(tmp_path / "store")
    runs, slips = run_plan(plan, store, None, lines.append)
    assert "2 tasks (2 runs): 0 already" in lines[0]  # "again" is "uncompensated": run once per gain set
    # the file's true slip is sigma = 0.1: the fit of the uncompensated log finds it, the told run tracks
    for gains in ("shipped", "soft"):
        slip = slips[("paper_slip", gains, "identified")]
        assert slip["sigma"] == pytest.approx(0.1, abs=0.01)
        told = runs[("paper_slip", gains, "identified")].result
        assert told.sigma_est[0, -1] == pytest.approx(slip["sigma"])
        assert runs[("paper_slip", gains, "again")] is runs[("paper_slip", gains, "uncompensated")]
    resumed = []
    again, _ = run_plan(plan, store, None, resumed.append)
    assert [line.endswith(", 0 to run") for line in resumed] == [True, True]  # both stages from the store
    for key, rec in runs.items():  # the store gives back the very arrays
        assert all(np.array_equal(getattr(rec.result, k), getattr(again[key].result, k)) for k in rec.result.signals)
        assert rec.result.scenarios[0] == again[key].result.scenarios[0]


@pytest.mark.parametrize("change, message", [
    (('variants = ["uncompensated", "again", "identified"]', 'variants = ["fast"]'),
     "plan: groups[0].variants: 'fast' is not a table of [plan.variants]"),
    (('source = "uncompensated"', 'source = "identified"'), "'identified' is itself identified"),
    (("k2_scale = 0.5", "k2_scale = -1.0"), "plan.gains.soft.k2_scale: must be > 0"),
    (('kind = "plan"', 'kind = "grid"'), "plan: required with kind"),
])
def test_bad_plans_are_one_line_errors(tmp_path, change, message):
    with pytest.raises(UserError, match="^[^\n]*$") as err:
        _plan(tmp_path, PLAN.replace(*change))
    assert message in str(err.value)


def test_the_physics_report_plan_loads():
    from verify.physics.report import PLAN as REPORT

    plan = load_plan(REPORT)
    keys = plan.keys()
    assert len(keys) == len(set(keys)) > 90
    assert {v for _, _, v in keys} == set(plan.plan.variants)  # every variant is run
    with pytest.raises(UserError, match="plan"):
        from verify.campaign.spec import load_spec
        load_spec(REPORT)
