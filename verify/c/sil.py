"""Software-in-the-loop check: the generated C against the Python reference (`derivations.numeric`).

``python -m verify.c.sil [--n N | --full] [--seed S]`` compiles ``codegen/generated/*.c`` with
``gcc -std=c99 -Wall -Wextra -Wpedantic -Werror -O2`` (double, and float with ``-DASMC_SINGLE
-Wdouble-promotion``), loads it through ctypes and compares ``asmc_control`` and
``asmc_wheel_speeds`` with the reference, ``asmc_ramp`` with `verify.sim.plant.ramp` and
``asmc_turn_limit`` with `verify.sim.plant.turn_limit`, on
inputs drawn with hypothesis plus hand-picked edges (s = 0 exactly, theta_e near +-pi, tiny and large errors, sigma = 0, the singular set,
NaN/Inf in every field, invalid gains, overflow). It builds again with
``-fsanitize=address,undefined`` and runs a sample plus the C error-code checks
(``verify/c/sil_src/error_codes.c``) under the sanitizers, and (when the simulation exists) runs
the closed-loop C driver against ``verify.sim.simulate``.

Error metric: ``|c - p| / max(1, |p|)`` for C result c and Python result p (relative for
large values, absolute below 1, so a command that should be 0 is not divided by ~0).
Tolerances: 1e-12 in double, 1e-4 in float. A float build is compared with the reference
evaluated in double at the float-rounded inputs, i.e. at what the C code actually received.
Error codes must equal the wrapper contract computed here from the reference values.
Two kinds of rows get their error code checked but not their value: within 2 ulps of the
theta_e = +-pi wrap (the law jumps there; rounding may pick either branch), and where the
rounding of omega's denominator 1 + c X_e alone could exceed a tenth of the tolerance
(`ill_conditioned`; ~0.1 % of the double draws, ~0.8 % of the float ones). The summary
prints how many values were compared per set, and a hash of the drawn inputs.
"""
import argparse
import ctypes
import hashlib
import math
import re
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from codegen.cbuild import GENERATED, compile_c, generated_sources, write_law_row_header
from common.cli import run
from common.errors import UserError
from common.files import write_atomic
from derivations.gains import DEFAULT_GAINS
from derivations.numeric import LAW_ARGS, control_function, outside_domain
from derivations.symbols import GAINS
from verify.c import closed_loop as sil_closed_loop
from verify.sim.plant import ramp, saturate, turn_limit, wheel_commands

ROOT = Path(__file__).resolve().parents[2]
HARNESS = Path(__file__).resolve().parent / "sil_src"
DEFAULT_BUILD = ROOT / "build" / "sil"
TOLERANCE = {"double": 1e-12, "single": 1e-4}
DTYPE = {"double": np.float64, "single": np.float32}
LAW_WIDTH, WHEEL_WIDTH, RAMP_WIDTH, TURN_WIDTH = len(LAW_ARGS), 7, 8, 6
RECOVER_WIDTH = LAW_WIDTH + 10
GAIN_SLICE = slice(LAW_ARGS.index(GAINS[0]), LAW_ARGS.index(GAINS[-1]) + 1)


def _header_constants():
    """Return codes and ASMC_SINGULAR_EPS read from the generated header (not retyped here)."""
    text = (GENERATED / "antislip_smc.h").read_text(encoding="utf-8")
    codes = {m[1]: int(m[2]) for m in re.finditer(r"#define (ASMC_(?:OK|ERR_\w+|RECOVERING|RAMPED|TURN_LIMITED))\s+\(?(-?\d+)\)?", text)}
    block = re.search(r"#ifdef ASMC_SINGLE\n#define ASMC_SINGULAR_EPS (\S+)f\n#else\n#define ASMC_SINGULAR_EPS (\S+)\n", text)
    return codes, {"single": float(block[1]), "double": float(block[2])}


CODES, SINGULAR_EPS = _header_constants()
CODE_NAMES = {v: k for k, v in CODES.items()}


# ----------------------------------------------------------------------------- building
LIBRARY_HARNESSES = ("harness.c", "recover_harness.c", "estimator_harness.c")
"""Batch entry points compiled into the shared library: law, wheels, ramp and turn limit; recovery; estimator."""


def build_library(build_dir=DEFAULT_BUILD, precision="double"):
    """The generated C plus the harnesses (`LIBRARY_HARNESSES`) as a shared library (strict flags)."""
    out = Path(build_dir) / f"libasmc_sil_{precision}.so"
    include = write_law_row_header(build_dir)
    return compile_c([*generated_sources(), *(HARNESS / h for h in LIBRARY_HARNESSES)], out, precision, shared=True,
                     include=[include])


def build_sanitized(build_dir=DEFAULT_BUILD, precision="double"):
    """(harness program, error-code program), both under -fsanitize=address,undefined."""
    build_dir = Path(build_dir)
    harness = compile_c([*generated_sources(), HARNESS / "harness.c"], build_dir / f"harness_asan_{precision}",
                        precision, sanitize=True, include=[write_law_row_header(build_dir)], extra=["-DASMC_SIL_MAIN"])
    codes = compile_c([*generated_sources(), HARNESS / "error_codes.c"], build_dir / f"error_codes_asan_{precision}",
                      precision, sanitize=True, include=[write_law_row_header(build_dir)])
    return harness, codes


