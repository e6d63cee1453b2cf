"""verify/sim/line_arc.py: the line-and-arc path's geometry, and the simulator, tuner sampler and
physics plant taking it through the one trajectory interface."""
import math

import numpy as np
import pytest

from common.errors import UserError
from verify.sim.line_arc import LineArc
from verify.sim.scenario import SCENARIO_DIR, load_scenario
from verify.sim.trajectories import make_trajectory

RACETRACK = {"kind": "line_arc", "start": [1.0, -2.0, 30.0], "speed": 1.5,
             "segments": [{"line": 4.0}, {"arc": 3.0, "angle_deg": 180}, {"line": 4.0}, {"arc": 3.0, "angle_deg": 180}]}


def test_a_racetrack_closes_and_repeats():
    track = make_trajectory(RACETRACK)
    assert track.closed
    length = 8.0 + 6.0 * math.pi
    assert track.path_length == pytest.approx(length, rel=1e-12)
    t = np.array([0.0, 0.7, 3.1])
    one, two = track.reference(t), track.reference(t + length / 1.5)
    np.testing.assert_allclose(two[:, [0, 1, 3, 4]], one[:, [0, 1, 3, 4]], atol=1e-9)
    np.testing.assert_allclose(two[:, 2] - one[:, 2], 2 * math.pi, atol=1e-9)  # heading keeps turning


def test_position_and_heading_are_continuous_and_curvature_is_exact():
    track = make_trajectory(RACETRACK)
    t = np.linspace(0.0, 2 * track.path_period, 20001)
    ref = track.reference(t)
    step = np.hypot(np.diff(ref[:, 0]), np.diff(ref[:, 1]))
    assert np.max(step) <= 1.5 * (t[1] - t[0]) * (1 + 1e-9)   # no jump in position
    assert np.max(np.abs(np.diff(ref[:, 2]))) <= 1.5 / 3.0 * (t[1] - t[0]) * (1 + 1e-9)   # nor in heading
    assert np.all(ref[:, 3] == pytest.approx(1.5))
    kappa = ref[:, 4] / ref[:, 3]
    on_arc = np.isclose(kappa, 1 / 3.0, rtol=0, atol=1e-12)
    on_line = kappa == 0
    assert np.all(on_arc | on_line)                     # exactly 1/R or exactly 0, never between
    assert np.all(ref[:, 4] >= 0)                        # a left-turning track never turns right
    s = (1.5 * t) % track.path_length
    np.testing.assert_array_equal(on_line, (s < 4.0) | ((s >= 4.0 + 3 * math.pi) & (s < 8.0 + 3 * math.pi)))


def test_signed_angles_turn_both_ways_and_an_open_path_ends():
    headland = LineArc(start=(0.0, 0.0, 90.0), segments=[{"line": 5.0}, {"arc": 1.0, "angle_deg": -180},
                                                         {"line": 5.0}])
    assert not headland.closed and headland.period == pytest.approx(10.0 + math.pi)
    end = headland.reference(np.array([headland.period]))[0]
    np.testing.assert_allclose(end[:3], [2.0, 0.0, -math.pi / 2], atol=1e-12)
    omega = headland.reference(np.linspace(0, headland.period, 999))[:, 4]
    assert omega.min() == pytest.approx(-1.0) and omega.max() == 0.0


@pytest.mark.parametrize("segments, message", [
    ([{"line": -1.0}], "trajectory.segments[0].line: must be > 0, got -1.0"),
    ([{"arc": 2.0}], "trajectory.segments[0].angle_deg: an arc needs a turning angle"),
    ([{"line": 1.0, "arc": 2.0, "angle_deg": 90}], "trajectory.segments[0]: give one of line"),
    ([{"line": 1.0}, {"arc": 2.0, "angle_deg": 400}], "trajectory.segments[1].angle_deg: must be <= 360"),
    ([{"lin": 1.0}], "trajectory.segments[0].lin: unknown key (expected one of: angle_deg, arc, line)"),
    ([], "trajectory.segments: expected at least 1 items"),
])
def test_bad_segments_are_one_line_errors(segments, message):
    with pytest.raises(UserError) as err:
        make_trajectory({**RACETRACK, "segments": segments})
    assert str(err.value).startswith(message), str(err.value)


def test_the_example_racetrack_tracks_in_the_simulator_and_the_tuner_sampler():
    from verify.sim.sampler import StepSampler
    from verify.sim.simulate import simulate_batch

    s = load_scenario(SCENARIO_DIR / "line_arc_racetrack.toml").with_(duration=12.0)
    assert s.trajectory.kind == "line_arc" and s.trajectory.closed
    batch = simulate_batch([s])
    e = np.hypot(batch.xd - batch.x, batch.yd - batch.y)[0]
    assert np.all(np.isfinite(e)) and e[-300:].max() < 0.01   # tracked to 10 mm after the first 9 s
    sampler = StepSampler([s])   # the tables the tuner's CasADi loop reads the reference from
    np.testing.assert_array_equal(sampler.reference_table(0), s.trajectory.reference(sampler.t))
    assert np.all(sampler.reference_table(0)[:, 4] >= 0)


def test_the_physics_plant_drives_a_line_arc_path():
    pytest.importorskip("mujoco")
    from verify.physics.closed_loop import run

    s = load_scenario(SCENARIO_DIR / "line_arc_racetrack.toml").with_(duration=2.0, plant="physics")
    result = run(s)
    assert np.all(np.isfinite(result.x))
