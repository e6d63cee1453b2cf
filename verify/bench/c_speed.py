"""`make bench` entry: ns per asmc_control call on the host, generated vs the hand-written copy.

Both are compiled with the same strict flags (``-O2``), in double and in float
(``-DASMC_SINGLE``), and timed interleaved in one process on the same 1,024 inputs near a
trajectory (best of five passes). The hand-written straight-line law
(``codegen/reference/asmc_handwritten.c``) is the project's one independent copy; its agreement
with the generated code is printed too. Aim: generated within 1.2x of hand-written.
"""
import argparse
import subprocess
import sys
from pathlib import Path

import numpy as np

from codegen.cbuild import compile_c, generated_sources, write_law_row_header
from codegen.gains_header import load_tuned_gains
from common.cli import run
from common.errors import UserError

ROOT = Path(__file__).resolve().parents[2]
HARNESS = Path(__file__).resolve().parent / "bench_main.c"
HANDWRITTEN = ROOT / "codegen" / "reference" / "asmc_handwritten.c"
DEFAULT_BUILD = ROOT / "build" / "bench"


def bench_inputs(n=1024, seed=0):
    """(n, 16) law inputs near a trajectory: errors of decimetres, slip up to ~9 deg, tuned gains."""
    rng = np.random.default_rng(seed)
    pose = np.column_stack([rng.uniform(-2, 2, n), rng.uniform(-2, 2, n), rng.uniform(-np.pi, np.pi, n)])
    ref = np.column_stack([pose[:, 0] + rng.normal(0, 0.3, n), pose[:, 1] + rng.normal(0, 0.3, n),
                           pose[:, 2] + rng.normal(0, 0.5, n), rng.uniform(0.5, 1.5, n), rng.uniform(-1, 1, n)])
    sigma = rng.uniform(0, 0.15, n)
    gains = np.tile(load_tuned_gains()[0].as_tuple(), (n, 1))
    return np.column_stack([pose, ref, sigma, gains])


def build(build_dir, precision):
    """The benchmark program for one precision."""
    return compile_c([*generated_sources(), HANDWRITTEN, HARNESS],
                     Path(build_dir) / f"bench_{precision}", precision, include=[write_law_row_header(build_dir)])


def measure(exe, rows, reps):
    """(generated ns, hand-written ns, max rel diff v, omega, code mismatches)."""
    proc = subprocess.run([str(exe), str(reps)], input=np.ascontiguousarray(rows, dtype=np.float64).tobytes(),
                          capture_output=True, check=False)
    if proc.returncode != 0:
        raise RuntimeError(f"{exe.name} failed: {proc.stderr.decode(errors='replace')}")
    gen, hand, dv, dw, mism = proc.stdout.split()
    return float(gen), float(hand), float(dv), float(dw), int(mism)


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m verify.bench.c_speed", description=__doc__.splitlines()[0])
    parser.add_argument("--reps", type=int, default=200, help="passes over the 1,024 inputs per timing")
    parser.add_argument("--build-dir", type=Path, default=DEFAULT_BUILD)
    args = parser.parse_args(argv)
    if args.reps < 1:
        raise UserError("--reps must be >= 1")
    rows = bench_inputs()
    print(f"asmc_control on the host, {len(rows)} inputs x {args.reps} passes, best of 5 (gcc -O2, strict flags)")
    print(f"| {'build':<8} | {'generated ns/call':>17} | {'hand-written ns/call':>20} | {'ratio':>5} | "
          f"{'max rel diff v, omega':>22} |")
    print(f"|{'-' * 10}|{'-' * 19}|{'-' * 22}|{'-' * 7}|{'-' * 24}|")
    for precision in ("double", "single"):
        gen, hand, dv, dw, mism = measure(build(args.build_dir, precision), rows, args.reps)
        note = "" if mism == 0 else f" ({mism} code mismatches)"
        print(f"| {precision:<8} | {gen:>17.1f} | {hand:>20.1f} | {gen / hand:>5.2f} | {dv:>10.1e}, {dw:>9.1e} |{note}")
    print("ratio = generated / hand-written (aim <= 1.2); timing is wall clock on this host, not a test.")


if __name__ == "__main__":
    sys.exit(run(main))