class Library:
    """ctypes view of the harness batch functions (``estimator``: the estimator harness's view)."""

    def __init__(self, path):
        from verify.c.estimator_sil import Library as EstimatorLibrary

        self.lib = ctypes.CDLL(str(path))
        dp, ip = ctypes.POINTER(ctypes.c_double), ctypes.POINTER(ctypes.c_int)
        for name in ("asmc_sil_control_batch", "asmc_sil_wheels_batch", "asmc_sil_ramp_batch",
                     "asmc_sil_turn_batch", "asmc_sil_recover_batch"):
            getattr(self.lib, name).argtypes = [ctypes.c_int, dp, dp, ip]
            getattr(self.lib, name).restype = None
        self.estimator = EstimatorLibrary(path)

    def _batch(self, fn, rows, width_out):
        rows = np.ascontiguousarray(rows, dtype=np.float64)
        out = np.empty((len(rows), width_out))
        codes = np.empty(len(rows), dtype=np.intc)
        dp, ip = ctypes.POINTER(ctypes.c_double), ctypes.POINTER(ctypes.c_int)
        fn(len(rows), rows.ctypes.data_as(dp), out.ctypes.data_as(dp), codes.ctypes.data_as(ip))
        return out, codes.astype(int)

    def control(self, rows):
        """(out[N, 2] = (v, omega), codes[N]) from asmc_control."""
        return self._batch(self.lib.asmc_sil_control_batch, rows, 2)

    def wheels(self, rows):
        """(out[N, 3] = (left, right, scale), codes[N]) from asmc_wheel_speeds."""
        return self._batch(self.lib.asmc_sil_wheels_batch, rows, 3)

    def ramp(self, rows):
        """(out[N, 3] = (left, right, scale), codes[N]) from asmc_ramp; rows of `RAMP_WIDTH`:
        command left, right, scale, previous left, right, accel_limit, wheel_radius, dt."""
        return self._batch(self.lib.asmc_sil_ramp_batch, rows, 3)

    def turn_limit(self, rows):
        """(out[N, 2] = (v, omega), codes[N]) from asmc_turn_limit; rows of `TURN_WIDTH`:
        v, omega, omega_ref, v_applied, rate, per_speed."""
        return self._batch(self.lib.asmc_sil_turn_batch, rows, 2)

    def recover(self, rows):
        """(out[N, 2] = (v, omega), codes[N]) from asmc_control_recover; rows of `RECOVER_WIDTH`: the
        law row (`derivations.numeric.LAW_ARGS`), the recovery mode (0 stop, 1 blend) and its 9
        parameters (`derivations.recovery.RECOVERY_PARAMS`)."""
        return self._batch(self.lib.asmc_sil_recover_batch, rows, 2)


def run_program(exe, kind, rows):
    """Run the sanitizer harness on ``rows``; same return as `Library.control`/`wheels`.

    Raises RuntimeError if the program fails or a sanitizer reports anything.
    """
    rows = np.ascontiguousarray(rows, dtype=np.float64)
    width_out = 2 if kind in ("control", "turn") else 3  # wheels and ramp: (left, right, scale)
    proc = subprocess.run([str(exe), kind, str(len(rows))], input=rows.tobytes(), capture_output=True)
    if proc.returncode != 0 or proc.stderr:
        raise RuntimeError(f"{exe.name} {kind} failed (exit {proc.returncode}):\n{proc.stderr.decode(errors='replace')}")
    nout = len(rows) * width_out
    out = np.frombuffer(proc.stdout[:8 * nout], dtype=np.float64).reshape(len(rows), width_out)
    codes = np.frombuffer(proc.stdout[8 * nout:], dtype=np.intc).astype(int)
    return out, codes


# ----------------------------------------------------------------------------- inputs
def law_strategy():
    """Hypothesis strategy for one row of the 16 law inputs (finite; valid-or-edge gains)."""
    from hypothesis import strategies as st

    def fl(lo, hi):
        return st.floats(lo, hi, allow_nan=False, allow_infinity=False)

    @st.composite
    def row(draw):
        x, y, th = draw(fl(-100, 100)), draw(fl(-100, 100)), draw(fl(-4 * math.pi, 4 * math.pi))
        scale = draw(st.sampled_from([1.0, 1.0, 1.0, 1e-3, 1e-9]))  # tiny errors on purpose
        dx, dy = draw(fl(-20, 20)) * scale, draw(fl(-20, 20)) * scale
        dth = draw(st.one_of(fl(-7, 7), fl(-7, 7), fl(-1e-6, 1e-6), st.tuples(
            st.sampled_from([math.pi, -math.pi]), st.sampled_from([1.0, -1.0]), fl(1e-9, 1e-3)).map(
            lambda t: t[0] + t[1] * t[2])))  # near the wrap cut, not on it (edges cover "on")
        vd, wd, sig = draw(fl(-3, 3)), draw(fl(-3, 3)), draw(fl(-0.6, 0.6))
        gains = [draw(fl(0, 10)) for _ in range(4)] + [draw(fl(0.05, 3)), draw(fl(0, 1.5)), draw(fl(0.01, 10))]
        # Beyond the singular set (1 + c X_e < 0) only the error code can be compared: mirror three
        # in four such draws into the domain (X_e -> -X_e) so that most rows compare values.
        xe = (math.cos(th) + sig * math.sin(th)) * dx + (math.sin(th) - sig * math.cos(th)) * dy
        if 1 + gains[6] * xe < 0 and draw(st.sampled_from([True, True, True, False])):
            dx, dy = -dx, -dy
        return (x, y, th, x + dx, y + dy, th + dth, vd, wd, sig, *gains)

    return row()


