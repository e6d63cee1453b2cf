"""The PIL inputs and what the Python reference says of them: `pil_inputs` (a fixed, seeded set of
float32 argument rows), `reference` (the expected code and command of each, from ``derivations.numeric``)
and `inputs_header` (the rows as exact IEEE-754 bit patterns for the target).

Examples
--------
>>> case = Case("normal", _row((0.0, 0.0, 0.0), (0.1, 0.1, 0.2, 1.0, 0.0), 0.0, (1, 1, 1, 1, 1.5, 0.5, 1)))
>>> len(case.values) == len(FIELDS)
True
"""
import math
import struct
from dataclasses import dataclass

import numpy as np

from codegen.gains_header import load_tuned_gains
from codegen.generate import REACHING, VARIANT
from derivations.gains import DEFAULT_GAINS
from derivations.numeric import LAW_ARGS, control_function, outside_domain

FLT_MAX = float(np.finfo(np.float32).max)
FIELDS = ("pose.x", "pose.y", "pose.theta", "ref.x", "ref.y", "ref.theta", "ref.v", "ref.omega", "sigma",
          "xi1", "xi2", "k1", "k2", "alpha", "beta", "c")
"""One input row: the 16 arguments in derivations.numeric.LAW_ARGS order."""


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


def float32_bits(x):
    """The IEEE-754 single-precision bit pattern of ``x`` (round to nearest).

    Examples
    --------
    >>> hex(float32_bits(1.0)), float32_value(float32_bits(0.1)) == float(np.float32(0.1))
    ('0x3f800000', True)
    """
    return struct.unpack("<I", struct.pack("<f", x))[0]


def float32_value(bits):
    """The float32 whose bit pattern is ``bits``."""
    return struct.unpack("<f", struct.pack("<I", bits))[0]


def inputs_header(cases):
    """C text of build/pil/pil_inputs.h: the inputs as exact IEEE-754 bit patterns."""
    lines = ["/* Written by verify/c/pil.py at build time: PIL inputs as float32 bit patterns. Do not commit. */",
             "#ifndef PIL_INPUTS_H", "#define PIL_INPUTS_H", "#include <stdint.h>",
             f"#define PIL_N {len(cases)}u", "/* order: " + ", ".join(FIELDS) + " */",
             f"static const uint32_t pil_inputs[{len(cases)}][{len(LAW_ARGS)}] = {{"]
    for i, case in enumerate(cases):
        words = ", ".join(f"0x{float32_bits(v):08x}u" for v in case.values)
        lines.append(f"    {{{words}}}, /* {i}: {case.label} */")
    lines += ["};", "#endif", ""]
    return "\n".join(lines)
