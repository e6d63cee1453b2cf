"""Cortex-M4F build and processor-in-the-loop run of the generated C (verify/c/pil.py).

The cycle and stack models are checked on hand-made programs (no tools needed); the
cross-compile needs arm-none-eabi-gcc, the PIL run also qemu-system-arm (both skip locally
when missing and fail under CI=true).
"""
import math
import re
import struct
import subprocess

import numpy as np
import pytest
from conftest import require_tool

from verify.c import m4_cycles, m4_stack, pil

I = m4_cycles.Instruction


@pytest.mark.parametrize("mnemonic, operands, taken, profile, expected", [
    ("vdiv.f32", "s0, s1, s2", False, "nominal", 14),        # TRM Table 7-1
    ("vfma.f32", "s0, s1, s2", False, "nominal", 3),
    ("vadd.f32", "s0, s1, s2", False, "low", 1),
    ("push", "{r4, r5, r6, r7, lr}", False, "nominal", 6),   # 1 + N
    ("pop", "{r4, pc}", True, "nominal", 5),                  # 1 + N + P
    ("vpush", "{d8-d9}", False, "nominal", 5),                # two doubles = 4 words
    ("bne.n", "120 <f+0x20>", True, "high", 4),               # 1 + P
    ("bne.n", "120 <f+0x20>", False, "high", 1),
    ("bl", "200 <g>", True, "low", 2),
    ("ldr", "r0, [r1]", False, "low", 1),
    ("ldr", "r0, [r1]", False, "nominal", 2),
    ("vldreq", "s15, [r3]", False, "nominal", 2),             # IT-block suffix stripped
    ("vmov", "r0, r1, d0", False, "nominal", 2),
])
def test_cycle_table_follows_the_cortex_m4_trm(mnemonic, operands, taken, profile, expected):
    assert m4_cycles.cycles(I(4, mnemonic, operands), taken, profile) == expected


def test_call_costs_count_the_callee_until_the_return_address():
    program = {0x100: I(4, "bl", "200 <f>"), 0x104: I(2, "nop", ""),
               0x200: I(2, "push", "{lr}"), 0x202: I(4, "vdiv.f32", "s0, s0, s1"), 0x206: I(2, "pop", "{pc}")}
    trace = [0x100, 0x200, 0x202, 0x206, 0x104, 0x100, 0x200, 0x202, 0x206, 0x104]
    costs = m4_cycles.call_costs(trace, program, {"f": (0x200, 8)}, ["f"])
    assert [c.instructions for c in costs] == [3, 3]
    # push {lr} 2 + vdiv 14 + pop {pc} (1 + 1 + P), P = 2 nominal
    assert costs[0].cycles["nominal"] == 2 + 14 + 4
    assert costs[0].cycles["low"] == 2 + 14 + 3


def test_a_block_level_trace_is_detected():
    program = {0x10: I(2, "movs", "r0, #1"), 0x12: I(2, "adds", "r0, #1"), 0x14: I(2, "bx", "lr"),
               0x40: I(2, "nop", "")}
    assert m4_cycles.non_control_jumps([0x10, 0x12, 0x14, 0x40], program) == 0
    assert m4_cycles.non_control_jumps([0x10, 0x14, 0x40], program) == 1   # 0x12 not logged


def test_trace_addresses_parse_qemu_exec_lines():
    log = ("Trace 0: 0x7f9a94000100 [00800408/0000058c/00000110/ff000201] Reset_Handler\n"
           "Chain 0: 0x1 [x]\nTrace 0: 0x7f9a940097c0 [00800400/00000040/00000010/ff000201] asmc_control\n")
    assert m4_cycles.trace_addresses(log) == [0x58C, 0x40]


def _graph(edges, frames, indirect=()):
    return {n: m4_stack.Function(n, frames.get(n, 0), set(edges.get(n, ())), n in indirect) for n in frames}