def wheel_strategy():
    """Hypothesis strategy for one row of wheel-helper inputs (v, omega, i_L, i_R, R, b, limit)."""
    from hypothesis import strategies as st

    def fl(lo, hi):
        return st.floats(lo, hi, allow_nan=False, allow_infinity=False)

    limit = st.one_of(fl(0.05, 10), st.just(math.inf))
    return st.tuples(fl(-5, 5), fl(-5, 5), fl(-0.5, 0.9), fl(-0.5, 0.9), fl(0.05, 1), fl(0.1, 3), limit)


def ramp_strategy():
    """Hypothesis strategy for one row of ramp inputs (`RAMP_WIDTH`; changes large and small)."""
    from hypothesis import strategies as st

    def fl(lo, hi):
        return st.floats(lo, hi, allow_nan=False, allow_infinity=False)

    @st.composite
    def row(draw):
        prev = (draw(fl(-10, 10)), draw(fl(-10, 10)))
        step = draw(st.sampled_from([1.0, 1.0, 0.1, 1e-3]))
        cmd = (prev[0] + step * draw(fl(-20, 20)), prev[1] + step * draw(fl(-20, 20)))
        accel = draw(st.one_of(fl(0.1, 20), fl(0.1, 20), st.just(math.inf)))
        return (*cmd, draw(fl(0.0, 1.0)), *prev, accel, draw(fl(0.05, 1)), draw(fl(0.001, 0.1)))

    return row()


def draw_rows(strategy, n, seed=0):
    """``n`` examples of ``strategy`` drawn by hypothesis (fixed seed, no database)."""
    from hypothesis import HealthCheck, Phase, given, settings
    from hypothesis import seed as hseed

    rows = []

    @hseed(seed)
    @settings(max_examples=n, database=None, deadline=None, phases=[Phase.generate],
              suppress_health_check=list(HealthCheck))
    @given(strategy)
    def collect(r):
        rows.append(r)

    collect()
    return np.array(rows[:n], dtype=float).reshape(-1, len(rows[0]) if rows else 0)


def _base_row(**kw):
    g = DEFAULT_GAINS.as_tuple()
    row = dict(x=0.5, y=0.5, th=0.785, xd=0.0, yd=1.0, thd=0.0, vd=1.0, wd=-1.0, sigma=0.05)
    row.update(kw)
    return [row["x"], row["y"], row["th"], row["xd"], row["yd"], row["thd"], row["vd"], row["wd"], row["sigma"],
            *kw.get("gains", g)]


def _exact_zero_surface_rows():
    """Rows with s1 = X_e = 0 and s2 = theta_e + c Y_e + atan(sigma) = 0 exactly in double.

    theta_p = 0 gives X_e = dX - sigma dY and Y_e = sigma dX + dY (Eq. 20); choose dY = 1,
    dX = sigma, then theta_e = -(c Y_e + atan sigma); keep candidates where the double
    arithmetic of the law lands exactly on 0 (checked with the same expressions).
    """
    rows = [_base_row(x=0, y=0, th=0, xd=0, yd=0, thd=0, sigma=0.0)]  # on the reference: s = 0
    for sigma in (0.0, 0.05, -0.1, 0.25):
        for c in (0.5, 1.0, 2.0, 4.0):
            ye = sigma * sigma + 1.0
            the = -(c * ye + math.atan(sigma))
            if not -math.pi < the <= math.pi:
                continue
            s2 = c * ye + math.atan2(math.sin(the), math.cos(the)) + math.atan(sigma)
            xe = (sigma - 0.0) * 1.0 + (1.0 - 0.0) * (0.0 - sigma * 1.0)
            if s2 == 0.0 and xe == 0.0:
                g = DEFAULT_GAINS.as_tuple()[:6] + (c,)
                rows.append(_base_row(x=0, y=0, th=0, xd=sigma, yd=1.0, thd=the, sigma=sigma, gains=g))
    return rows


