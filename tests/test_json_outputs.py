"""Every ``--json`` output is valid JSON (`python -m json.tool` reads it): "never" and other
non-finite values are ``null``, written by the one writer `common.files.json_text`."""
import json
import subprocess
import sys
from pathlib import Path

import pytest
from test_scenario import GOOD

ROOT = Path(__file__).resolve().parents[1]
NEVER_SETTLES = GOOD.replace('name = "t"', 'name = "never"').replace("duration = 5.0", "duration = 0.5")


def _valid_json(path):
    proc = subprocess.run([sys.executable, "-m", "json.tool", str(path)], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    return json.loads(path.read_text())


def _run(args, tmp_path):
    proc = subprocess.run([sys.executable, "-m", *args], capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr


def test_simulate_json_writes_null_for_never(tmp_path):
    scenario, out = tmp_path / "never.toml", tmp_path / "m.json"
    scenario.write_text(NEVER_SETTLES)
    _run(["verify.sim.simulate", str(scenario), "--json", str(out)], tmp_path)
    data = _valid_json(out)
    assert data["never"]["settle_2mm"] is None   # 0.5 s is too short to settle: "never", not Infinity
    assert data["never"]["ss_peak"] > 0


def test_physics_run_json_is_valid(tmp_path):
    pytest.importorskip("mujoco")
    scenario, out = tmp_path / "never.toml", tmp_path / "m.json"
    scenario.write_text(NEVER_SETTLES)
    _run(["verify.physics", "run", str(scenario), "--json", str(out)], tmp_path)
    assert _valid_json(out)["never"]["settle_2mm"] is None


def test_the_writer_refuses_nothing_and_writes_no_infinity():
    from common.files import json_text

    text = json_text({"a": [float("inf"), float("-inf"), float("nan"), 1.5], "b": {"c": 2}})
    assert "Infinity" not in text and "NaN" not in text
    assert json.loads(text) == {"a": [None, None, None, 1.5], "b": {"c": 2}}
