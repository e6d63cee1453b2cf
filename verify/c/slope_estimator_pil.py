"""Processor-in-the-loop check of the IMU estimator on a Cortex-M4F (QEMU mps2-an386).

``python -m verify.c.slope_estimator_pil [--seconds S]`` cross-builds ``codegen/generated/*.c`` with
the firmware flags of `verify.c.pil` (float, ``-DASMC_SINGLE``) and ``verify/c/pil_src/
slope_estimator_pil_main.c``, runs ``asmc_estimator_set_reference`` + ``asmc_estimator_update_imu``
(``ASMC_TUNED_SLOPE_ESTIMATOR_PARAMS``) under QEMU on a drive on a 10 deg plane
(`verify.c.slope_estimator_sil.drive_rows`) followed by error rows (NaN pose, Inf wheel, dt = 0,
gravity of length 2, NaN reference), and compares every estimate with
`derivations.slope_estimator_numeric` fed the same float32 inputs (|a - b| <= 1e-3 max(1, |b|),
equal codes). It reports the worst-case stack (`verify.c.m4_stack`) beside the painted stack, the
``.text`` of the estimator objects, and cycles per call (`verify.c.m4_cycles`: QEMU instruction
trace x Cortex-M4 TRM cycle counts, zero-wait memory), for periods inside a window and at a
window's end (the Kalman update) apart.
"""
import sys
from pathlib import Path

import numpy as np

from common.cli import run
from derivations import slope_estimator_numeric as sn

from . import pil_check
from .pil_build import build_program, estimator_text_bytes, float_rows_header, function_cycles, parse_rows
from .slope_estimator_sil import FLOAT_BOUND, drive_rows, reference_sequence

ROOT = Path(__file__).resolve().parents[2]
BUILD = ROOT / "build" / "slope_estimator_pil"
TOLERANCE = FLOAT_BOUND
VEHICLE = (0.3, 1.0)


def inputs(seconds=4.0):
    """(rows (n, 11) as float32 values, labels): a drive, then error rows."""
    rows = drive_rows(seconds)
    last = rows[-1]
    extra, labels = pil_check.error_rows(rows, {"NaN pose": (0, np.nan), "Inf wheel": (6, np.inf), "dt = 0": (8, 0.0),
                                                "NaN reference": (9, np.nan)})
    labels = ["drive"] * len(rows) + labels
    extra.append(np.r_[last[:3], 2 * last[3:6], last[6:]])
    labels.append("gravity of length 2")
    out = np.vstack([rows, extra]).astype(np.float32).astype(np.float64)
    return out, labels


def reference(rows):
    """(codes, estimates (n, 4): sigma, i_left, i_right, chi, window_end (n,)) of the NumPy reference
    from init with `DEFAULT_PARAMS` (the values of ``ASMC_TUNED_SLOPE_ESTIMATOR_PARAMS``)."""
    codes, est, states, _ = reference_sequence(rows, sn.DEFAULT_PARAMS, VEHICLE)
    n_win = states[:, sn.IDX["n_win"]]
    return codes.tolist(), est[:, :4], n_win == 0


def inputs_header(rows):
    return float_rows_header(rows, "verify/c/slope_estimator_pil.py", "SLOPE_N", "slope_inputs")


def build(rows, folder=BUILD):
    """Cross-build the PIL program (and its instruction-trace variant) for ``rows``; (folder, elf, trace elf)."""
    return build_program(folder, "slope_inputs.h", inputs_header(rows), "slope_estimator_pil_main.c",
                         "slope_estimator_pil")


def parse(text, n):
    """[(code, (sigma, i_left, i_right, track_scale), stack bytes)] of the program's output."""
    return parse_rows(text, n, "S", 4, "IMU estimator")


def cycles(trace_elf, codes, window_end, timeout):
    """(cycles of periods inside a window, cycles of periods that end one) of the OK calls (nominal profile)."""
    costs = function_cycles(trace_elf, "asmc_estimator_update_imu", timeout)
    ok = [(c.cycles["nominal"], bool(end)) for c, code, end in zip(costs, codes, window_end) if code == 0]
    return [c for c, end in ok if not end], [c for c, end in ok if end]


def main(argv=None):
    args = pil_check.drive_options("python -m verify.c.slope_estimator_pil", __doc__, BUILD, argv)
    rows, labels = inputs(args.seconds)
    codes, expected, window_end = reference(rows)
    r = pil_check.run_against(rows, labels, codes, expected, lambda rows: build(rows, args.build), parse, TOLERANCE,
                              args.timeout, "asmc_estimator_update_imu")
    text = estimator_text_bytes(r.folder)
    inside, ends = cycles(r.trace_elf, codes, window_end, args.timeout * 4)
    print("\n".join(pil_check.verdict_lines("IMU estimator", f"{len(rows)} periods", r, TOLERANCE)))
    print(f"  .text of asmc_estimator.o + asmc_estimator_casadi.o (both estimators): {text} B")
    print(pil_check.stack_line(r))
    for what, c in (("inside a window", inside), ("at a window's end", ends)):
        if c:
            print(pil_check.cycles_line(c, " " + what))
    return 1 if r.bad else 0


if __name__ == "__main__":
    sys.exit(run(main))