def edge_rows():
    """{label: rows} of hand-picked edges (see the module docstring)."""
    g = DEFAULT_GAINS.as_tuple()
    edges = {"s = 0 exactly": _exact_zero_surface_rows()}
    edges["theta_e near +-pi"] = [
        _base_row(th=th, thd=th + side * math.pi + off, sigma=sig)
        for th in (0.0, 1.0, -2.5, 30.0) for side in (1, -1) for sig in (0.0, 0.1)
        for off in (0.0, 1e-15, -1e-15, 1e-9, -1e-9, 1e-6, -1e-6, 1e-3, -1e-3)]
    edges["tiny errors"] = [
        _base_row(xd=0.5 + d, yd=0.5 - d, thd=0.785 + d, sigma=sig)
        for d in (0.0, 1e-300, 1e-200, 1e-100, 5e-324, 1e-15, 1e-10, 1e-6) for sig in (0.0, 0.05)]
    edges["large errors"] = [
        _base_row(x=0, y=0, th=th, xd=d, yd=-d / 3, thd=th + 2.0, sigma=sig)
        for d in (1e2, 1e3, 1e4, -1e4, 1e6) for th in (0.0, 2.0) for sig in (0.0, 0.3)]
    edges["sigma = 0"] = [_base_row(sigma=0.0, thd=t) for t in np.linspace(-3, 3, 13)]
    edges["sigma = +-1 (45 deg slip)"] = [_base_row(sigma=s, thd=t) for s in (1.0, -1.0) for t in (-1.0, 0.0, 1.0)]
    c = g[6]
    edges["singular set"] = [
        _base_row(x=0, y=0, th=0, xd=-(1 - f * eps) / c, sigma=0.0) for eps in SINGULAR_EPS.values()
        for f in (0.0, 0.5, -0.5, 0.999, -0.999, 1.5, -1.5, 4.0, -4.0, 100.0)]
    nonfinite = []
    for i in range(LAW_WIDTH):
        for bad in (math.nan, math.inf, -math.inf):
            row = _base_row()
            row[i] = bad
            nonfinite.append(row)
    edges["NaN/Inf in every field"] = nonfinite
    invalid = []
    for i, bad in ((9, -1e-9), (10, -1.0), (11, -1e-9), (12, -3.0), (13, 0.0), (13, -1.0), (14, -1e-9),
                   (15, 0.0), (15, -1.0)):
        row = _base_row()
        row[i] = bad
        invalid.append(row)
    edges["invalid gains"] = invalid
    edges["zero xi, k, beta"] = [_base_row(gains=(0.0, 0.0, 0.0, 0.0, a, 0.0, c)) for a in (0.5, 1.0, 2.0)]
    edges["overflow"] = [_base_row(x=0, y=0, th=0, xd=1e3, sigma=0.0, gains=(1e300, 1.0, 1.0, 1.0, 3.0, 0.5, 0.5)),
                         _base_row(x=0, y=0, th=0, xd=1e200, sigma=0.0)]
    return {k: np.array(v, dtype=float) for k, v in edges.items()}


def wheel_edge_rows():
    """{label: rows} of wheel-helper edges."""
    base = [1.0, 0.5, 0.1, 0.05, 0.3, 1.0, 2.5]
    edges = {"saturating": [[v, w, 0.1, 0.0, 0.3, 1.0, 2.5] for v in (5.0, -8.0, 0.0) for w in (0.0, 6.0, -20.0)],
             "no limit (inf)": [[9.0, 3.0, 0.0, 0.0, 0.3, 1.0, math.inf]],
             "i = 1 (singular)": [[1.0, 0.5, 1.0, 0.0, 0.3, 1.0, 2.5]] + [
                 [1.0, 0.5, 0.0, 1.0 - f * eps, 0.3, 1.0, 2.5] for eps in SINGULAR_EPS.values() for f in (0.5, 2.0)],
             "invalid vehicle": [[1.0, 0.5, 0.0, 0.0, r, b, lim] for r, b, lim in
                                 ((0.0, 1.0, 2.5), (-0.3, 1.0, 2.5), (0.3, 0.0, 2.5), (0.3, 1.0, 0.0), (0.3, 1.0, -1.0))]}
    nonfinite = []
    for i in range(WHEEL_WIDTH):
        for bad in (math.nan, math.inf, -math.inf):
            if i == 6 and bad == math.inf:
                continue  # an infinite limit means "no limit"
            row = list(base)
            row[i] = bad
            nonfinite.append(row)
    edges["NaN/Inf in every field"] = nonfinite
    return {k: np.array(v, dtype=float) for k, v in edges.items()}


def ramp_edge_rows():
    """{label: rows} of ramp edges (command left, right, scale, previous left, right, accel, R, dt)."""
    base = [5.0, 2.0, 1.0, 0.0, 0.0, 2.5, 0.3, 0.01]
    exact = 2.5 * 0.01 / 0.3  # a change of exactly accel_limit * dt at the surface: not limited
    edges = {"standing start": [[wl, wr, 1.0, 0.0, 0.0, a, 0.3, 0.01] for wl, wr in ((8.3, 8.3), (8.3, 4.0), (-8.3, 2.0))
                                for a in (0.5, 2.5, 10.0)],
             "steady (no change)": [[3.0, 3.5, 0.7, 3.0, 3.5, 2.5, 0.3, 0.01], [0.0, 0.0, 1.0, 0.0, 0.0, 2.5, 0.3, 0.01]],
             "one side changes": [[3.0, 6.0, 1.0, 3.0, 3.0, 2.5, 0.3, 0.01], [-1.0, 3.0, 1.0, 3.0, 3.0, 2.5, 0.3, 0.01]],
             "reversal": [[-8.0, -8.0, 1.0, 8.0, 8.0, 2.5, 0.3, 0.01]],
             "at the limit": [[1.0 + exact, 1.0, 1.0, 1.0, 1.0, 2.5, 0.3, 0.01]],
             "no limit (inf)": [[8.0, -8.0, 1.0, 0.0, 0.0, math.inf, 0.3, 0.01]],
             "invalid accel, radius, dt": [[*base[:5], a, r, dt] for a, r, dt in
                                           ((0.0, 0.3, 0.01), (-1.0, 0.3, 0.01), (-math.inf, 0.3, 0.01),
                                            (2.5, 0.0, 0.01), (2.5, -0.3, 0.01), (2.5, 0.3, 0.0), (2.5, 0.3, -0.01))]}
    nonfinite = []
    for i in (0, 1, 3, 4, 5, 6, 7):  # the scale is passed through, not read
        for bad in (math.nan, math.inf, -math.inf):
            if i == 5 and not math.isnan(bad):
                continue  # an infinite accel_limit means "no limit"; -inf is in the invalid set
            row = list(base)
            row[i] = bad
            nonfinite.append(row)
    edges["NaN/Inf in every field"] = nonfinite
    return {k: np.array(v, dtype=float) for k, v in edges.items()}


