"""Software-in-the-loop check: the generated C against the Python reference (`derivations.numeric`).

``python -m verify.c.sil [--n N | --full] [--seed S]`` compiles ``codegen/generated/*.c`` with
``gcc -std=c99 -Wall -Wextra -Wpedantic -Werror -O2`` (double, and float with ``-DASMC_SINGLE
-Wdouble-promotion``), loads it through the ctypes binding `codegen.binding` and compares
``asmc_control`` and ``asmc_wheel_speeds`` with the reference, ``asmc_ramp`` with
`verify.sim.plant.ramp` and ``asmc_turn_limit`` with `verify.sim.plant.turn_limit`, on seeded
random inputs plus hand-picked edges (`verify.c.sil_inputs`: s = 0 exactly, theta_e near +-pi,
tiny and large errors, sigma = 0, the singular set, NaN/Inf in every field, invalid gains,
overflow). It builds the law's sources (`codegen.cbuild.law_sources`: what these programs call) again
with ``-fsanitize=address,undefined`` and runs a sample plus the C error-code checks
(``verify/c/sil_src/error_codes.c``) under the sanitizers, and (when the
simulation exists) runs the closed-loop C driver against ``verify.sim.simulate``.

The files: `verify.c.sil_inputs` (the rows), `verify.c.sil_reference` (what the C must return),
`verify.c.sil_compare` (the metric, the tolerances, one `Comparison` per input set), this module
(the sanitizer builds, the run and the report).

Error metric: ``|c - p| / max(1, |p|)`` for C result c and Python result p (relative for
large values, absolute below 1, so a command that should be 0 is not divided by ~0).
Tolerances: 1e-12 in double, 1e-4 in float. A float build is compared with the reference
evaluated in double at the float-rounded inputs, i.e. at what the C code actually received.
Error codes must equal the wrapper contract computed here from the reference values.
Two kinds of rows get their error code checked but not their value: within 2 ulps of the
theta_e = +-pi wrap (the law jumps there; rounding may pick either branch), and where the
rounding of omega's denominator 1 + c X_e alone could exceed a tenth of the tolerance
(`ill_conditioned`; ~0.1 % of the double draws, ~0.6 % of the float ones). The summary
prints how many values were compared per set, and a hash of the drawn inputs.
"""
import argparse
import hashlib
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from codegen import binding
from codegen.cbuild import GENERATED, compile_c, law_sources, write_law_row_header
from common.cli import run
from common.errors import UserError
from common.files import write_atomic
from verify.c import closed_loop as sil_closed_loop

from .sil_compare import compare_law, compare_ramp, compare_turn, compare_wheels
from .sil_inputs import LAW, RAMP, TURN, WHEELS, input_sets
from .sil_reference import TOLERANCE

ROOT = Path(__file__).resolve().parents[2]
SIL_SRC = Path(__file__).resolve().parent / "sil_src"
"""The SIL's own C: ``error_codes.c`` (every error path) and ``closed_loop.c`` (`verify.c.closed_loop`)."""
DEFAULT_BUILD = ROOT / "build" / "sil"


def build_sanitized(build_dir=DEFAULT_BUILD, precision="double"):
    """(harness program, error-code program), both under -fsanitize=address,undefined, of the law's
    sources (the estimators' C, which neither calls, is sanitized by nothing here).

    The harness program is `codegen.binding`'s ``harness.c`` built with ``-DASMC_SIL_MAIN``: a
    sanitized library cannot be loaded into an uninstrumented Python, so it reads rows on stdin.
    """
    build_dir = Path(build_dir)
    include = [write_law_row_header(build_dir)]
    harness = compile_c([*law_sources(), binding.HARNESS_DIR / "harness.c"],
                        build_dir / f"harness_asan_{precision}", precision, sanitize=True, include=include,
                        extra=["-DASMC_SIL_MAIN"])
    codes = compile_c([*law_sources(), SIL_SRC / "error_codes.c"], build_dir / f"error_codes_asan_{precision}",
                      precision, sanitize=True, include=include)
    return harness, codes


def run_program(exe, kind, rows):
    """Run the sanitizer harness on ``rows``; same return as `codegen.binding.Library.control`/`wheels`.

    Raises RuntimeError if the program fails or a sanitizer reports anything.
    """
    rows = np.ascontiguousarray(rows, dtype=np.float64)
    width_out = 2 if kind in ("control", "turn") else 3  # wheels and ramp: (left, right, scale)
    proc = subprocess.run([str(exe), kind, str(len(rows))], input=rows.tobytes(), capture_output=True)
    if proc.returncode != 0 or proc.stderr:
        raise RuntimeError(f"{exe.name} {kind} failed (exit {proc.returncode}):\n"
                           f"{proc.stderr.decode(errors='replace')}")
    nout = len(rows) * width_out
    out = np.frombuffer(proc.stdout[:8 * nout], dtype=np.float64).reshape(len(rows), width_out)
    codes = np.frombuffer(proc.stdout[8 * nout:], dtype=np.intc).astype(int)
    return out, codes


CHECKS = ((LAW, "control", "control", compare_law), (WHEELS, "wheels", "wheels", compare_wheels),
          (RAMP, "ramp", "ramp", compare_ramp), (TURN, "turn_limit", "turn", compare_turn))
"""(input kind, `codegen.binding.Library` call, sanitizer-harness command, comparison) per C entry point."""


