"""``asmc_ramp_turn_first`` (the field loop's start-up ramp) against its derivation: where ``asmc_ramp`` does not bind,
the command unchanged; where it binds, each wheel's change within the budget, the turn's change first; the same
codes and errors as ``asmc_ramp``."""
import numpy as np
import pytest

from derivations.numeric import command_limit_function

R, ACCEL, DT = 0.3, 0.5, 0.01


def draw_rows(n, seed=0):
    """Rows of `codegen.binding.RAMP_WIDTH`: command, scale, previous, accel, radius, dt; some bad."""
    rng = np.random.default_rng(seed)
    prev = rng.uniform(-8, 8, (n, 2))
    step = np.where(rng.random((n, 1)) < 0.3, rng.normal(0, 0.005, (n, 2)), rng.normal(0, 3, (n, 2)))
    rows = np.column_stack([prev + step, np.ones(n), prev, np.full(n, ACCEL), np.full(n, R), np.full(n, DT)])
    bad = np.flatnonzero(rng.random(n) < 0.05)
    rows[bad, rng.choice([0, 1, 5, 6, 7], len(bad))] = rng.choice([np.nan, np.inf, 0.0, -1.0], len(bad))
    return rows


@pytest.mark.parametrize("precision", ["double", "single"])
def test_turn_first_ramp_agrees_with_its_derivation_and_keeps_the_budget(binding_library, precision):
    lib = binding_library(precision)
    rows = draw_rows(3000, seed=1)
    if precision == "single":
        rows = rows.astype(np.float32).astype(np.float64)
    out, codes = lib.ramp(rows, turn_first=True)
    plain_out, plain_codes = lib.ramp(rows)
    assert np.array_equal(codes, plain_codes) and {0, 2, -1, -4} <= set(codes.tolist())  # the same limit, codes
    ok, ramped = codes >= 0, codes == 2
    assert np.array_equal(out[ok & ~ramped, :2], rows[ok & ~ramped, :2])  # unchanged where it does not bind
    want = np.column_stack(command_limit_function("ramp_turn_first")(*rows[ok][:, [0, 1, 3, 4, 6, 5, 7]].T)[:2])
    tol = 1e-12 if precision == "double" else 1e-5
    assert np.max(np.abs(out[ok, :2] - want) / np.maximum(1.0, np.abs(want))) <= tol
    change = out[ramped, :2] - rows[ramped, 3:5]
    budget = ACCEL * DT / R
    slack = 1e-12 if precision == "double" else 2e-6  # float: wheel speeds up to 8 rad/s rounded (rad/s)
    assert np.all(np.abs(change) <= budget + slack)
    asked = rows[ramped, :2] - rows[ramped, 3:5]
    turn, turn_asked = (change[:, 1] - change[:, 0]) / 2, (asked[:, 1] - asked[:, 0]) / 2
    # the turn's change is what was asked, or the whole budget in its direction
    assert np.allclose(turn, np.sign(turn_asked) * np.minimum(np.abs(turn_asked), budget), rtol=0, atol=slack)
    # where the plain ramp keeps less of the asked turn, the turn-first ramp keeps more of it
    plain_turn = (plain_out[ramped, 1] - rows[ramped, 4] - plain_out[ramped, 0] + rows[ramped, 3]) / 2
    assert np.all(np.abs(turn) >= np.abs(plain_turn) - slack)
    assert np.any(np.abs(turn) > np.abs(plain_turn) + 0.1 * budget)
