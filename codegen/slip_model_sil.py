"""SIL of ``asmc_slip_model_evaluate``: the generated C against `derivations.slope_model.evaluate_numeric`.

`random_rows` draws inputs across the model's range (gravity on planes up to 35 deg at any heading,
speeds through the floor and reversing, turn rates of tight turns, coefficients of either sign, some
clamps active); `compare` runs them through a `codegen.binding.Library` and the NumPy form and gives
the largest error relative to max(|reference|, 1) per output. `error_rows` are one row per error
rule of the C API with the code it must return.

Examples
--------
>>> rows = random_rows(3, seed=0)
>>> rows.shape
(3, 18)
>>> bool(np.allclose(np.linalg.norm(rows[:, :3], axis=1), 1.0))
True
"""
import numpy as np

from derivations.slope_model_coefficients import PAPER_MODEL

from .binding import CODES
from .slip_model import GRAVITY_TOLERANCE, OUTPUTS, evaluate_reference

# Spread of each coefficient (COEFFICIENT_NAMES order): a few times what a robot shows.
_SPREAD = np.array([0.05, 0.3, 0.05, 0.1, 0.2, 0.2, 0.1, 0.0, 0.3, 0.2, 0.2, 0.05, 0.2])
TOLERANCE = {"double": 1e-12, "single": 2e-6}
"""Largest |C - reference| / max(|reference|, 1) per output. Measured on 20 000 rows (seed 3): double
2.2e-16, single 2.9e-7 (track_scale; the float rounding of the inputs is part of it, as firmware
would receive them); the single bound has a margin of about 7."""


def random_rows(n, seed=0):
    """(n, 18) rows: gravity_body[3], v, omega, the 13 coefficients."""
    rng = np.random.default_rng(seed)
    phi, azimuth = np.radians(rng.uniform(0, 35, n)), rng.uniform(-np.pi, np.pi, n)
    gravity = np.stack([np.sin(phi) * np.cos(azimuth), np.sin(phi) * np.sin(azimuth), -np.cos(phi)], axis=1)
    v = rng.uniform(-2.0, 2.0, n)
    omega = rng.uniform(-1.5, 1.5, n)
    coef = rng.normal(size=(n, len(_SPREAD))) * _SPREAD
    coef[:, 7] = rng.uniform(0.3, 1.2, n)  # k_0: chi from 0.8 to 3.3 on level ground
    return np.column_stack([gravity, v, omega, coef])


def reference(rows):
    """(N, 5) of the NumPy form, in the C struct's order (sigma, i_left, i_right, track_scale, x_eff)."""
    out = evaluate_reference(np.delete(np.atleast_2d(rows), 2, axis=1))  # the model takes g_x, g_y
    return out[:, [0, 1, 1, 2, 3]]


def compare(lib, precision, rows):
    """{worst: {output: max relative error}, codes_ok, rows} of the C on ``rows`` (finite, unit gravity)."""
    out, codes = lib.slip_model(rows)
    ref = reference(rows)
    err = np.abs(out - ref) / np.maximum(np.abs(ref), 1.0)
    names = ("sigma", "i_left", "i_right", "track_scale", "x_eff")
    return {"worst": {k: float(err[:, j].max()) for j, k in enumerate(names)}, "codes_ok": bool(np.all(codes == 0)),
            "rows": len(rows), "tolerance": TOLERANCE[precision], "outputs": OUTPUTS}


def error_rows():
    """[(what, row, expected code)]: one row per error rule of ``asmc_slip_model_evaluate``."""
    good = np.r_[0.0, 0.0, -1.0, 1.0, 0.1, PAPER_MODEL.as_tuple()]
    cases = []
    for j, what in ((0, "gravity x"), (2, "gravity z"), (3, "v"), (4, "omega"), (5, "sigma_0"), (12, "k_0")):
        for bad in (np.nan, np.inf):
            row = good.copy()
            row[j] = bad
            cases.append((f"{what} = {bad}", row, CODES["ASMC_ERR_NONFINITE"]))
    for scale in (1 + 2 * GRAVITY_TOLERANCE, 1 - 2 * GRAVITY_TOLERANCE, 0.0):
        row = good.copy()
        row[:3] *= scale
        cases.append((f"|gravity| = {scale:g}", row, CODES["ASMC_ERR_GRAVITY"]))
    row = good.copy()
    row[4] = 1.5
    row[5 + 3] = row[5 + 6] = 1e308  # a_c, a_cc: x_eff = a_c v + a_cc v |omega| overflows
    cases.append(("an overflowing x_eff (a_c = a_cc = 1e308)", row, CODES["ASMC_ERR_NONFINITE"]))
    return cases
