"""The comparison of the SIL check: the C outputs and codes on a set of rows against `verify.c.sil_reference`.

Error metric ``|c - p| / max(1, |p|)`` (`relative_error`: relative for large values, absolute
below 1, so a command that should be 0 is not divided by ~0), within `TOLERANCE`; every error
code must equal the contract's except on the rows the reference marks as decided by rounding;
on an error code the command must be zeroed. One `Comparison` per input set.

Examples
--------
>>> float(relative_error(np.array([2e6 + 2]), np.array([2e6]))[0])
1e-06
"""
from dataclasses import dataclass, field

import numpy as np

from codegen.binding import CODES

from .sil_reference import TOLERANCE, law_reference, ramp_reference, turn_reference, wheel_reference

CODE_NAMES = {v: k for k, v in CODES.items()}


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