def turn_strategy():
    """Hypothesis strategy for one row of turn-limit inputs (`TURN_WIDTH`; inside and beyond the bound)."""
    from hypothesis import strategies as st

    def fl(lo, hi):
        return st.floats(lo, hi, allow_nan=False, allow_infinity=False)

    rate = st.one_of(fl(0, 1), st.just(0.0), st.just(math.inf))
    return st.tuples(fl(-3, 3), fl(-5, 5), fl(-1, 1), fl(-3, 3), rate, st.one_of(fl(0, 2), st.just(0.0)))


def turn_edge_rows():
    """{label: rows} of turn-limit edges (v, omega, omega_ref, v_applied, rate, per_speed)."""
    base = [1.0, 0.3, 0.0, 0.5, 0.0, 0.05]
    edges = {"standing start": [[0.2, w, 0.0, 0.0, 0.0, k] for w in (0.5, -0.5, 0.0) for k in (0.05, 1.0)],
             "reference turn passes": [[1.0, 0.2, 0.2, 1.0, 0.0, 0.05], [1.0, 0.3, 0.2, 1.0, 0.0, 0.05],
                                       [1.0, 0.1, 0.2, -1.0, 0.0, 0.05]],
             "at the bound": [[1.0, 0.05, 0.0, 1.0, 0.0, 0.05], [1.0, -0.125, -0.1, 0.5, 0.0, 0.05]],
             "no limit (inf)": [[1.0, 5.0, 0.0, 0.0, math.inf, 0.0], [1.0, -5.0, 0.0, 2.0, math.inf, 0.05]],
             "invalid rate, per_speed": [[*base[:4], r, k] for r, k in
                                         ((-0.1, 0.05), (-math.inf, 0.05), (0.0, -0.05), (0.0, math.inf),
                                          (0.0, -math.inf))]}
    nonfinite = []
    for i in range(TURN_WIDTH):
        for bad in (math.nan, math.inf, -math.inf):
            if i >= 4 and not math.isnan(bad):
                continue  # an infinite rate means "no limit"; the rest are in the invalid set
            row = list(base)
            row[i] = bad
            nonfinite.append(row)
    edges["NaN/Inf in every field"] = nonfinite
    return {k: np.array(v, dtype=float) for k, v in edges.items()}


# ----------------------------------------------------------------------------- reference
def _rounded(rows, precision):
    """The inputs as the C build sees them (float32-rounded for a single build, in double)."""
    with np.errstate(over="ignore"):
        return rows.astype(DTYPE[precision]).astype(np.float64)


def _fits(x, precision):
    return np.isfinite(x) & (np.abs(x) <= np.finfo(DTYPE[precision]).max)


def law_reference(rows, precision="double"):
    """(v, omega, expected codes) of the wrapper contract, from `derivations.numeric` in double."""
    rows = _rounded(rows, precision)
    f = control_function("exact", "tanh")
    with np.errstate(all="ignore"):
        v, omega, den = (np.broadcast_to(np.asarray(o, dtype=float), len(rows)).copy() for o in f(*rows.T))
    g = rows[:, GAIN_SLICE]
    codes = np.full(len(rows), CODES["ASMC_OK"])
    bad_result = ~(_fits(v, precision) & _fits(omega, precision))
    codes[bad_result] = CODES["ASMC_ERR_NONFINITE"]
    codes[outside_domain(den, SINGULAR_EPS[precision])] = CODES["ASMC_ERR_SINGULAR"]
    codes[~np.isfinite(den)] = CODES["ASMC_ERR_NONFINITE"]
    bad_gains = (g[:, :4] < 0).any(axis=1) | ~(g[:, 6] > 0) | ~(g[:, 4] > 0) | (g[:, 5] < 0)
    codes[bad_gains] = CODES["ASMC_ERR_GAINS"]
    codes[~np.isfinite(rows).all(axis=1)] = CODES["ASMC_ERR_NONFINITE"]
    # den this close to the threshold may fall either side after rounding
    boundary = np.abs(den - SINGULAR_EPS[precision]) < 1e3 * np.finfo(DTYPE[precision]).eps * (1 + np.abs(den - 1))
    return v, omega, codes, boundary, at_wrap_cut(rows, precision) | ill_conditioned(rows, den, precision)