def test_worst_case_stack_sums_the_deepest_chain():
    functions = _graph({"a": ["b", "c"], "c": ["d"]}, {"a": 999, "b": 24, "c": 32, "d": 8})
    bound = m4_stack.worst_case("a", functions, {"a": (16, "static")})   # .su wins over disassembly
    assert bound.total == 56 and [n for n, _, _ in bound.chain] == ["a", "c", "d"]
    assert bound.chain[0][2] == ".su" and bound.chain[1][2] == "disassembly"


@pytest.mark.parametrize("edges, indirect, reason", [
    ({"a": ["b"], "b": ["a"]}, (), "recursion"),
    ({"a": ["b"]}, ("b",), "indirect"),
])
def test_worst_case_stack_is_unknown_with_recursion_or_indirect_calls(edges, indirect, reason):
    bound = m4_stack.worst_case("a", _graph(edges, {"a": 8, "b": 8}, indirect), {})
    assert bound.total is None and reason in bound.reason


def test_stack_frames_from_disassembly(monkeypatch):
    # push 3 words, vpush 2 doubles, sub sp #24: 12 + 16 + 24 bytes; one call, one internal branch
    text = ("00000100 <f>:\n 100:\tb530      \tpush\t{r4, r5, lr}\n 102:\ted2d 8b04 \tvpush\t{d8-d9}\n"
            " 106:\tb086      \tsub\tsp, #24\n 108:\tf000 f800 \tbl\t200 <g>\n"
            " 10c:\td1f8      \tbne.n\t100 <f>\n 10e:\te7fe      \tb.n\t108 <f+0x8>\n")
    monkeypatch.setattr(m4_stack.subprocess, "run", lambda *a, **k: type("R", (), {"stdout": text})())
    parsed = m4_stack.functions_of("unused.elf")
    assert parsed["f"].frame == 12 + 16 + 24 and parsed["f"].calls == {"g"} and not parsed["f"].indirect


def test_pil_inputs_are_fixed_float32_and_cover_every_category():
    cases = pil.pil_inputs()
    assert pil.inputs_header(cases) == pil.inputs_header(pil.pil_inputs())   # bit-exact, NaN included
    assert 50 <= len(cases) <= 200
    for case in cases:
        assert len(case.values) == 16
        for v in case.values:
            assert math.isnan(v) or float(np.float32(v)) == v
    labels = {c.label.split()[0] for c in cases}
    assert {"normal", "sigma=0", "s=0", "theta_e~pi", "tiny", "large", "nonfinite", "bad", "singular"} <= labels
    codes = [e[0] for e in pil.reference(cases, 1e-3)]
    assert codes.count(0) >= 100 and codes.count(-1) >= 10 and codes.count(-2) >= 8 and codes.count(-3) >= 3
    # each category of bad input maps to its documented code
    for case, code in zip(cases, codes):
        if case.label.startswith("nonfinite") or case.label == "overflow":
            assert code == -1, case
        elif case.label.startswith("bad gain"):
            assert code == -2, case
        elif case.label == "singular":
            assert code == -3, case


def test_inputs_header_holds_the_exact_bits():
    cases = pil.pil_inputs()[:3]
    text = pil.inputs_header(cases)
    rows = re.findall(r"\{(0x[^}]*)\}", text)
    assert len(rows) == 3
    for case, row in zip(cases, rows):
        words = [int(w.rstrip("u"), 16) for w in row.split(", ")]
        assert [struct.unpack("<f", struct.pack("<I", w))[0] for w in words] == list(case.values)


@pytest.fixture(scope="module")
def firmware(tmp_path_factory):
    require_tool("arm-none-eabi-gcc")
    cases = pil.pil_inputs()
    return cases, pil.build(cases, tmp_path_factory.mktemp("pil"))


