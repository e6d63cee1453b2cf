"""The PIL firmware: cross-build of the generated C with the bare-metal harness of ``verify/c/pil_src/``
for QEMU's ``mps2-an386`` board (Cortex-M4 with FPU), its QEMU run, and what the build costs in flash
(`text_sizes`) and in cycles (`trace`, `cycle_costs`: an instruction trace of the run).

Examples
--------
>>> "-DASMC_SINGLE" in TARGET_FLAGS and "-Werror" in TARGET_FLAGS
True
"""
import re
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

from codegen.cbuild import write_law_row_header
from common.errors import UserError
from common.files import write_atomic

from . import m4_cycles, m4_stack
from .pil_inputs import float32_bits, float32_value, inputs_header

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


def _tool(name):
    if shutil.which(name) is None:
        raise UserError(f"{name} not found: run tools/install-system-deps.sh")
    return name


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


def float_rows_header(rows, producer, count, array):
    """A C header of ``rows`` as the bit patterns of their float32 values (``static const uint32_t
    array[count][width]``), exact on the target whatever the host's printf does.

    Examples
    --------
    >>> print(float_rows_header([[1.0, -2.0]], "a test", "N", "rows"))  # doctest: +NORMALIZE_WHITESPACE
    /* Generated by a test: do not edit. */
    #include <stdint.h>
    #define N 1u
    static const uint32_t rows[N][2] = {
        {0x3f800000u, 0xc0000000u},
    };
    """
    width = len(rows[0])
    lines = [f"/* Generated by {producer}: do not edit. */", "#include <stdint.h>", f"#define {count} {len(rows)}u",
             f"static const uint32_t {array}[{count}][{width}] = {{"]
    for r in rows:
        lines.append("    {" + ", ".join(f"0x{float32_bits(float(v)):08x}u" for v in r) + "},")
    lines.append("};")
    return "\n".join(lines) + "\n"


def build_program(folder, header_name, header_text, main_source, name):
    """Cross-build a PIL program over every generated C file and the harness sources, with its inputs
    header, and its instruction-trace variant (no stack painting); (folder, elf, trace elf)."""
    folder = Path(folder)
    (folder / "obj").mkdir(parents=True, exist_ok=True)
    write_atomic(folder / header_name, header_text)
    include = [GENERATED, HARNESS, folder]
    obj = folder / "obj"
    generated = [_compile(s, obj / f"{s.stem}.o", include) for s in sorted(GENERATED.glob("*.c"))]
    harness = [_compile(HARNESS / s, obj / f"{Path(s).stem}.o", include) for s in HARNESS_SOURCES]
    main = _compile(HARNESS / main_source, obj / f"{name}_main.o", include)
    main_trace = _compile(HARNESS / main_source, obj / f"{name}_main_trace.o", include, ["-DPIL_PAINT_WORDS=0u"])
    elf = _link(generated + harness + [main], folder / f"{name}.elf")
    trace_elf = _link(generated + harness + [main_trace], folder / f"{name}_trace.elf")
    return folder, elf, trace_elf


def parse_rows(text, n, tag, n_values, what):
    """``[(code, [values...], stack bytes)]`` of rows ``n`` a PIL program printed as
    ``TAG index code value_hex... stack_hex`` (float32 bit patterns in hex), in row order; `UserError`
    naming ``what`` when a row is missing.

    Examples
    --------
    >>> parse_rows("E 0 0 3f800000 40", 1, "E", 1, "test")
    [(0, [1.0], 64)]
    """
    out = {}
    for line in text.splitlines():
        parts = line.split()
        if parts[:1] == [tag] and len(parts) == 4 + n_values:
            out[int(parts[1], 16)] = (int(parts[2]), [float32_value(int(p, 16)) for p in parts[3:3 + n_values]],
                                      int(parts[3 + n_values], 16))
    if sorted(out) != list(range(n)):
        raise UserError(f"{what} PIL output incomplete: {len(out)} of {n} rows")
    return [out[i] for i in range(n)]


def compare_rows(got, codes, expected, labels, tolerance):
    """(worst relative error, failures) of a PIL program's rows (`parse_rows`) against the reference's codes
    and values; a failure is one line naming the row and its label."""
    worst, bad = 0.0, []
    for i, ((code, est, _), want, exp) in enumerate(zip(got, codes, expected)):
        if code != want:
            bad.append(f"row {i} ({labels[i]}): code {code}, expected {want}")
            continue
        err = max(abs(a - b) / max(1.0, abs(b)) for a, b in zip(est, exp))
        worst = max(worst, err)
        if err > tolerance:
            bad.append(f"row {i} ({labels[i]}): error {err:.2e}")
    return worst, bad


def function_cycles(trace_elf, function, timeout):
    """`m4_cycles.call_costs` of every call of ``function`` in a run of the trace build (the log removed)."""
    log = Path(trace_elf).with_suffix(".trace.log")
    try:
        run_qemu(trace_elf, timeout, trace_log=log)
        addresses = m4_cycles.trace_addresses(log.read_text())
    finally:
        log.unlink(missing_ok=True)
    return m4_cycles.call_costs(addresses, m4_cycles.disassemble(trace_elf), m4_cycles.symbols(trace_elf),
                                [function])


def estimator_text_bytes(folder):
    """.text bytes of asmc_estimator.o + asmc_estimator_casadi.o (both estimators) in a PIL build folder."""
    obj = Path(folder) / "obj"
    sizes = subprocess.run([_tool("arm-none-eabi-size"), str(obj / "asmc_estimator.o"),
                            str(obj / "asmc_estimator_casadi.o")], capture_output=True, text=True, check=True).stdout
    return sum(int(line.split()[0]) for line in sizes.splitlines()[1:])
