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
import re
import shutil
import struct
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from codegen.cbuild import write_law_row_header
from codegen.gains_header import load_tuned_gains
from codegen.generate import REACHING, VARIANT
from common.cli import run
from common.errors import UserError
from common.files import write_atomic
from derivations.gains import DEFAULT_GAINS
from derivations.numeric import LAW_ARGS, control_function, outside_domain

from . import m4_cycles, m4_stack

ROOT = Path(__file__).resolve().parents[2]
HARNESS = ROOT / "verify" / "c" / "pil_src"
GENERATED = ROOT / "codegen" / "generated"
HANDWRITTEN = ROOT / "codegen" / "reference" / "asmc_handwritten.c"
"""The one hand-written copy of the law (codegen/reference/): run on the target too, as the cycle baseline."""
BUILD = ROOT / "build" / "pil"

CPU_FLAGS = ["-mcpu=cortex-m4", "-mthumb", "-mfloat-abi=hard", "-mfpu=fpv4-sp-d16"]
TARGET_FLAGS = CPU_FLAGS + ["-DASMC_SINGLE", "-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror",
                            "-Wdouble-promotion", "-O2", "-fstack-usage", "-ffunction-sections",
                            "-fdata-sections"]
"""The firmware build (section flags only let the linker drop unused functions)."""
LINK_FLAGS = CPU_FLAGS + ["-nostartfiles", "--specs=nano.specs", "--specs=nosys.specs",
                          "-T", str(HARNESS / "mps2_an386.ld"), "-Wl,--gc-sections"]
HARNESS_SOURCES = ("startup.c", "semihost.c", "baseline.c")
QEMU_ARGS = ["-M", "mps2-an386", "-nographic", "-monitor", "none",
        "-semihosting-config", "enable=on,target=native"]

TOLERANCE = 1e-4
"""Float build vs the double reference: |a - b| <= TOLERANCE * max(1, |b|)."""
CLOCK_HZ = 168e6
BUDGET_S = 2e-6
FLT_MAX = float(np.finfo(np.float32).max)
CODES = {0: "ASMC_OK", -1: "ASMC_ERR_NONFINITE", -2: "ASMC_ERR_GAINS", -3: "ASMC_ERR_SINGULAR"}
FIELDS = ("pose.x", "pose.y", "pose.theta", "ref.x", "ref.y", "ref.theta", "ref.v", "ref.omega", "sigma",
          "xi1", "xi2", "k1", "k2", "alpha", "beta", "c")
"""One input row: the 16 arguments in derivations.numeric.LAW_ARGS order."""


def _tool(name):
    if shutil.which(name) is None:
        raise UserError(f"{name} not found: run tools/install-system-deps.sh")
    return name


@dataclass(frozen=True)
class Case:
    """One PIL input: a label (its category) and the 16 arguments as float32."""

    label: str
    values: tuple


def _row(pose, ref, sigma, gains):
    return tuple(float(np.float32(x)) for x in (*pose, *ref, sigma, *gains))