@pytest.mark.needs_arm
def test_generated_code_cross_compiles_single_precision_for_cortex_m4f(firmware):
    _, b = firmware
    assert "-Werror" in pil.TARGET_FLAGS and "-Wdouble-promotion" in pil.TARGET_FLAGS
    size = pil.text_sizes(b)
    names = size["functions"]
    # the law's own code is part of what asmc_control links (with libm), which fits any M4 flash
    assert 0 < size["law"] < size["text"] < 64 * 1024 and size["law"] < size["objects"]
    assert "asmc_control" in names and "asmc_law" in names and "sinf" in names
    # the generated code must call only float libm (and the C library's memcpy / memset, which the IMU
    # estimator's state copies use) and no software-emulated double arithmetic
    undefined = subprocess.run(["arm-none-eabi-nm", "-u", *map(str, b.generated_objects)], check=True,
                               capture_output=True, text=True).stdout.split()
    external = {u for u in undefined if u not in ("U", "memcpy", "memset") and not u.endswith(":")
                and not u.startswith("asmc_")}
    assert external and all(u.endswith("f") for u in external), external
    assert not [u for u in undefined if u.startswith("__aeabi_d")]
    su = m4_stack.read_su(b.folder / "obj")
    assert su["asmc_control"][1] == "static"
    bound = m4_stack.worst_case("asmc_control", m4_stack.functions_of(b.elf), su)
    assert bound.total is not None and bound.chain[0][0] == "asmc_control"


@pytest.mark.needs_arm
@pytest.mark.needs_qemu
def test_pil_run_on_qemu_matches_the_python_reference(firmware):
    require_tool("qemu-system-arm")
    cases, b = firmware
    output = pil.run_qemu(b.elf, timeout=60)
    eps, results = pil.parse_output(output, len(cases))
    expected = pil.reference(cases, eps)
    problems, worst = pil.compare(cases, expected, results)
    assert not problems, "\n".join(problems[:10])
    assert worst <= pil.TOLERANCE
    assert sum(1 for e in expected if e[0] == 0) >= 100
    if b.handwritten:   # the hand-written copy runs on the target as well: same codes, same numbers
        _, hand = pil.parse_output(output, len(cases), "H")
        hand_problems, _ = pil.compare(cases, expected, hand)
        assert not hand_problems, "\n".join(hand_problems[:10])
    bound = m4_stack.worst_case("asmc_control", m4_stack.functions_of(b.elf), m4_stack.read_su(b.folder / "obj"))
    measured = max(r.stack for r in results)
    assert 0 < measured <= bound.total


@pytest.mark.needs_arm
@pytest.mark.needs_qemu
def test_cycle_estimate_from_the_instruction_trace(firmware):
    require_tool("qemu-system-arm")
    cases, b = firmware
    costs = pil.cycle_costs(b, timeout=120)
    control = [c for c in costs if c.function == "asmc_control"]
    assert len(control) == len(cases)
    summary = pil.summarize_cycles(costs, cases, [e[0] for e in pil.reference(cases, 1e-3)])
    for row in summary.values():
        assert row["low"][1] <= row["nominal"][1] <= row["high"][1]
    # the law calls every transcendental of the baseline and does arithmetic on top
    assert summary["asmc_control"]["nominal"][0] > summary["pil_baseline_transcendentals"]["nominal"][0] * 0.8


@pytest.mark.needs_arm
def test_example_firmware_loop_builds_for_host_and_cortex_m4f_and_tracks(tmp_path):
    require_tool("make")
    require_tool("gcc")
    require_tool("arm-none-eabi-gcc")
    example = pil.ROOT / "codegen" / "example"
    res = subprocess.run(["make", "-C", str(example), f"BUILD={tmp_path}", "all", "run"],
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stdout[-2000:] + res.stderr[-2000:]
    assert (tmp_path / "example_m4.elf").stat().st_size > 0
    errors = [float(m) for m in re.findall(r"position error ([0-9.]+) m  code 0", res.stdout)]
    assert len(errors) >= 5 and errors[-1] < 0.1 * errors[0]   # converges onto the circle
    # ... with the slip the toy board adds, learnt by the online estimator the loop calls first
    estimates = re.findall(r"sigma_hat ([-0-9.]+) \(true ([-0-9.]+)\)  estimator code 0", res.stdout)
    assert len(estimates) == len(errors) and float(estimates[0][0]) == 0.0
    assert abs(float(estimates[-1][0]) - float(estimates[-1][1])) < 1e-3
