"""A PIL program's run on the target held to its reference: the run, the comparison, the stack, the printed verdict.

The estimator, IMU estimator and pose filter PIL checks (`verify.c.estimator_pil`, `verify.c.slope_estimator_pil`,
`verify.c.pose_filter_pil`) build their own program and reference; this module runs it under QEMU, compares every
row (`verify.c.pil_build.compare_rows`), bounds the stack of the function under test (`verify.c.m4_stack`) and
writes the lines they share.
"""
import argparse
import statistics
from dataclasses import dataclass
from pathlib import Path

from common.errors import UserError

from . import m4_stack
from .pil import run_qemu
from .pil_build import compare_rows


@dataclass
class TargetRun:
    """What one PIL run gave: worst relative error, failure lines, painted stack (B), stack bound, build paths."""

    worst: float
    bad: list
    painted: int
    stack: object
    folder: Path
    trace_elf: Path


def run_against(rows, labels, codes, expected, build, parse, tolerance, timeout, function):
    """Build (``build(rows)`` -> folder, elf, trace elf), run under QEMU, parse and compare; a `TargetRun`."""
    folder, elf, trace_elf = build(rows)
    got = parse(run_qemu(elf, timeout), len(rows))
    worst, bad = compare_rows(got, codes, expected, labels, tolerance)
    stack = m4_stack.worst_case(function, m4_stack.functions_of(elf), m4_stack.read_su(Path(folder) / "obj"))
    return TargetRun(worst, bad, max(s for _, _, s in got), stack, Path(folder), Path(trace_elf))


def verdict_lines(what, count, run, tolerance):
    """The first printed lines: the verdict, then up to ten failures."""
    head = (f"{what} PIL (Cortex-M4F, QEMU mps2-an386): {count}, codes equal "
            f"{not any('code' in b for b in run.bad)}, worst error {run.worst:.2e} (tol {tolerance:g}) "
            f"{'PASS' if not run.bad else 'FAIL'}")
    return [head] + ["  " + b for b in run.bad[:10]]


def stack_line(run):
    """The stack line: the worst case through the call chain, beside what the program painted."""
    bound = run.stack
    chain = " -> ".join(f"{n} {s} B" for n, s, _ in bound.chain) if bound.total is not None else bound.reason
    return f"  stack: worst case {bound.total} B ({chain}); painted on the target {run.painted} B"


def error_rows(rows, bad):
    """(copies of the last row with one bad value each, their labels): ``bad`` maps a label to (column, value).

    Examples
    --------
    >>> extra, labels = error_rows([[1.0, 2.0]], {"NaN x": (0, float("nan"))})
    >>> labels, extra[0][1]
    (['NaN x'], 2.0)
    """
    extra, labels = [], []
    for label, (col, value) in bad.items():
        r = list(rows[-1])
        r[col] = value
        extra.append(r)
        labels.append(label)
    return extra, labels


def cycles_line(costs, where=""):
    """The cycles line of the calls ``costs`` (cycles each, nominal profile), e.g. ``where = " inside a window"``.

    Examples
    --------
    >>> cycles_line([1000, 1100, 1680])
    '  cycles per update (nominal profile, 3 calls): median 1100, worst 1680 (10.0 us at 168 MHz)'
    """
    return (f"  cycles per update{where} (nominal profile, {len(costs)} calls): median {statistics.median(costs):.0f}, "
            f"worst {max(costs)} ({max(costs) / 168:.1f} us at 168 MHz)")


def drive_options(prog, doc, build, argv):
    """``--seconds`` (a drive's length, > 0), ``--timeout``, ``--build`` of a PIL check on a drive."""
    parser = argparse.ArgumentParser(prog=prog, description=doc.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=4.0, help="length of the drive (default 4 s, 100 Hz)")
    parser.add_argument("--timeout", type=float, default=300.0)
    parser.add_argument("--build", type=Path, default=build)
    args = parser.parse_args(argv)
    if not args.seconds > 0:
        raise UserError(f"--seconds: must be > 0, got {args.seconds}")
    return args
