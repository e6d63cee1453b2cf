"""The Python side of the SIL check: what the generated C must return, from the reference expressions.

`law_reference` evaluates `derivations.numeric.control_function` (the lambdified law),
`wheel_reference`, `ramp_reference` and `turn_reference` the simulator's `verify.sim.plant`
(lambdified from `derivations/`), each in double at the inputs as the build received them (float-
rounded for a ``-DASMC_SINGLE`` build), and the error codes of the wrapper contract from those
values. Rows where the build's own rounding may decide either way are marked: the law's
``boundary`` (omega's denominator at the singular threshold) and ``cut`` (`at_wrap_cut`,
`ill_conditioned`: value not compared), the limits' ``boundary`` (code not compared).

Examples
--------
>>> from verify.c.sil_inputs import edge_rows
>>> codes = law_reference(edge_rows()["NaN/Inf in every field"])[2]
>>> bool((codes == CODES["ASMC_ERR_NONFINITE"]).all())
True
"""
import math

import numpy as np

from codegen.binding import CODES, SINGULAR_EPS
from derivations.numeric import LAW_ARGS, control_function, outside_domain
from derivations.symbols import GAINS
from verify.sim.plant import ramp, saturate, turn_limit, wheel_commands

TOLERANCE = {"double": 1e-12, "single": 1e-4}
"""Largest |C - Python| / max(1, |Python|) accepted per precision."""
DTYPE = {"double": np.float64, "single": np.float32}
GAIN_SLICE = slice(LAW_ARGS.index(GAINS[0]), LAW_ARGS.index(GAINS[-1]) + 1)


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
        scale = np.maximum.reduce([np.abs(w), np.abs(w_ref), allowed, np.ones_like(w)])
        boundary = gap <= 8 * np.finfo(DTYPE[precision]).eps * scale
    codes = np.where(limited, CODES["ASMC_TURN_LIMITED"], CODES["ASMC_OK"])
    codes[~((rate >= 0) & (per_speed >= 0) & ~np.isinf(per_speed))] = CODES["ASMC_ERR_ARGUMENT"]
    codes[~np.isfinite(rows[:, :4]).all(axis=1) | np.isnan(rate) | np.isnan(per_speed)] = CODES["ASMC_ERR_NONFINITE"]
    return v, omega, codes, boundary & (codes >= 0)