def ill_conditioned(rows, den, precision):
    """Rows where rounding in omega's denominator 1 + c X_e alone could use a tenth of the tolerance.

    The condition number of 1 + c X_e is kappa = (1 + c (|dX| + |dY|)(1 + |sigma|)) / |1 + c X_e|;
    an implementation in precision eps cannot promise better than ~eps kappa there, whatever
    code computes it. Such rows (near the singular set, with large c or errors) get their
    error code checked only.
    """
    with np.errstate(all="ignore"):
        spread = (np.abs(rows[:, 3] - rows[:, 0]) + np.abs(rows[:, 4] - rows[:, 1])) * (1 + np.abs(rows[:, 8]))
        kappa = (1 + np.abs(rows[:, 15]) * spread) / np.abs(den)
        return np.finfo(DTYPE[precision]).eps * kappa > TOLERANCE[precision] / 10


def at_wrap_cut(rows, precision):
    """Rows whose heading error is within rounding of the +-pi cut of the theta_e wrap.

    There the law jumps (s2 contains the wrapped theta_e), and the C code's own rounding of
    theta_d - theta_p may pick the other branch: only the error code is compared there.
    The band is 2 ulps of the largest angle involved in the precision of the build (the
    rounding of the C code's subtraction; the inputs are already rounded).
    """
    with np.errstate(all="ignore"):
        d = rows[:, 5] - rows[:, 2]
        wrapped = np.arctan2(np.sin(d), np.cos(d))
        scale = np.maximum(np.maximum(np.abs(rows[:, 2]), np.abs(rows[:, 5])), math.pi)
        band = 2 * np.spacing(scale.astype(DTYPE[precision])).astype(float)
        return np.abs(np.abs(wrapped) - math.pi) < band


def wheel_reference(rows, precision="double"):
    """(left, right, scale, expected codes) from `verify.sim.plant` (lambdified Eq. 8 and saturation)."""

    rows = _rounded(rows, precision)
    v, w, il, ir, r, b, lim = rows.T
    with np.errstate(all="ignore"):
        wl, wr = wheel_commands(v, w, il, ir, r, b)
        sl, sr, sat = saturate(wl, wr, r, lim)
        peak = r * np.maximum(np.abs(wl), np.abs(wr))
        scale = np.where(sat, lim / peak, 1.0)
    codes = np.full(len(rows), CODES["ASMC_OK"])
    codes[~(np.isfinite(wl) & np.isfinite(wr))] = CODES["ASMC_ERR_NONFINITE"]
    eps = SINGULAR_EPS[precision]
    codes[(np.abs(1 - il) < eps) | (np.abs(1 - ir) < eps)] = CODES["ASMC_ERR_SINGULAR"]
    codes[~((r > 0) & (b > 0) & (lim > 0))] = CODES["ASMC_ERR_ARGUMENT"]
    codes[~np.isfinite(rows[:, :6]).all(axis=1) | np.isnan(lim)] = CODES["ASMC_ERR_NONFINITE"]
    return sl, sr, scale, codes


def ramp_reference(rows, precision="double"):
    """(left, right, scale, expected codes, boundary) from `verify.sim.plant.ramp` at the rounded inputs.

    ``boundary``: rows whose change is within rounding of accel_limit * dt, where the build's
    precision may decide either way (code not compared; values still are).
    """
    rows = _rounded(rows, precision)
    wl, wr, scale, pl, pr, accel, r, dt = rows.T
    with np.errstate(all="ignore"):
        left, right, limited = ramp(wl, wr, pl, pr, r, accel, dt)
        change = r * np.maximum(np.abs(wl - pl), np.abs(wr - pr))
        allowed = accel * dt
        boundary = np.abs(change - allowed) <= 8 * np.finfo(DTYPE[precision]).eps * np.maximum(change, allowed)
    codes = np.where(limited, CODES["ASMC_RAMPED"], CODES["ASMC_OK"])
    codes[~((accel > 0) & (r > 0) & (dt > 0))] = CODES["ASMC_ERR_ARGUMENT"]
    codes[~np.isfinite(rows[:, [0, 1, 3, 4, 6, 7]]).all(axis=1) | np.isnan(accel)] = CODES["ASMC_ERR_NONFINITE"]
    return left, right, scale, codes, boundary & (codes >= 0)


def turn_reference(rows, precision="double"):
    """(v, omega, expected codes, boundary) from `verify.sim.plant.turn_limit` at the rounded inputs.

    ``boundary``: rows whose |omega - omega_ref| is within rounding of the bound (code not compared).
    """
    rows = _rounded(rows, precision)
    v, w, w_ref, v_applied, rate, per_speed = rows.T
    with np.errstate(all="ignore"):
        omega, limited = turn_limit(w, w_ref, v_applied, rate, per_speed)
        allowed = rate + per_speed * np.abs(v_applied)
        gap = np.abs(np.abs(w - w_ref) - allowed)
        boundary = gap <= 8 * np.finfo(DTYPE[precision]).eps * np.maximum.reduce([np.abs(w), np.abs(w_ref), allowed, np.ones_like(w)])
    codes = np.where(limited, CODES["ASMC_TURN_LIMITED"], CODES["ASMC_OK"])
    codes[~((rate >= 0) & (per_speed >= 0) & ~np.isinf(per_speed))] = CODES["ASMC_ERR_ARGUMENT"]
    codes[~np.isfinite(rows[:, :4]).all(axis=1) | np.isnan(rate) | np.isnan(per_speed)] = CODES["ASMC_ERR_NONFINITE"]
    return v, omega, codes, boundary & (codes >= 0)


