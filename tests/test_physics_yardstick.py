"""The physics yardstick: the phase table it learns, what the controller is told from it, and the committed study."""
import math

import numpy as np
import pytest

from verify.physics import yardstick
from verify.physics.field_loop_study import CASE_BY_NAME, scenarios
from verify.physics.report import GENERATED
from verify.sim.sampler import StepSampler


def test_the_learned_table_keeps_the_latest_lap_and_reaches_the_controller_at_each_phase():
    """A shown slip that differs between two laps: each knot takes the lap that passed it last (whole bins only),
    and the scenario told the table hands the controller, at every tick, the table at that tick's phase."""
    lap, bins = 10.0, 50
    t = np.arange(0.0, 14.0, 0.01)
    first = 0.05 + 0.02 * np.cos(2 * math.pi * t / lap)
    second = t >= lap - 0.5 * lap / bins  # from the bin of the first knot of the second lap on
    shown = np.stack([np.where(second, first + 0.01, first), -first, first], axis=1)
    table = yardstick.learn(t, shown, np.zeros((bins, 3)), lap, gain=1.0, harmonics=bins // 2)
    knot_t = np.arange(bins) * lap / bins
    again = (knot_t + 0.5 * lap / bins <= t[-1] - lap)  # knots whose whole bin the second lap covered
    expected = 0.05 + 0.02 * np.cos(2 * math.pi * knot_t / lap) + np.where(again, 0.01, 0.0)
    assert again.sum() == 20 and not again[20:].any()
    assert np.abs(table[:, 0] - expected).max() < 1e-3  # every harmonic kept: the bin means themselves
    assert np.abs(table[:, 2] - (expected - np.where(again, 0.01, 0.0))).max() < 1e-3
    np.testing.assert_allclose(table[:, 1], -table[:, 2], atol=1e-12)
    half = yardstick.learn(t, shown, table, lap, gain=0.5, harmonics=bins // 2)
    np.testing.assert_allclose(half, table, atol=1e-12)  # at the fixed point the table stays

    s = yardstick.told(scenarios(CASE_BY_NAME["figure_eight10"])[0].with_(duration=12.0), table, lap)
    assert s.estimate.mode == "exact" and s.believed_icr_expansion == yardstick.CHI
    sampler = StepSampler([s])
    believed = sampler.estimate_table(0)
    at_knot = np.isclose((sampler.t / (lap / bins)) % 1, 0, atol=1e-6) | \
        np.isclose((sampler.t / (lap / bins)) % 1, 1, atol=1e-6)
    knot = np.rint(sampler.t / (lap / bins)).astype(int) % bins
    np.testing.assert_allclose(believed[at_knot], table[knot[at_knot]], atol=1e-12)
    mid = np.isclose((sampler.t / (lap / bins)) % 1, 0.5, atol=1e-6)  # half-way: the mean of its two knots
    low = np.floor(sampler.t / (lap / bins)).astype(int) % bins
    np.testing.assert_allclose(believed[mid], (table[low[mid]] + table[(low[mid] + 1) % bins]) / 2, atol=1e-12)


@pytest.mark.slow
def test_committed_yardstick_is_current(tmp_path, update):
    """Reruns the yardstick (every case and gain set, a few minutes): byte-identical to the committed table,
    figure and JSON."""
    pytest.importorskip("mujoco", reason="mujoco is not installed: pip install -e '.[physics]' (make does)")
    assert yardstick.main(["--out", str(tmp_path)]) == 0
    for name in ("yardstick.md", "yardstick.json", "yardstick.png"):
        if update:
            (GENERATED / name).write_bytes((tmp_path / name).read_bytes())
            continue
        assert (tmp_path / name).read_bytes() == (GENERATED / name).read_bytes(), \
            f"verify/physics/generated/{name} is stale: run pytest --update -m slow tests/test_physics_yardstick.py"
