"""Compile the generated C with the project's strict flags (host gcc), for SIL, tests and benchmarks."""
import hashlib
import os
import shutil
import subprocess
import tempfile
from functools import cache
from pathlib import Path

from common.errors import UserError
from common.files import write_atomic
from derivations.numeric import LAW_ARGS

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


LAW_SOURCES = ("antislip_smc.c", "asmc_casadi.c")
"""The generated files of the law's API alone (``asmc_control``, the recovery, wheel speeds, ramp, turn
limit): all that a program calling no estimator and no slip model links."""


def law_sources(folder=GENERATED):
    """`LAW_SOURCES` of ``folder``; the link of a program that needs more fails, naming the symbol."""
    return [Path(folder) / name for name in LAW_SOURCES]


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

    ``generated`` is the folder of the generated headers (default the committed copy). Each source
    is compiled to an object once per process (or `OBJECT_CACHE_ENV` folder) and set of flags
    (`_object`), so the many programs built from the same generated C (SIL harnesses, error-code
    checks, closed loops) compile it once. With ``-c`` in ``extra``, ``output`` is the object of the one source.

    Raises
    ------
    RuntimeError
        With the compiler's messages, when it rejects the code (a defect, not a user error).
    """
    output = Path(output)
    output.parent.mkdir(parents=True, exist_ok=True)
    variant = [*flags(precision, sanitize), *(["-fPIC"] if shared else [])]
    preprocessor = ["-I", str(generated), *[f"-I{p}" for p in include],
                    *[e for e in extra if e.startswith(("-D", "-U"))]]
    variant += [e for e in extra if not e.startswith(("-D", "-U")) and e != "-c"]
    objects = [_object(source, variant, preprocessor) for source in sources]
    if "-c" in extra:
        (source,) = objects
        shutil.copyfile(source, output)
        return output
    _run([compiler(), *variant, *(["-shared"] if shared else []), *objects, "-o", str(output), "-lm"])
    return output


OBJECT_CACHE_ENV = "ASMC_OBJECT_CACHE"
"""Environment variable naming a folder of compiled objects shared by processes (a test run's workers
and the campaign workers they start); unset, each process keeps its own, removed when it exits."""


@cache
def _private_folder():
    return tempfile.TemporaryDirectory(prefix="asmc-objects-")


def _object(source, variant, preprocessor):
    """Object file of ``source`` under the flags ``variant`` and the preprocessor flags (-I, -D, -U),
    compiled on first use (in this process, or in any sharing `OBJECT_CACHE_ENV`).

    The key is the compiler flags and the preprocessor's output (the text of every included header,
    the effect of every -D, and the source's path, which the debug information holds), so an edited
    header or source is compiled again while include folders that add nothing to it change nothing.
    """
    head = [compiler(), *variant, *preprocessor]
    preprocessed = _run([*head, "-E", str(source)]).stdout
    key = hashlib.sha256("\0".join([compiler(), *variant, preprocessed]).encode()).hexdigest()
    folder = Path(os.environ.get(OBJECT_CACHE_ENV) or _private_folder().name)
    obj = folder / f"{Path(source).stem}-{key[:32]}.o"
    if not obj.exists():
        folder.mkdir(parents=True, exist_ok=True)
        fd, partial = tempfile.mkstemp(dir=folder, prefix=obj.stem, suffix=".o")
        os.close(fd)
        try:
            _run([*head, "-c", str(source), "-o", partial])
            os.replace(partial, obj)  # whole or absent for a process compiling the same object
        finally:
            Path(partial).unlink(missing_ok=True)
    return str(obj)


def _run(cmd):
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"compilation failed: {' '.join(cmd)}\n{proc.stderr}")
    return proc


LAW_ROW_FIELDS = {"X_p": "(pose).x", "Y_p": "(pose).y", "theta_p": "(pose).theta",
                  "X_d": "(ref).x", "Y_d": "(ref).y", "theta_d": "(ref).theta", "v_d": "(ref).v",
                  "omega_d": "(ref).omega",
                  "sigma": "(sigma)", "xi_1": "(gains).xi1", "xi_2": "(gains).xi2", "k_1": "(gains).k1",
                  "k_2": "(gains).k2", "alpha": "(gains).alpha", "beta": "(gains).beta", "c": "(gains).c"}
"""Where each argument of `derivations.numeric.LAW_ARGS` goes in the C API's structs."""
LAW_ROW_HEADER = "asmc_law_row.h"


def law_row_header():
    """C header for the test harnesses: one input row of the law in `LAW_ARGS` order.

    The SIL, PIL and benchmark harnesses exchange rows of ``ASMC_LAW_ROW_LEN`` numbers with
    Python; ``ASMC_LAW_ROW_LOAD(row, CONVERT, pose, ref, sigma, gains)`` fills the API's
    structs from one row, so the layout is written once (here, from the derivation's order).
    """
    fields = [LAW_ROW_FIELDS[str(a)] for a in LAW_ARGS]
    body = " \\\n".join(f"        {f} = CONVERT((row)[{i}]);" for i, f in enumerate(fields))
    index = "".join(f"#define ASMC_ROW_{f.replace('(', '').replace(')', '').replace('.', '_').upper()} {i}\n"
                    for i, f in enumerate(fields))
    return ("/* Written by codegen/cbuild.py from derivations.numeric.LAW_ARGS at build time: test code, "
            "do not edit or commit. */\n"
            "#ifndef ASMC_LAW_ROW_H\n#define ASMC_LAW_ROW_H\n"
            f"#define ASMC_LAW_ROW_LEN {len(fields)}\n{index}"
            "#define ASMC_LAW_ROW_LOAD(row, CONVERT, pose, ref, sigma, gains) \\\n    do { \\\n"
            f"{body} \\\n    }} while (0)\n#endif\n")


def write_law_row_header(folder):
    """Write `law_row_header` into ``folder`` (an include directory of a harness build); returns the folder."""
    folder = Path(folder)
    write_atomic(folder / LAW_ROW_HEADER, law_row_header())
    return folder