def pil_inputs(seed=5, n_random=96):
    """The fixed PIL input set (deterministic for a seed), every value exactly a float32."""
    rng = np.random.default_rng(seed)
    shipped = load_tuned_gains()[0].as_tuple()
    default = DEFAULT_GAINS.as_tuple()
    f = control_function(VARIANT, REACHING)
    cases = []
    while len(cases) < n_random:
        pose = (rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-math.pi, math.pi))
        ref = (pose[0] + rng.uniform(-0.6, 0.6), pose[1] + rng.uniform(-0.6, 0.6),
               pose[2] + rng.uniform(-math.pi, math.pi), rng.uniform(-0.5, 2.0), rng.uniform(-1.5, 1.5))
        sigma = 0.0 if rng.random() < 0.25 else rng.uniform(-0.25, 0.25)
        gains = (shipped if len(cases) % 3 == 0 else default if len(cases) % 3 == 1 else
                 (rng.uniform(0.2, 4), rng.uniform(0.2, 4), rng.uniform(0.2, 5), rng.uniform(0.2, 5),
                  rng.uniform(1.05, 2.5), rng.uniform(0.1, 0.9), rng.uniform(0.3, 1.2)))
        row = _row(pose, ref, sigma, gains)
        if abs(f(*row)[2]) > 0.25:  # well conditioned: the singular set is tested on its own
            cases.append(Case("sigma=0" if sigma == 0.0 else "normal", row))
    g = default
    pi = math.pi
    for pose, sigma in (((0.0, 0.0, 0.0), 0.0), ((1.5, -2.0, 2.0), 0.0), ((-0.7, 0.3, -3.0), 0.0)):
        cases.append(Case("s=0", _row(pose, (*pose, 1.0, 0.5), sigma, g)))       # s1 = s2 = 0 exactly
    cases.append(Case("s1=0", _row((0.0, 0.0, 0.0), (0.0, 0.3, 0.0, 1.0, 0.0), 0.0, g)))
    cases.append(Case("s1=0", _row((1.0, 1.0, 0.0), (1.0, 1.0, 0.0, 0.8, 0.2), 0.1, g)))
    for d in (pi - 1e-3, -pi + 1e-3, pi + 1e-3, -pi - 1e-3, float(np.float32(pi)), 3.0, -3.0):
        cases.append(Case("theta_e~pi", _row((0.2, -0.1, 0.5), (0.3, 0.0, 0.5 + d, 1.0, 0.3), 0.05, g)))
        cases.append(Case("theta_e~pi", _row((0.0, 0.0, 0.0), (0.1, 0.1, d, 1.0, 0.0), 0.0, g)))
    for e in (1e-6, -1e-6, 3e-5):
        cases.append(Case("tiny error", _row((1.0, 2.0, 0.7), (1.0 + e, 2.0 - e, 0.7 + e, 1.0, 0.5), 0.0, g)))
    for e in (25.0, -40.0):
        cases.append(Case("large error", _row((0.0, 0.0, 0.3), (e, -e, 2.5, 1.5, 1.0), 0.1, g)))
    cases.append(Case("large coords", _row((1000.0, -800.0, 1.0), (1000.25, -800.125, 1.1, 1.0, 0.2), 0.05, g)))
    # unwrapped odometry headings: sinf/cosf take newlib's large-argument reduction (deepest stack)
    cases.append(Case("large heading", _row((0.5, 0.2, 1000.0), (0.7, 0.1, 1000.5, 1.0, 0.2), 0.05, g)))
    cases.append(Case("large heading", _row((0.5, 0.2, -25000.0), (0.6, 0.3, -25000.25, 1.0, 0.2), 0.0, g)))
    cases.append(Case("zero gains ok", _row((0.0, 0.0, 0.0), (0.3, 0.2, 0.1, 1.0, 0.0), 0.0, (0, 0, 0, 0, 1.5, 0, 2))))
    base = ((0.5, 0.5, 0.8), (0.7, 0.4, 0.6, 1.0, 0.3), 0.05)
    for i, bad in ((0, math.nan), (2, math.nan), (4, math.nan), (6, math.nan), (7, math.nan), (8, math.nan),
                   (1, math.inf), (5, -math.inf), (8, math.inf), (11, math.nan), (13, math.inf)):
        row = list(_row(*base, g))
        row[i] = float(np.float32(bad))
        cases.append(Case(f"nonfinite {FIELDS[i]}", tuple(row)))
    for i, bad in ((9, -1.0), (10, -0.1), (11, -1.0), (12, -2.0), (15, 0.0), (15, -1.0), (13, 0.0), (13, -1.0),
                   (14, -0.5)):
        row = list(_row(*base, g))
        row[i] = float(np.float32(bad))
        cases.append(Case(f"bad gain {FIELDS[i]}", tuple(row)))
    c = g[6]
    cases.append(Case("singular", _row((0.0, 0.0, 0.0), (-1.0 / c, 0.3, 0.2, 1.0, 0.0), 0.0, g)))  # 1 + c X_e = 0
    gs = (*g[:6], 1.0)
    cases.append(Case("singular", _row((0.0, 0.0, 0.0), (-0.9996, 0.0, 0.1, 1.0, 0.0), 0.0, gs)))  # ~4e-4
    th, sg = 0.3, 0.1
    dx = -1.0 / (c * (math.cos(th) + sg * math.sin(th)))
    cases.append(Case("singular", _row((2.0, 1.0, th), (2.0 + dx, 1.0, th + 0.2, 1.0, 0.0), sg, g)))
    cases.append(Case("overflow", _row((0.0, 0.0, 0.0), (40.0, 0.0, 0.0, 1.0, 0.0), 0.0, (*g[:4], 30.0, g[5], g[6]))))
    return cases


