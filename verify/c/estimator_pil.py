"""Processor-in-the-loop check of the online slip estimator on a Cortex-M4F (QEMU mps2-an386).

``python -m verify.c.estimator_pil [--steps N]`` cross-builds ``codegen/generated/*.c`` with the
firmware flags of `verify.c.pil` (float, ``-DASMC_SINGLE``) and ``verify/c/pil_src/
estimator_pil_main.c``, runs ``asmc_estimator_update`` under QEMU on the first N steps of a
simulated closed-loop run (``online_circle_longitudinal``: the measured poses and applied wheel
speeds of `verify.sim.simulate`) followed by error rows (NaN pose, Inf wheel, dt = 0, a 0.5 m
jump), and compares every estimate with `derivations.estimator_numeric` fed the same float32
inputs (|a - b| <= 1e-4 max(1, |b|), equal codes). It then reports the worst-case stack
(`verify.c.m4_stack`, ``.su`` frames along the deepest call chain) beside the painted stack, the
``.text`` of the estimator objects, and a cycle estimate per call (`verify.c.m4_cycles`: QEMU
instruction trace x Cortex-M4 TRM cycle counts, zero-wait memory).
"""
import argparse
import sys
from pathlib import Path

import numpy as np

from codegen.gains_header import load_gains_file
from common.cli import run
from common.errors import UserError
from derivations.estimator_numeric import estimator_init, estimator_update

from . import pil_check
from .estimator_sil import closed_loop_runs
from .pil_build import build_program, estimator_text_bytes, float_rows_header, function_cycles, parse_rows

ROOT = Path(__file__).resolve().parents[2]
BUILD = ROOT / "build" / "estimator_pil"
TOLERANCE = 1e-4
VEHICLE = (0.3, 1.0)


def inputs(steps=120):
    """(rows (n, 6) as float32 values, labels): a closed-loop run's first steps, then error rows."""
    name, rows, _, _ = [r for r in closed_loop_runs(quick=True) if r[0] == "online_circle_longitudinal"][0]
    rows = rows[:steps].copy()
    last = rows[-1]
    extra = [last + [0.01, 0, 0, 0, 0, 0], np.r_[np.nan, last[1:]], np.r_[last[:3], np.inf, last[4:]],
             np.r_[last[:5], 0.0], np.r_[last[0] + 0.5, last[1:]], last + [0.02, 0.0, 0.0, 0, 0, 0]]
    labels = ["closed loop"] * len(rows) + ["step", "NaN pose", "Inf wheel", "dt = 0", "0.5 m jump", "after jump"]
    out = np.vstack([rows, extra]).astype(np.float32).astype(np.float64)
    return out, labels


def reference(rows, params=None):
    """(codes, estimates (n, 3)) of the Python reference along the rows, from init, with the
    parameters the firmware is built with (``ASMC_TUNED_ESTIMATOR_PARAMS``: gains.json's ``estimator``)."""
    params = params or load_gains_file()[0].estimator_params()
    _, state = estimator_init(params, VEHICLE)
    codes, est = [], []
    for r in rows:
        code, state, e, _ = estimator_update(state, r[None, :3], r[None, 3:5], r[5], params, VEHICLE)
        codes.append(int(code[0]))
        est.append([x[0] for x in e])
    return codes, np.array(est)


def inputs_header(rows):
    return float_rows_header(rows, "verify/c/estimator_pil.py", "EST_N", "estimator_inputs")


def build(rows, folder=BUILD):
    """Cross-build the PIL program (and its instruction-trace variant) for ``rows``; (folder, elf, trace elf)."""
    return build_program(folder, "estimator_inputs.h", inputs_header(rows), "estimator_pil_main.c", "estimator_pil")


def parse(text, n):
    return parse_rows(text, n, "E", 3, "estimator")


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m verify.c.estimator_pil", description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=120, help="closed-loop steps to run (default 120)")
    parser.add_argument("--timeout", type=float, default=120.0)
    parser.add_argument("--build", type=Path, default=BUILD)
    args = parser.parse_args(argv)
    if args.steps < 2:
        raise UserError(f"--steps: must be >= 2, got {args.steps}")
    print("simulating the closed-loop run ...", file=sys.stderr, flush=True)
    rows, labels = inputs(args.steps)
    codes, expected = reference(rows)
    r = pil_check.run_against(rows, labels, codes, expected, lambda rows: build(rows, args.build), parse, TOLERANCE,
                              args.timeout, "asmc_estimator_update")
    text = estimator_text_bytes(r.folder)
    costs = function_cycles(r.trace_elf, "asmc_estimator_update", args.timeout * 4)
    ok_calls = [c.cycles["nominal"] for c, code in zip(costs, codes) if code == 0][1:]  # skip the storing first call
    print("\n".join(pil_check.verdict_lines("estimator", f"{len(rows)} updates", r, TOLERANCE)))
    print(f"  .text of asmc_estimator.o + asmc_estimator_casadi.o: {text} B")
    print(pil_check.stack_line(r))
    if ok_calls:
        print(pil_check.cycles_line(ok_calls))
    return 1 if r.bad else 0


if __name__ == "__main__":
    sys.exit(run(main))
