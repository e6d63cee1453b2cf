"""The minimum-time intercept (tuning/physical_limit.py) against cases it could get wrong: an
analytic straight-line chase, a reachable-set lower bound, and its own plan replayed through
the simulator's plant."""
import math

import numpy as np
import pytest

from common.errors import UserError
from tuning.physical_limit import minimum_time
from verify.sim.plant import integrate_period
from verify.sim.trajectories import Circle, Trajectory


class Line(Trajectory):
    """X_d = x0 + v t, Y_d = 0: a reference running away along the X axis."""

    x0: float
    speed: float

    def derivatives(self, t):
        t = np.asarray(t, dtype=float)
        z = np.zeros_like(t)
        return self.x0 + self.speed * t, z, self.speed + z, z, z, z


@pytest.mark.parametrize("mode", ["pose", "position"])
def test_straight_line_chase_has_the_analytic_time(mode):
    """Robot at the origin facing +X, reference 1 m ahead at 1 m/s, wheels 2.5 m/s: the best is
    full speed straight on, T = 1 / (2.5 - 1) s, in both modes."""
    r = minimum_time((0.0, 0.0, 0.0), Line(1.0, 1.0), 0.3, 1.0, 2.5, mode=mode, intervals=20,
                     guesses=(0.3, 1.0))
    assert r.time == pytest.approx(1 / 1.5, rel=1e-6)


def test_circle_intercept_respects_the_reachable_set_bound_and_replays():
    """The paper's circle from 0.5 m / 45 deg off: (a) no faster than the speed bound
    |p_d(T) - p_0| <= v_max T (body speed is at most the wheel limit); (b) pose time >= position
    time; (c) the plan's wheel speeds, replayed through verify.sim.plant's RK4, end on the
    reference pose."""
    start = (0.5, 0.5, math.pi / 4)
    ref = Circle()
    # 20 intervals: each bound holds for any discretisation (a coarser plan is still a feasible one)
    position = minimum_time(start, ref, 0.3, 1.0, 2.5, mode="position", intervals=20)
    pose = minimum_time(start, ref, 0.3, 1.0, 2.5, mode="pose", intervals=20)
    grid = np.linspace(0, 2, 200001)
    d = np.hypot(*(ref.reference(grid)[:, :2] - np.array(start[:2])).T)
    bound = grid[np.argmax(d <= 2.5 * grid)]
    assert position.time >= bound - 1e-4
    assert pose.time >= position.time - 1e-6
    for r in (position, pose):
        assert np.max(np.abs(r.wheels)) <= 2.5 + 1e-6
        x = tuple(np.array([v]) for v in start)
        dt = r.t[1] - r.t[0]
        no_slip = (0.0, 0.0, 0.0)
        for ul, ur in r.wheels:
            x = integrate_period(x, np.array([ul / 0.3]), np.array([ur / 0.3]), dt, 4, lambda j: no_slip, 0.3, 1.0)
        end = ref.reference(np.array([0.0, r.time]))[-1]
        assert math.hypot(x[0][0] - end[0], x[1][0] - end[1]) < 1e-6
        if r.mode == "pose":
            assert abs(math.remainder(x[2][0] - end[2], 2 * math.pi)) < 1e-6


@pytest.mark.slow  # long: `make verify` runs it, `make test` keeps a faster sample of the same check
def test_slip_slows_the_intercept_and_no_limit_is_refused():
    start = (0.5, 0.5, math.pi / 4)
    with_slip = minimum_time(start, Circle(), 0.3, 1.0, 2.5, slip=(0.0, 0.2, 0.2), mode="position", intervals=30)
    without = minimum_time(start, Circle(), 0.3, 1.0, 2.5, mode="position", intervals=30)
    assert with_slip.time > without.time
    with pytest.raises(UserError, match="finite limit"):
        minimum_time(start, Circle(), 0.3, 1.0, math.inf)