def reference(cases, eps):
    """Expected (code, v, omega) of each case from derivations.numeric, on the float32 inputs.

    The code follows the documented order: non-finite input, invalid gains, then the
    result (non-finite denominator, 1 + c X_e < eps, non-finite or float-overflowing v, omega).
    """
    f = control_function(VARIANT, REACHING)
    out = []
    for case in cases:
        x = np.array(case.values, dtype=float)
        xi1, xi2, k1, k2, alpha, beta, c = x[9:]
        if not np.all(np.isfinite(x)):
            out.append((-1, 0.0, 0.0))
            continue
        if min(xi1, xi2, k1, k2, beta) < 0 or not c > 0 or not alpha > 0:
            out.append((-2, 0.0, 0.0))
            continue
        with np.errstate(all="ignore"):
            v, omega, den = (float(y) for y in f(*x))
        if not math.isfinite(den):
            out.append((-1, 0.0, 0.0))
        elif outside_domain(den, eps):
            out.append((-3, 0.0, 0.0))
        elif not all(math.isfinite(y) and abs(y) <= FLT_MAX for y in (v, omega)):
            out.append((-1, 0.0, 0.0))
        else:
            out.append((0, v, omega))
    return out


def _bits(x):
    return struct.unpack("<I", struct.pack("<f", x))[0]


def _float(bits):
    return struct.unpack("<f", struct.pack("<I", bits))[0]


def inputs_header(cases):
    """C text of build/pil/pil_inputs.h: the inputs as exact IEEE-754 bit patterns."""
    lines = ["/* Written by verify/c/pil.py at build time: PIL inputs as float32 bit patterns. Do not commit. */",
             "#ifndef PIL_INPUTS_H", "#define PIL_INPUTS_H", "#include <stdint.h>",
             f"#define PIL_N {len(cases)}u", "/* order: " + ", ".join(FIELDS) + " */",
             f"static const uint32_t pil_inputs[{len(cases)}][{len(LAW_ARGS)}] = {{"]
    for i, case in enumerate(cases):
        words = ", ".join(f"0x{_bits(v):08x}u" for v in case.values)
        lines.append(f"    {{{words}}}, /* {i}: {case.label} */")
    lines += ["};", "#endif", ""]
    return "\n".join(lines)


@dataclass
class Build:
    """Paths of one PIL build."""

    folder: Path
    elf: Path
    trace_elf: Path
    generated_objects: list
    handwritten: bool = False


def _compile(source, obj, include, defines=()):
    cmd = [_tool("arm-none-eabi-gcc"), *TARGET_FLAGS, *defines, *(f"-I{d}" for d in include), "-c", str(source),
           "-o", str(obj)]
    res = subprocess.run(cmd, capture_output=True, text=True, cwd=obj.parent)
    if res.returncode != 0:
        raise UserError(f"{source}: cross-compile failed ({' '.join(cmd)}):\n{res.stderr.strip()}")
    return obj


def _link(objects, elf):
    cmd = [_tool("arm-none-eabi-gcc"), *LINK_FLAGS, f"-Wl,-Map={elf.with_suffix('.map')}", *map(str, objects),
           "-lm", "-o", str(elf)]
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        raise UserError(f"link of {elf.name} failed:\n{res.stderr.strip()}")
    return elf


def build(cases, folder=BUILD):
    """Cross-compile the generated code and the harness; link the PIL and the trace firmware."""
    folder = Path(folder)
    try:
        (folder / "obj").mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise UserError(f"build folder {folder}: cannot create it ({err.strerror})") from None
    write_atomic(folder / "pil_inputs.h", inputs_header(cases))
    write_law_row_header(folder)
    sources = sorted(GENERATED.glob("*.c"))
    if not sources:
        raise UserError(f"{GENERATED}: no generated C files; run `make codegen`")
    include = [GENERATED, HARNESS, folder]
    obj = folder / "obj"
    generated = [_compile(s, obj / f"{s.stem}.o", include) for s in sources]
    harness = [_compile(HARNESS / s, obj / f"{Path(s).stem}.o", include) for s in HARNESS_SOURCES]
    handwritten = HANDWRITTEN.exists()
    extra = ["-DPIL_HANDWRITTEN"] if handwritten else []
    if handwritten:
        harness.append(_compile(HANDWRITTEN, obj / "asmc_handwritten.o", include))
    main = _compile(HARNESS / "pil_main.c", obj / "pil_main.o", include, extra)
    main_trace = _compile(HARNESS / "pil_main.c", obj / "pil_main_trace.o", include, extra + ["-DPIL_PAINT_WORDS=0u"])
    elf = _link(generated + harness + [main], folder / "pil.elf")
    trace_elf = _link(generated + harness + [main_trace], folder / "pil_trace.elf")
    return Build(folder, elf, trace_elf, generated, handwritten)


def _one_instruction_per_block():
    """QEMU's option for one instruction per translation block: renamed in QEMU 8.1."""
    text = subprocess.run([_tool("qemu-system-arm"), "--version"], capture_output=True, text=True).stdout
    m = re.search(r"version (\d+)\.(\d+)", text)
    if m and (int(m.group(1)), int(m.group(2))) >= (8, 1):
        return ["-accel", "tcg,one-insn-per-tb=on"]
    return ["-singlestep"]


