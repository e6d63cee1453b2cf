"""Every ``--json`` output is strict JSON (no ``Infinity`` or ``NaN``, which `python -m json.tool` would let
through): "never" and other non-finite values are ``null``, written by the one writer `common.files.json_text`.
The commands run in this process (their ``main``), as ``python -m`` would run them."""
import json

import pytest
from test_scenario import GOOD

from common.cli import run

NEVER_SETTLES = GOOD.replace('name = "t"', 'name = "never"').replace("duration = 5.0", "duration = 0.5")


def _strict(constant):
    raise AssertionError(f"not JSON: {constant}")


def _valid_json(path):
    return json.loads(path.read_text(), parse_constant=_strict)


def _run(main, args):
    assert run(main, args) == 0


def test_simulate_json_writes_null_for_never(tmp_path):
    scenario, out = tmp_path / "never.toml", tmp_path / "m.json"
    scenario.write_text(NEVER_SETTLES)
    from verify.sim.simulate import main

    _run(main, [str(scenario), "--json", str(out)])
    data = _valid_json(out)
    assert data["never"]["settle_2mm"] is None   # 0.5 s is too short to settle: "never", not Infinity
    assert data["never"]["ss_peak"] > 0


def test_physics_run_json_is_valid(tmp_path):
    pytest.importorskip("mujoco")
    scenario, out = tmp_path / "never.toml", tmp_path / "m.json"
    scenario.write_text(NEVER_SETTLES)
    from verify.physics.__main__ import main

    _run(main, ["run", str(scenario), "--json", str(out)])
    assert _valid_json(out)["never"]["settle_2mm"] is None


def test_the_writer_refuses_nothing_and_writes_no_infinity():
    from common.files import json_text

    text = json_text({"a": [float("inf"), float("-inf"), float("nan"), 1.5], "b": {"c": 2}})
    assert "Infinity" not in text and "NaN" not in text
    assert json.loads(text) == {"a": [None, None, None, 1.5], "b": {"c": 2}}
