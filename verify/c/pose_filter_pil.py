"""Processor-in-the-loop check of the pose filter on a Cortex-M4F (QEMU mps2-an386).

``python -m verify.c.pose_filter_pil [--seconds S]`` cross-builds ``codegen/generated/*.c`` with the firmware
flags of `verify.c.pil` (float, ``-DASMC_SINGLE``) and ``verify/c/pil_src/pose_filter_pil_main.c``, runs
``asmc_pose_filter_update`` under QEMU on a drive on a 10 deg plane (`verify.c.slope_estimator_sil.drive_rows`:
pose with 1 mm noise, the wheels held; a slip estimate that moves with the heading; gains 0.2 / 0.5) followed by
error rows (NaN pose, Inf wheel, dt = 0, a gain of 0, a track scale of 0), and compares every filtered pose with
`derivations.pose_filter.pose_filter_step` fed the same float32 inputs (|a - b| <= `TOLERANCE` max(1, |b|),
equal codes). It reports the worst-case stack (`verify.c.m4_stack`) beside the painted stack and the cycles per
call (`verify.c.m4_cycles`: QEMU instruction trace x Cortex-M4 TRM cycle counts, zero-wait memory).
"""
import sys
from pathlib import Path

import numpy as np

from common.cli import run
from derivations import pose_filter as pf

from . import pil_check
from .pil_build import build_program, float_rows_header, function_cycles, parse_rows
from .slope_estimator_sil import drive_rows

ROOT = Path(__file__).resolve().parents[2]
BUILD = ROOT / "build" / "pose_filter_pil"
TOLERANCE = 2e-6
"""Float against double over a drive of a few metres: the filter contracts its own rounding (1 - L each period)."""
VEHICLE = (0.3, 1.0)
GAINS = (0.2, 0.5)


def inputs(seconds=4.0):
    """(rows (n, 12) as float32 values, labels): a drive, then error rows."""
    drive = drive_rows(seconds)
    theta = drive[:, 2]
    slip = np.column_stack([0.05 * np.sin(theta), 0.03 + 0.02 * np.cos(theta), 0.03 - 0.02 * np.cos(theta),
                            np.full(len(drive), 1.8)])
    rows = np.column_stack([drive[:, :3], drive[:, 6:8], slip, drive[:, 8], np.tile(GAINS, (len(drive), 1))])
    extra, labels = pil_check.error_rows(rows, {"NaN pose": (0, np.nan), "Inf wheel": (3, np.inf), "dt = 0": (9, 0.0),
                                                "position gain 0": (10, 0.0), "track scale 0": (8, 0.0)})
    return np.vstack([rows, extra]).astype(np.float32).astype(np.float64), ["drive"] * len(rows) + labels


def reference(rows):
    """(codes, filtered poses (n, 3)) of the NumPy reference from init, period by period."""
    state, codes, out = pf.pose_filter_init(), [], []
    for r in rows:
        code, state, pose = pf.pose_filter_step(state, r[None, :3], r[None, 3:5], r[None, 5:8], VEHICLE[0],
                                                VEHICLE[1] * r[8], r[9], pf.PoseFilterParams(*r[10:12]))
        codes.append(int(code[0]))
        out.append(pose[0])
    return codes, np.array(out)


def build(rows, folder=BUILD):
    """Cross-build the PIL program (and its instruction-trace variant) for ``rows``; (folder, elf, trace elf)."""
    header = float_rows_header(rows, "verify/c/pose_filter_pil.py", "POSE_FILTER_N", "pose_filter_inputs")
    return build_program(folder, "pose_filter_inputs.h", header, "pose_filter_pil_main.c", "pose_filter_pil")


def parse(text, n):
    """[(code, (x, y, theta), stack bytes)] of the program's output."""
    return parse_rows(text, n, "P", 3, "pose filter")


def main(argv=None):
    args = pil_check.drive_options("python -m verify.c.pose_filter_pil", __doc__, BUILD, argv)
    rows, labels = inputs(args.seconds)
    codes, expected = reference(rows)
    r = pil_check.run_against(rows, labels, codes, expected, lambda rows: build(rows, args.build), parse, TOLERANCE,
                              args.timeout, "asmc_pose_filter_update")
    costs = [c.cycles["nominal"] for c, code in zip(function_cycles(r.trace_elf, "asmc_pose_filter_update",
                                                                    args.timeout * 4), codes) if code == 0]
    print("\n".join(pil_check.verdict_lines("pose filter", f"{len(rows)} periods", r, TOLERANCE)))
    print(pil_check.stack_line(r))
    if costs:
        print(pil_check.cycles_line(costs))
    return 1 if r.bad else 0


if __name__ == "__main__":
    sys.exit(run(main))