def run_qemu(elf, timeout=30.0, trace_log=None):
    """Run a firmware under QEMU; return its semihosting output (raises UserError on failure)."""
    cmd = [_tool("qemu-system-arm"), *QEMU_ARGS, "-kernel", str(elf)]
    if trace_log is not None:
        cmd += [*_one_instruction_per_block(), "-d", "exec,nochain", "-D", str(trace_log)]
    try:
        res = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired:
        raise UserError(f"QEMU did not finish {elf.name} within {timeout:g} s (--timeout)") from None
    # QEMU 7 writes semihosting output to stderr, later versions to stdout: read both.
    out = res.stdout + res.stderr
    if res.returncode != 0 or "PIL end" not in out:
        tail = out.strip().splitlines()[-3:]
        raise UserError(f"QEMU run of {elf.name} failed (exit {res.returncode}): {' | '.join(tail)}")
    return out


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
            eps = _float(int(parts[1], 16))
        elif parts[:1] == [tag] and len(parts) == 6:
            results[int(parts[1], 16)] = TargetResult(int(parts[2]), _float(int(parts[3], 16)),
                                                      _float(int(parts[4], 16)), int(parts[5], 16))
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


def text_sizes(b):
    """Flash footprint: .text of the generated objects, and of a link that keeps only
    ``asmc_control`` and what it reaches (newlib's libm included), plus the reached functions.

    Returns
    -------
    dict
        ``objects`` (bytes of .text in the generated .o files, every API function), ``law``
        (asmc_control + asmc_law in the PIL firmware), ``text``,
        ``rodata``, ``data`` (sections of the minimal link), ``functions`` (names reachable
        from asmc_control in the PIL firmware).
    """
    res = subprocess.run([_tool("arm-none-eabi-size"), *map(str, b.generated_objects)],
                         check=True, capture_output=True, text=True).stdout.splitlines()[1:]
    out = {"objects": sum(int(line.split()[0]) for line in res)}
    minimal = b.folder / "asmc_control_only.elf"
    cmd = [_tool("arm-none-eabi-gcc"), *CPU_FLAGS, "-nostartfiles", "--specs=nano.specs", "--specs=nosys.specs",
           "-Wl,--entry=asmc_control", "-Wl,--gc-sections", *map(str, b.generated_objects), "-lm", "-o", str(minimal)]
    link = subprocess.run(cmd, capture_output=True, text=True)
    if link.returncode != 0:
        raise UserError(f"minimal link of asmc_control failed:\n{link.stderr.strip()}")
    sections = subprocess.run([_tool("arm-none-eabi-size"), "-A", str(minimal)], check=True, capture_output=True,
                              text=True).stdout
    for name in ("text", "rodata", "data"):
        m = re.search(rf"^\.{name}\s+(\d+)", sections, re.M)
        out[name] = int(m.group(1)) if m else 0
    functions = m4_stack.functions_of(b.elf)
    seen, todo = set(), ["asmc_control"]
    while todo:
        name = todo.pop()
        if name not in seen:
            seen.add(name)
            todo += functions[name].calls
    out["functions"] = sorted(seen)
    symbols = m4_cycles.symbols(b.elf)
    out["law"] = sum(symbols[n][1] for n in ("asmc_control", "asmc_law"))
    return out


TIMED = ("asmc_control", "asmc_handwritten", "pil_baseline_sincos", "pil_baseline_transcendentals")
"""Functions whose calls the cycle estimate measures (the law, the hand-written copy, baseline.c)."""


def trace(b, timeout=60.0):
    """(executed addresses, disassembly, symbols) of one instruction-traced run of the trace build."""
    log = b.folder / "trace.log"
    try:
        run_qemu(b.trace_elf, timeout, trace_log=log)
        addresses = m4_cycles.trace_addresses(log.read_text())
    finally:
        log.unlink(missing_ok=True)
    program = m4_cycles.disassemble(b.trace_elf)
    if not addresses or m4_cycles.non_control_jumps(addresses, program):
        raise UserError("QEMU's trace is not one instruction per block (-singlestep ignored?): "
                        "cannot count instructions")
    return addresses, program, m4_cycles.symbols(b.trace_elf)


def cycle_costs(b, timeout=60.0):
    """Per-call costs of asmc_control and the baselines from an instruction trace of the trace build."""
    addresses, program, functions = trace(b, timeout)
    return m4_cycles.call_costs(addresses, program, functions, [n for n in TIMED if n in functions])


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
