"""Processor-in-the-loop check: the generated C, cross-built for a Cortex-M4F, run under QEMU.

``python -m verify.c.pil`` builds ``codegen/generated/*.c`` with the firmware flags
(`TARGET_FLAGS`, ``-DASMC_SINGLE``), links them with the bare-metal harness in
``verify/c/pil_src/`` for QEMU's ``mps2-an386`` board (Cortex-M4 with FPU), runs ``asmc_control``
on a fixed set of inputs (`pil_inputs`: normal states, s = 0, theta_e near +-pi, sigma = 0,
tiny and large errors, NaN/Inf, invalid gains, the singular set) and compares every result
with ``derivations.numeric`` on the same float32 inputs: |a - b| <= 1e-4 max(1, |b|), and on
error the documented code and a {0, 0} command. It then reports

* ``.text`` of the drop-in code (``arm-none-eabi-size``), and of ``asmc_control`` with every
  library function it can reach in the linked firmware;
* the worst-case stack of ``asmc_control`` (`verify.c.m4_stack`: ``.su`` frames summed along
  the deepest call chain), beside the stack the calls really used on the target (painted);
* a cycle estimate per call (`verify.c.m4_cycles`: QEMU instruction trace x Cortex-M4 TRM
  cycle table), against a 2 us @ 168 MHz (336 cycles) budget per call.

The hand-written copy of the law (codegen/reference/asmc_handwritten.c), when present, runs on
the target too: checked against the same reference, and traced as the cycle baseline.

The input header is generated into ``build/pil/`` at build time (never committed).
"""
import argparse
import json
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from common.cli import run
from common.errors import UserError
from common.files import write_atomic

from . import m4_cycles, m4_stack
from .pil_build import (
    BUILD,
    GENERATED,
    HARNESS,
    HARNESS_SOURCES,
    TARGET_FLAGS,
    TIMED,
    Build,
    _compile,
    _link,
    _tool,
    build,
    cycle_costs,
    run_qemu,
    text_sizes,
    trace,
)
from .pil_inputs import float32_value, inputs_header, pil_inputs, reference

__all__ = ["BUILD", "GENERATED", "HARNESS", "HARNESS_SOURCES", "TARGET_FLAGS", "TIMED", "Build", "_compile", "_link",
           "_tool", "build", "cycle_costs", "run_qemu", "text_sizes", "trace", "inputs_header", "pil_inputs",
           "reference", "TOLERANCE", "CLOCK_HZ", "BUDGET_S", "CODES", "TargetResult", "parse_output",
           "relative_errors", "plot_errors", "compare", "summarize_cycles", "main", "print_cycles", "ROOT"]
"""The PIL check's names, with the build's and the inputs' (other checks and the benchmarks import them here)."""

ROOT = Path(__file__).resolve().parents[2]
TOLERANCE = 1e-4
"""Float build vs the double reference: |a - b| <= TOLERANCE * max(1, |b|)."""
CLOCK_HZ = 168e6
BUDGET_S = 2e-6
CODES = {0: "ASMC_OK", -1: "ASMC_ERR_NONFINITE", -2: "ASMC_ERR_GAINS", -3: "ASMC_ERR_SINGULAR"}


@dataclass
class TargetResult:
    """One result line of the target: code, command and the stack bytes the call used."""

    code: int
    v: float
    omega: float
    stack: int


def parse_output(text, n_cases, tag="R"):
    """(singular threshold, [TargetResult]) from the PIL program's output.

    ``tag`` "R" reads the generated code's results, "H" the hand-written copy's (None if absent).
    """
    eps, results = None, {}
    for line in text.splitlines():
        parts = line.split()
        if parts[:1] == ["EPS"]:
            eps = float32_value(int(parts[1], 16))
        elif parts[:1] == [tag] and len(parts) == 6:
            results[int(parts[1], 16)] = TargetResult(int(parts[2]), float32_value(int(parts[3], 16)),
                                                      float32_value(int(parts[4], 16)), int(parts[5], 16))
    if tag != "R" and not results:
        return eps, None
    if eps is None or sorted(results) != list(range(n_cases)):
        raise UserError(f"PIL output incomplete: {len(results)} of {n_cases} {tag} results")
    return eps, [results[i] for i in range(n_cases)]


def relative_errors(expected, results):
    """max over (v, omega) of |a - b| / max(1, |b|) per input; NaN where the code is not ASMC_OK."""
    out = []
    for (code, v, omega), got in zip(expected, results):
        if code != 0 or got.code != 0:
            out.append(math.nan)
        else:
            out.append(max(abs(got.v - v) / max(1.0, abs(v)), abs(got.omega - omega) / max(1.0, abs(omega))))
    return out