# ----------------------------------------------------------------------------- comparing
def relative_error(c_value, py_value):
    """|c - p| / max(1, |p|), elementwise."""
    return np.abs(c_value - py_value) / np.maximum(1.0, np.abs(py_value))


@dataclass
class Comparison:
    """Result of one input set against the reference."""

    label: str
    precision: str
    n: int
    code_mismatches: int
    compared: int
    max_error: dict = field(default_factory=dict)
    failures: list = field(default_factory=list)

    @property
    def ok(self):
        return self.code_mismatches == 0 and all(e <= TOLERANCE[self.precision] for e in self.max_error.values())


def compare_law(label, rows, out, codes, precision):
    """Compare asmc_control's outputs on ``rows`` with the reference."""
    v, omega, expected, boundary, cut = law_reference(rows, precision)
    mismatch = (codes != expected) & ~boundary
    stopped = (out == 0).all(axis=1)
    mismatch |= (codes != CODES["ASMC_OK"]) & ~stopped  # on error the command must be {0, 0}
    ok = (codes == CODES["ASMC_OK"]) & (expected == CODES["ASMC_OK"]) & ~cut
    errs = {"v": relative_error(out[ok, 0], v[ok]), "omega": relative_error(out[ok, 1], omega[ok])}
    res = Comparison(label, precision, len(rows), int(mismatch.sum()), int(ok.sum()),
                     {k: float(e.max(initial=0.0)) for k, e in errs.items()})
    for i in np.flatnonzero(mismatch)[:3]:
        res.failures.append(f"{label}: row {rows[i].tolist()} gave {CODE_NAMES.get(codes[i], codes[i])}, "
                            f"expected {CODE_NAMES.get(expected[i], expected[i])}, command {out[i].tolist()}")
    for k, e in errs.items():
        for j in np.flatnonzero(e > TOLERANCE[precision])[:3]:
            i = np.flatnonzero(ok)[j]
            ref = (v if k == "v" else omega)[i]
            res.failures.append(f"{label}: {k} C {out[i, 0 if k == 'v' else 1]!r} vs Python {ref!r} "
                                f"(error {e[j]:.3g}) at {rows[i].tolist()}")
    return res


def _compare_outputs(label, what, rows, out, codes, precision, reference, expected, ok, mismatch,
                     show_command=False, names=("left", "right", "scale")):
    """The output-by-output comparison shared by `compare_wheels`, `compare_ramp` and `compare_turn`."""
    errs = {k: relative_error(out[ok, n], r[ok]) for n, (k, r) in enumerate(zip(names, reference))}
    res = Comparison(label, precision, len(rows), int(mismatch.sum()), int(ok.sum()),
                     {k: float(e.max(initial=0.0)) for k, e in errs.items()})
    for i in np.flatnonzero(mismatch)[:3]:
        res.failures.append(f"{label}: row {rows[i].tolist()} gave {CODE_NAMES.get(codes[i], codes[i])}, "
                            f"expected {CODE_NAMES.get(expected[i], expected[i])}"
                            + (f", command {out[i].tolist()}" if show_command else ""))
    for k, e in errs.items():
        if e.max(initial=0.0) > TOLERANCE[precision]:
            i = np.flatnonzero(ok)[int(np.argmax(e))]
            res.failures.append(f"{label}: {what} {k} error {e.max():.3g} at {rows[i].tolist()}")
    return res


def compare_wheels(label, rows, out, codes, precision):
    """Compare asmc_wheel_speeds' outputs on ``rows`` with `verify.sim.plant`."""
    sl, sr, scale, expected = wheel_reference(rows, precision)
    mismatch = codes != expected
    mismatch |= (codes != CODES["ASMC_OK"]) & ~(out == 0).all(axis=1)
    ok = (codes == CODES["ASMC_OK"]) & (expected == CODES["ASMC_OK"])
    return _compare_outputs(label, "wheel", rows, out, codes, precision, (sl, sr, scale), expected, ok, mismatch)


def compare_ramp(label, rows, out, codes, precision):
    """Compare asmc_ramp's outputs on ``rows`` with `verify.sim.plant.ramp` (scale passed through)."""
    left, right, scale, expected, boundary = ramp_reference(rows, precision)
    mismatch = (codes != expected) & ~boundary
    mismatch |= (codes < 0) & ~(out == 0).all(axis=1)  # on error the command must be {0, 0, 0}
    ok = (codes >= 0) & (expected >= 0)
    return _compare_outputs(label, "ramp", rows, out, codes, precision, (left, right, scale), expected, ok,
                            mismatch, show_command=True)