def draw_sets(n, seed=0):
    """{kind name: {label: rows}}: ``n`` law rows, ``max(n // 5, 200)`` of each helper, then their edges."""
    return {kind.name: input_sets(kind, n if kind is LAW else max(n // 5, 200), seed) for kind, *_ in CHECKS}


def check(n=5000, seed=0, sanitize_n=1000, build_dir=DEFAULT_BUILD, log=print):
    """Run every comparison; returns (list of `Comparison`, dict of extra results)."""
    build_dir = Path(build_dir)
    t0 = time.perf_counter()
    log(f"drawing {n} law inputs and {max(n // 5, 200)} of each helper's (NumPy, seed {seed}) ...")
    sets = draw_sets(n, seed)
    digest = hashlib.sha256(b"".join(r.tobytes() for kind in sets.values() for r in kind.values())).hexdigest()[:16]
    log("  " + ", ".join(f"{sum(len(r) for r in rows.values())} {name} rows" for name, rows in sets.items())
        + f" (inputs sha256 {digest}, {time.perf_counter() - t0:.1f} s)")
    results = []
    for precision in ("double", "single"):
        log(f"building {precision} with strict flags in {build_dir} ...")
        lib = binding.Library(binding.build(build_dir, precision))
        for kind, call, _, compare in CHECKS:
            for label, rows in sets[kind.name].items():
                results.append(compare(label, rows, *getattr(lib, call)(rows), precision))
    extra = {}
    for precision in ("double", "single"):
        log(f"building {precision} with -fsanitize=address,undefined ...")
        harness, codes_exe = build_sanitized(build_dir, precision)
        proc = subprocess.run([str(codes_exe)], capture_output=True, text=True)
        extra[f"C error-code checks ({precision}, sanitized)"] = (proc.returncode == 0 and not proc.stderr,
                                                                  proc.stdout.strip().splitlines()[-1:])
        for kind, _, command, compare in CHECKS:  # the random draws cut to sanitize_n, every edge set
            for label, rows in sets[kind.name].items():
                rows = rows[:sanitize_n] if "random" in label else rows
                results.append(compare(f"sanitized {label}", rows, *run_program(harness, command, rows), precision))
    return results, extra


def summary_table(results):
    """Markdown-ish table of the comparisons."""
    lines = [f"| {'input set':<46} | prec   | {'n':>6} | {'values':>6} | codes ok | {'max err v/left':>14} | "
             f"{'max err omega/right':>19} |",
             f"|{'-' * 48}|--------|{'-' * 8}|{'-' * 8}|----------|{'-' * 16}|{'-' * 21}|"]
    for r in results:
        errs = list(r.max_error.values())
        lines.append(f"| {r.label[:46]:<46} | {r.precision:<6} | {r.n:>6} | {r.compared:>6} | "
                     f"{'yes' if r.code_mismatches == 0 else f'{r.code_mismatches} NO':>8} | "
                     f"{errs[0]:>14.2e} | {errs[1]:>19.2e} |")
    return "\n".join(lines)


def plot_errors(results, path):
    """Bar chart of the worst error per input set and precision against the tolerances."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(12, 6), sharey=True)
    for ax, precision in zip(axes, ("double", "single")):
        rs = [r for r in results if r.precision == precision and not r.label.startswith("sanitized")]
        worst = [max(max(r.max_error.values()), 1e-18) for r in rs]
        ax.barh(range(len(rs)), worst, color=["tab:green" if r.ok else "tab:red" for r in rs])
        ax.axvline(TOLERANCE[precision], color="k", ls="--", label=f"tolerance {TOLERANCE[precision]:g}")
        ax.set_xscale("log")
        ax.set_yticks(range(len(rs)), [r.label for r in rs], fontsize=7)
        ax.set_title(f"{precision}: worst |C - Python| / max(1, |Python|)")
        ax.legend(loc="lower right")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m verify.c.sil", description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=5000, help="random law inputs (default 5000)")
    parser.add_argument("--full", action="store_true",
                        help="the full check: 100,000 law inputs, every shipped scenario in closed loop")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--sanitize-n", type=int, default=1000, help="random rows run under the sanitizers")
    parser.add_argument("--build-dir", type=Path, default=DEFAULT_BUILD)
    parser.add_argument("--no-closed-loop", action="store_true", help="skip the closed-loop C run")
    args = parser.parse_args(argv)
    n = 100_000 if args.full else args.n
    if n < 1 or args.sanitize_n < 0:
        raise UserError("--n must be >= 1 and --sanitize-n >= 0")
    results, extra = check(n, args.seed, args.sanitize_n, args.build_dir)
    table = summary_table(results)
    table_path = Path(args.build_dir) / "sil_table.md"
    write_atomic(table_path, table + "\n")  # the full table (one row per input set) goes to a file
    print()
    print(f"{len(table.splitlines()) - 2} input sets compared: full table in {table_path}")
    failed = [r for r in results if not r.ok]
    for r in failed:
        for f in r.failures:
            print("FAIL", f)
    for name, (ok, tail) in extra.items():
        print(f"{name}: {'pass' if ok else 'FAIL'} {' '.join(tail)}")
        if not ok:
            failed.append(name)
    if not args.no_closed_loop:

        names = None if args.full else sil_closed_loop.QUICK
        dev = sil_closed_loop.report(args.build_dir, sil_closed_loop.default_scenarios(names=names))
        if dev is not None and not dev:
            failed.append("closed loop")
    png = plot_errors(results, args.build_dir / "sil_errors.png")
    for precision in ("double", "single"):
        rs = [r for r in results if r.precision == precision]
        print(f"{precision}: {sum(r.n for r in rs)} rows, {sum(r.compared for r in rs)} values compared, max error "
              f"{max(max(r.max_error.values()) for r in rs):.3g} (tolerance {TOLERANCE[precision]:g})")
    print(f"error plot: {png}")
    print(f"C files: {GENERATED} (build products in {args.build_dir})")
    if failed:
        print(f"SIL FAILED: {len(failed)} check(s)")
        return 1
    print("SIL passed")
    return 0


if __name__ == "__main__":
    sys.exit(run(main))