def plot_errors(cases, expected, results, path):
    """PNG: relative error of every ASMC_OK input by category, error-code inputs marked, tolerance line."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    errors = relative_errors(expected, results)
    labels = sorted({c.label.split()[0] for c in cases})
    fig, ax = plt.subplots(figsize=(8, 3.5))
    for k, label in enumerate(labels):
        idx = [i for i, c in enumerate(cases) if c.label.split()[0] == label]
        ok = [i for i in idx if not math.isnan(errors[i])]
        ax.scatter([k] * len(ok), [max(errors[i], 1e-12) for i in ok], s=12, color="C0")
        bad = [i for i in idx if math.isnan(errors[i])]
        if bad:
            match = all(results[i].code == expected[i][0] for i in bad)
            ax.scatter([k], [3e-12], marker="s" if match else "x", color="C2" if match else "C3", s=30)
    ax.axhline(TOLERANCE, color="k", ls="--", label=f"tolerance {TOLERANCE:g}")
    ax.set_yscale("log")
    ax.set_ylim(1e-12 / 2, 1e-3)
    ax.set_xticks(range(len(labels)), labels, rotation=30, ha="right", fontsize=8)
    ax.set_ylabel("|target - Python| / max(1, |Python|)")
    ax.set_title("Cortex-M4F under QEMU vs derivations.numeric (green square: error codes all match)", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def compare(cases, expected, results):
    """(list of problems, max relative error over the ASMC_OK cases)."""
    problems, worst = [], 0.0
    for i, (case, (code, v, omega), got) in enumerate(zip(cases, expected, results)):
        where = f"input {i} ({case.label})"
        if got.code != code:
            problems.append(f"{where}: code {got.code} ({CODES.get(got.code, '?')}), expected {code} ({CODES[code]})")
            continue
        if code != 0:
            if got.v != 0.0 or got.omega != 0.0:
                problems.append(f"{where}: error {code} but command ({got.v}, {got.omega}), not (0, 0)")
            continue
        for name, a, b in (("v", got.v, v), ("omega", got.omega, omega)):
            err = abs(a - b) / max(1.0, abs(b))
            worst = max(worst, err)
            if not err <= TOLERANCE:
                problems.append(f"{where}: {name} = {a!r} on target, {b!r} in Python (error {err:.2e})")
    return problems, worst


def summarize_cycles(costs, cases, codes):
    """{row: {profile: (median, max)}}; asmc_control over the ASMC_OK calls only, also without
    the unwrapped-heading inputs (|theta| in the thousands: newlib's slow argument reduction)."""
    out = {}
    groups = {}
    for law in ("asmc_control", "asmc_handwritten"):
        calls = [c for c in costs if c.function == law]
        ok = [(c, case) for c, case, code in zip(calls, cases, codes) if code == 0]
        if law == "asmc_control":
            groups[law] = [c for c, _ in ok]
        if ok:
            groups[f"{law}, wrapped headings"] = [c for c, case in ok if case.label != "large heading"]
    for name in ("pil_baseline_sincos", "pil_baseline_transcendentals"):
        groups[name] = [c for c in costs if c.function == name]
    for name, calls in groups.items():
        out[name] = {p: (float(np.median([c.cycles[p] for c in calls])), max(c.cycles[p] for c in calls))
                     for p in m4_cycles.PROFILES}
        out[name]["instructions"] = (float(np.median([c.instructions for c in calls])),
                                     max(c.instructions for c in calls))
    return out


def main(argv=None):
    """``python -m verify.c.pil [--no-timing] [--timeout S] [--build DIR]``."""
    parser = argparse.ArgumentParser(prog="python -m verify.c.pil", description=__doc__.split("\n")[0])
    parser.add_argument("--no-timing", action="store_true", help="skip the instruction trace (cycle estimate)")
    parser.add_argument("--timeout", type=float, default=60.0, help="seconds per QEMU run (default 60)")
    parser.add_argument("--build", type=Path, default=BUILD, help="build folder (default build/pil)")
    args = parser.parse_args(argv)
    if not args.timeout > 0:
        raise UserError(f"--timeout must be > 0, got {args.timeout}")
    t0 = time.perf_counter()
    cases = pil_inputs()
    print(f"cross-compiling codegen/generated/*.c for Cortex-M4F: arm-none-eabi-gcc {' '.join(TARGET_FLAGS)}",
          flush=True)
    b = build(cases, args.build)
    print(f"running {len(cases)} inputs on qemu-system-arm -M mps2-an386 ...", flush=True)
    output = run_qemu(b.elf, args.timeout)
    eps, results = parse_output(output, len(cases))
    expected = reference(cases, eps)
    problems, worst = compare(cases, expected, results)
    _, hand = parse_output(output, len(cases), "H")
    if hand is not None:
        hand_problems, hand_worst = compare(cases, expected, hand)
        problems += [f"hand-written copy: {p}" for p in hand_problems]
    n_ok = sum(1 for e in expected if e[0] == 0)
    counts = {name: sum(1 for e in expected if e[0] == code) for code, name in CODES.items()}
    print(f"  {len(cases)} inputs: " + ", ".join(f"{n} {name}" for name, n in counts.items()))
    print(f"  max relative error (|a-b|/max(1,|b|)) over {n_ok} ASMC_OK results: {worst:.2e} (tolerance {TOLERANCE:g})")
    if hand is not None:
        print(f"  the hand-written copy (codegen/reference/) on the target: max relative error {hand_worst:.2e}, "
              f"{len(hand_problems)} mismatches")
    print(f"  singular threshold on target: 1 + c X_e < {eps:g}")
    for p in problems[:20]:
        print(f"  MISMATCH {p}")

    size = text_sizes(b)
    print(f"flash: .text {size['objects']} B in the generated objects (every API function; asmc_control + "
          f"asmc_law {size['law']} B); asmc_control alone "
          f"linked with what it reaches: .text {size['text']} B + .rodata {size['rodata']} B "
          f"(+ .data {size['data']} B, newlib's errno state); {len(size['functions'])} functions: "
          + ", ".join(size["functions"]))
    bound = m4_stack.worst_case("asmc_control", m4_stack.functions_of(b.elf), m4_stack.read_su(b.folder / "obj"))
    measured = max(r.stack for r in results)
    wrapped = max(r.stack for r, case in zip(results, cases) if case.label != "large heading")
    painted = f"measured on target (painted): {measured} B, {wrapped} B without the unwrapped-heading inputs"
    if bound.total is None:
        print(f"stack: static bound unknown ({bound.reason}); {painted}")
    else:
        chain = " -> ".join(f"{n} {s} B ({src})" for n, s, src in bound.chain)
        print(f"stack: worst case {bound.total} B = {chain}; {painted}")

    figures = {"inputs": len(cases), "ok_results": n_ok, "max_relative_error": worst, "tolerance": TOLERANCE,
               "mismatches": len(problems), "flash": size, "stack_worst_case": bound.total,
               "stack_chain": bound.chain, "stack_measured": measured, "stack_measured_wrapped": wrapped}
    if not args.no_timing:
        print("tracing every executed instruction under QEMU (-singlestep -d exec) ...", flush=True)
        summary = summarize_cycles(cycle_costs(b, args.timeout), cases, [e[0] for e in expected])
        print_cycles(summary)
        figures["cycles"] = summary
        figures["cycle_budget"] = BUDGET_S * CLOCK_HZ
    plot_errors(cases, expected, results, b.folder / "pil_errors.png")
    write_atomic(b.folder / "summary.json", json.dumps(figures, indent=1, default=float) + "\n")
    print(f"plot: {b.folder / 'pil_errors.png'}; figures: {b.folder / 'summary.json'}")
    print(f"done in {time.perf_counter() - t0:.1f} s")
    return 1 if problems else 0


def print_cycles(summary):
    """Table of the cycle estimate beside the budget (336 cycles = 2 us @ 168 MHz)."""
    budget = BUDGET_S * CLOCK_HZ
    print(f"Cortex-M4 cycle estimate (QEMU instruction trace x Cortex-M4 TRM cycle table, zero-wait memory; "
          f"budget {budget:.0f} cycles = 2 us @ 168 MHz):")
    print(f"  {'function':36s} {'instr med/max':>14s} " + " ".join(f"{p + ' med/max':>16s}" for p in m4_cycles.PROFILES)
          + f" {'us @168MHz (nominal max)':>25s}")
    for name, row in summary.items():
        ins = row["instructions"]
        cells = " ".join(f"{row[p][0]:>7.0f}/{row[p][1]:<8d}" for p in m4_cycles.PROFILES)
        print(f"  {name:36s} {ins[0]:>6.0f}/{ins[1]:<7d} {cells} {row['nominal'][1] / CLOCK_HZ * 1e6:>25.2f}")
    for row in ("asmc_control", "asmc_control, wrapped headings"):
        worst = summary[row]["nominal"][1]
        verdict = "within" if worst <= budget else "OVER"
        print(f"  {row}: worst case {worst} cycles = {worst / CLOCK_HZ * 1e6:.2f} us @ 168 MHz, "
              f"{verdict} the 2 us budget")


if __name__ == "__main__":
    sys.exit(run(main))