def compare_turn(label, rows, out, codes, precision):
    """Compare asmc_turn_limit's outputs on ``rows`` with `verify.sim.plant.turn_limit` (v passed through)."""
    v, omega, expected, boundary = turn_reference(rows, precision)
    mismatch = (codes != expected) & ~boundary
    mismatch |= (codes < 0) & ~(out == 0).all(axis=1)  # on error the command must be {0, 0}
    ok = (codes >= 0) & (expected >= 0)
    return _compare_outputs(label, "turn limit", rows, out, codes, precision, (v, omega), expected, ok, mismatch,
                            show_command=True, names=("v", "omega"))


def turn_sets(n, seed=0):
    """{label: rows}: n hypothesis draws, then every turn-limit edge set."""
    sets = {f"turn limit: hypothesis (seed {seed})": draw_rows(turn_strategy(), n, seed)}
    sets.update({f"turn limit: {k}": v for k, v in turn_edge_rows().items()})
    return sets


def ramp_sets(n, seed=0):
    """{label: rows}: n hypothesis draws, then every ramp edge set."""
    sets = {f"ramp: hypothesis (seed {seed})": draw_rows(ramp_strategy(), n, seed)}
    sets.update({f"ramp: {k}": v for k, v in ramp_edge_rows().items()})
    return sets


def law_sets(n, seed=0):
    """{label: rows}: n hypothesis draws, then every edge set."""
    sets = {f"hypothesis (seed {seed})": draw_rows(law_strategy(), n, seed)}
    sets.update({f"edge: {k}": v for k, v in edge_rows().items()})
    return sets


def wheel_sets(n, seed=0):
    sets = {f"wheels: hypothesis (seed {seed})": draw_rows(wheel_strategy(), n, seed)}
    sets.update({f"wheels: {k}": v for k, v in wheel_edge_rows().items()})
    return sets


def check(n=5000, seed=0, sanitize_n=1000, build_dir=DEFAULT_BUILD, log=print):
    """Run every comparison; returns (list of `Comparison`, dict of extra results)."""
    build_dir = Path(build_dir)
    t0 = time.perf_counter()
    log(f"drawing {n} law inputs and {max(n // 5, 200)} wheel inputs with hypothesis (seed {seed}) ...")
    laws, wheels, ramps = law_sets(n, seed), wheel_sets(max(n // 5, 200), seed), ramp_sets(max(n // 5, 200), seed)
    turns = turn_sets(max(n // 5, 200), seed)
    digest = hashlib.sha256(b"".join(r.tobytes() for r in (*laws.values(), *wheels.values(), *ramps.values(),
                                                            *turns.values()))).hexdigest()[:16]
    log(f"  {sum(len(r) for r in laws.values())} law rows, {sum(len(r) for r in wheels.values())} wheel rows "
        f"(inputs sha256 {digest}, {time.perf_counter() - t0:.1f} s)")
    results = []
    for precision in ("double", "single"):
        log(f"building {precision} with strict flags in {build_dir} ...")
        lib = Library(build_library(build_dir, precision))
        for label, rows in laws.items():
            results.append(compare_law(label, rows, *lib.control(rows), precision))
        for label, rows in wheels.items():
            results.append(compare_wheels(label, rows, *lib.wheels(rows), precision))
        for label, rows in ramps.items():
            results.append(compare_ramp(label, rows, *lib.ramp(rows), precision))
        for label, rows in turns.items():
            results.append(compare_turn(label, rows, *lib.turn_limit(rows), precision))
    extra = {}
    for precision in ("double", "single"):
        log(f"building {precision} with -fsanitize=address,undefined ...")
        harness, codes_exe = build_sanitized(build_dir, precision)
        proc = subprocess.run([str(codes_exe)], capture_output=True, text=True)
        extra[f"C error-code checks ({precision}, sanitized)"] = (proc.returncode == 0 and not proc.stderr,
                                                                  proc.stdout.strip().splitlines()[-1:])
        sample = {k: (v[:sanitize_n] if k.startswith("hypothesis") else v) for k, v in laws.items()}
        for label, rows in sample.items():
            results.append(compare_law(f"sanitized {label}", rows, *run_program(harness, "control", rows), precision))
        wsample = {k: (v[:sanitize_n] if "hypothesis" in k else v) for k, v in wheels.items()}
        for label, rows in wsample.items():
            results.append(compare_wheels(f"sanitized {label}", rows, *run_program(harness, "wheels", rows),
                                          precision))
        rsample = {k: (v[:sanitize_n] if "hypothesis" in k else v) for k, v in ramps.items()}
        for label, rows in rsample.items():
            results.append(compare_ramp(f"sanitized {label}", rows, *run_program(harness, "ramp", rows), precision))
        tsample = {k: (v[:sanitize_n] if "hypothesis" in k else v) for k, v in turns.items()}
        for label, rows in tsample.items():
            results.append(compare_turn(f"sanitized {label}", rows, *run_program(harness, "turn", rows), precision))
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
    parser.add_argument("--n", type=int, default=5000, help="hypothesis law inputs (default 5000)")
    parser.add_argument("--full", action="store_true",
                        help="the full check: 100,000 law inputs, every shipped scenario in closed loop")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--sanitize-n", type=int, default=1000, help="hypothesis rows run under the sanitizers")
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
