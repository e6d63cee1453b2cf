"""Every C block of the README and docs/ compiles, as written, against the generated C, at 20 Hz and at
100 Hz, in double and in float: one translation unit per block, with only the user's own functions
(read_pose, set_wheels, ...) declared by a test-side prelude. A block that passes a period to the
estimator or the ramp takes it from ASMC_TUNED_RATE_HZ (a DT defined once from it), never a number."""
import json
import re
import subprocess
from pathlib import Path

import pytest

from codegen.gains_header import gains_header
from derivations.gains import load_gains
from derivations.period_loop import Loop, calls
from tests.conftest import require_tool

ROOT = Path(__file__).resolve().parents[1]
GENERATED = ROOT / "codegen" / "generated"
FLAGS = ["-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-c"]
PRELUDE = """#include "antislip_smc.h"
/* The user's own functions the documented loops call (declared only: each block compiles alone). */
asmc_pose read_pose(void);
void read_gravity_body(asmc_real gravity[3]);
asmc_real now(void);
asmc_reference reference_at(asmc_real t);
void set_wheels(asmc_real left, asmc_real right);
void log_fault(int code);
asmc_real slip_estimate_sigma(void);
asmc_real slip_estimate_left(void);
asmc_real slip_estimate_right(void);
"""
PERIOD_ARGUMENT = {"asmc_estimator_update": 3, "asmc_estimator_update_imu": 4, "asmc_aid_rule_update": 8,
                   "asmc_ramp": 4}
"""Functions taking the control period, and the index of that argument."""


def doc_files():
    """The Markdown a user reads: the README and everything under docs/ (wherever the blocks move)."""
    return [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]


def c_blocks():
    """(file:line, code) of every ```c block."""
    out = []
    for path in doc_files():
        text = path.read_text(encoding="utf-8")
        for m in re.finditer(r"^```c\n(.*?)^```", text, flags=re.S | re.M):
            out.append((f"{path.relative_to(ROOT)}:{text[:m.start()].count(chr(10)) + 1}", m.group(1)))
    return out


def call_arguments(code, function):
    """The argument texts of every call of ``function`` in ``code`` (parentheses matched)."""
    calls = []
    for m in re.finditer(rf"\b{function}\s*\(", code):
        depth, args, current = 1, [], ""
        for ch in code[m.end():]:
            if ch == "(":
                depth += 1
            elif ch == ")":
                depth -= 1
                if depth == 0:
                    break
            if ch == "," and depth == 1:
                args.append(current.strip())
                current = ""
            else:
                current += ch
        calls.append(args + [current.strip()])
    return calls


def test_the_docs_have_the_firmware_loops():
    """Among them the field loop's whole call order (`derivations.period_loop`, with every optional stage; the
    order verify/physics runs with ``estimate.mode = "imu"``; tests/test_period_loop.py checks each block's order)."""
    blocks = c_blocks()
    order = tuple(f"{name}(" for name in calls(Loop(estimate="imu", law="blend", turn_limit=True, ramp="turn_first")))
    assert len(blocks) >= 4
    assert any(all(f in code for f in order) and [code.index(f) for f in order] == sorted(code.index(f) for f in order)
               for _, code in blocks)


@pytest.mark.parametrize("where, code", c_blocks(), ids=[w for w, _ in c_blocks()])
def test_a_period_comes_from_the_tuned_rate_defined_once(where, code):
    defines = re.findall(r"^#define DT\b(.*)$", code, flags=re.M)
    assert len(defines) <= 1, f"{where}: DT defined {len(defines)} times"
    for function, index in PERIOD_ARGUMENT.items():
        for args in call_arguments(code, function):
            period = args[index]
            assert period == "DT" or "ASMC_TUNED_RATE_HZ" in period, f"{where}: {function}(... {period} ...)"
            if period == "DT":
                assert defines and "ASMC_TUNED_RATE_HZ" in defines[0], f"{where}: DT not from ASMC_TUNED_RATE_HZ"


def _header_at(rate, folder):
    """antislip_smc_gains.h of the shipped gains, relabelled as tuned at ``rate`` Hz alone."""
    data = json.loads((ROOT / "tuning" / "gains.json").read_text())
    data["tuned_for"]["rates_hz"] = [rate]
    for s in data["tuned_for"]["scenarios"]:
        s["rate_hz"] = rate
    data.pop("tuning_record", None)
    gains_file = folder / "gains.json"
    gains_file.write_text(json.dumps(data))
    (folder / "antislip_smc_gains.h").write_text(gains_header(load_gains(gains_file), gains_file.name))


@pytest.mark.parametrize("rate", [20.0, 100.0])
@pytest.mark.parametrize("precision", ["double", "float"])
def test_every_doc_c_block_compiles_against_the_generated_c(tmp_path, rate, precision):
    require_tool("gcc")
    (tmp_path / "doc_prelude.h").write_text(PRELUDE)
    header = (GENERATED / "antislip_smc_gains.h").read_text()
    if f"#define ASMC_TUNED_RATE_HZ ASMC_LITERAL({rate!r})" not in header:
        _header_at(rate, tmp_path)  # beside the block: found before codegen/generated's
    flags = FLAGS + (["-DASMC_SINGLE", "-Wdouble-promotion"] if precision == "float" else [])
    problems = []
    for n, (where, code) in enumerate(c_blocks()):
        source = tmp_path / f"block{n}.c"
        source.write_text(code)
        proc = subprocess.run(["gcc", *flags, "-include", str(tmp_path / "doc_prelude.h"), f"-I{GENERATED}",
                               str(source), "-o", str(tmp_path / f"block{n}.o")], capture_output=True, text=True)
        if proc.returncode != 0:
            problems.append(f"{where} ({rate:g} Hz, {precision}):\n{proc.stderr}")
    assert not problems, "\n".join(problems)
    if rate != 100.0:
        assert "ASMC_LITERAL(20.0)" in (tmp_path / "antislip_smc_gains.h").read_text()
