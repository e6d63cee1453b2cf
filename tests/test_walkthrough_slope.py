"""docs/walkthrough-slope.md as written: a skid-steer on a 12 deg slope, from its log to C at 20 Hz.

The page's one sh block runs in a scratch folder; the identified slip model must lie within 2
standard errors of the truth the page's robot file gives, the gains and the C must be for the page's
robot and rate, and the C's fixed slip model (``ASMC_TUNED_SLIP_MODEL``) the identified one. The
last step, the generated C in closed loop with that model against the Python simulation, is run
on its own so that its table can be read: the pose must agree to `TOLERANCE`. The page's second
block, the physics check, runs after it in the same folder: the field loop with the prior
identified from the physics log must track better than the robot uncompensated."""
import json
import re
import tomllib
from pathlib import Path

import pytest

from tests.test_docs import _command_lines, _git_status, _sh_blocks
from tests.test_user_workflow import _run
from verify.sim.ground_slip import KINEMATIC_PRIOR

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "walkthrough-slope.md"
CLOSED_LOOP = "asmc closed-loop "
TOLERANCE = 1e-9
"""Largest |C - Python| of the pose (m, rad) over the page's 30 s run at 20 Hz."""


PHYSICS_PEAK = 0.3
"""Largest steady-state peak position error (m) of the physics check's field loop."""


def page_block(writes="slope_robot.toml"):
    blocks = [b for b in _sh_blocks(PAGE.read_text(encoding="utf-8")) if f"cat > {writes}" in b]
    assert len(blocks) == 1, f"the page has one sh block that writes {writes}"
    return blocks[0]


def identified(stdout):
    """{coefficient: (estimate, std err or None when held)} from identify's printed table."""
    out = {}
    for m in re.finditer(r"^(\w+)\s+(-?[0-9.]+)\s+(held|[0-9.]+)(?: at bound)?\s+-?[0-9.]+\s*$", stdout, re.M):
        if m.group(1) in KINEMATIC_PRIOR:  # the 13 coefficient names (other tables have numbered rows)
            out[m.group(1)] = (float(m.group(2)), None if m.group(3) == "held" else float(m.group(3)))
    return out


def test_the_page_ends_with_the_c_closed_loop_and_uses_the_one_cli():
    commands = _command_lines(page_block())
    runs = [c for c in commands if c.startswith("asmc ")]
    assert [c.split()[1] for c in runs] == ["simulate", "identify", "tune", "codegen", "closed-loop"]
    assert commands[-1].startswith(CLOSED_LOOP)


@pytest.mark.slow
def test_slope_walkthrough_as_written_from_a_scratch_folder(tmp_path):
    """simulate --log -> identify (within 2 SE of the truth) -> tune --quick -> codegen at 20 Hz -> closed loop."""
    before = _git_status()
    block = page_block()
    last = _command_lines(block)[-1]
    head = block[:block.rindex(last.split(" --")[0])]  # everything before the closed-loop step
    proc = _run(["bash", "-euo", "pipefail", "-c", head], cwd=tmp_path, timeout=1800)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    robot = tmp_path / "slope_robot"
    truth = KINEMATIC_PRIOR | tomllib.loads((robot / "slope_robot.toml").read_text())["slip"]["model"]
    fit = identified(proc.stdout)
    fitted = {k: v for k, v in fit.items() if v[1] is not None}
    assert {"a_g", "k_0", "i_0", "sigma_0"} <= set(fitted), fit
    for name, (value, se) in fitted.items():
        assert abs(value - truth[name]) <= 2 * se, (name, value, se, truth[name])
    written = tomllib.loads((robot / "slope_slip.toml").read_text())
    assert written["ground"]["slope_deg"] == 12.0 and written["controller"]["rate_hz"] == 20.0
    assert all(written["slip"]["model"][k] == pytest.approx(v[0], abs=1e-5) for k, v in fit.items())
    header = (robot / "c" / "antislip_smc_gains.h").read_text()
    assert "ASMC_LITERAL(20.0)" in header and ".wheel_radius = ASMC_LITERAL(0.15)" in header
    in_c = {m.group(2): float(m.group(1)) for m in re.finditer(r"ASMC_LITERAL\(([-+0-9.e]+)\) /\* (\w+) \*/", header)}
    for name in ("sigma_0", "a_g", "k_0", "i_0"):  # the firmware's fixed model is the identified one
        assert in_c[name] == pytest.approx(written["slip"]["model"][name], rel=1e-12), (name, in_c)
    assert _git_status() == before

    final = _run(["bash", "-euo", "pipefail", "-c", last], cwd=robot, timeout=600)
    assert final.returncode == 0, final.stdout[-3000:] + final.stderr[-3000:]
    assert "closed loop: pass" in final.stdout
    row = re.search(r"^\| \w+\s+\|\s+(\d+) \|\s+(\S+) \|\s+(\S+) \|\s+(\S+) \|", final.stdout, re.M)
    assert row, final.stdout
    steps, pose, _, wheels = int(row.group(1)), float(row.group(2)), float(row.group(3)), float(row.group(4))
    assert steps == 600 and pose <= TOLERANCE and wheels <= TOLERANCE, row.group(0)
    assert _git_status() == before

    physics = _run(["bash", "-euo", "pipefail", "-c", page_block("slope_robot_physics.toml")], cwd=robot, timeout=900)
    assert physics.returncode == 0, physics.stdout[-3000:] + physics.stderr[-3000:]
    runs = json.loads((robot / "physics.json").read_text())  # metrics in m
    bare, field = runs["slope_robot_physics"], runs["physics_run_identified"]
    assert field["ss_peak"] < bare["ss_peak"] and field["ss_rms"] < bare["ss_rms"], (field, bare)
    assert field["ss_peak"] <= PHYSICS_PEAK and field["saturated_steps"] == 0, field
    fitted = tomllib.loads((robot / "slope_physics_slip.toml").read_text())
    assert fitted["estimate"] == {"mode": "imu", "prior": "model"}
    header = (robot / "c_field" / "antislip_smc_gains.h").read_text()
    prior = header[header.index("#define ASMC_TUNED_SLOPE_ESTIMATOR_PARAMS"):].split("}")[0]
    assert f"ASMC_LITERAL({fitted['slip']['model']['a_c']!r})" in prior
    assert _git_status() == before
