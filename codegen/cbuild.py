"""Compile the generated C with the project's strict flags (host gcc), for SIL, tests and benchmarks."""
import shutil
import subprocess
from pathlib import Path

from derivations.cli import UserError

GENERATED = Path(__file__).resolve().parent / "generated"
"""The committed drop-in C code."""

STRICT = ("-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-O2")
SINGLE = ("-DASMC_SINGLE", "-Wdouble-promotion")
"""A float build must be single precision throughout: any promotion to double is an error."""
SANITIZE = ("-fsanitize=address,undefined", "-fno-sanitize-recover=all", "-fno-omit-frame-pointer", "-g")
PRECISIONS = ("double", "single")


def generated_sources(folder=GENERATED):
    """Every .c file of codegen/generated/, or of another folder `python -m codegen --out` wrote."""
    return sorted(Path(folder).glob("*.c"))


def compiler(name="gcc"):
    """Path of the C compiler; `UserError` if it is missing."""
    path = shutil.which(name)
    if path is None:
        raise UserError(f"{name} not found: install it (tools/install-system-deps.sh)")
    return path


def flags(precision="double", sanitize=False):
    """The compiler flags of one build variant."""
    if precision not in PRECISIONS:
        raise UserError(f"unknown precision {precision!r}; choose double or single")
    return list(STRICT) + (list(SINGLE) if precision == "single" else []) + (list(SANITIZE) if sanitize else [])


def compile_c(sources, output, precision="double", sanitize=False, shared=False, include=(), extra=(),
              generated=GENERATED):
    """Compile and link ``sources`` (plus nothing else) into ``output``; returns its path.

    ``generated`` is the folder of the generated headers (default the committed copy).

    Raises
    ------
    RuntimeError
        With the compiler's messages, when it rejects the code (a defect, not a user error).
    """
    output = Path(output)
    output.parent.mkdir(parents=True, exist_ok=True)
    cmd = [compiler(), *flags(precision, sanitize), *(["-fPIC", "-shared"] if shared else []),
           "-I", str(generated), *[f"-I{p}" for p in include], *extra,
           *[str(s) for s in sources], "-o", str(output), "-lm"]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"compilation failed: {' '.join(cmd)}\n{proc.stderr}")
    return output
