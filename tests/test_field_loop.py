"""The look-ahead schedule and the start-up aid rule (`derivations.field_loop`): proofs, values, transitions,
error codes."""
import math
from dataclasses import replace

import numpy as np
import pytest

from common.errors import UserError
from derivations import field_loop as fl

R = 0.3


def test_lookahead_schedule_claims_are_proved():
    assert all(v == 0 for v in fl.check_lookahead().values())


def test_lookahead_gain_keeps_the_controlled_point_ahead():
    c0 = 5.433
    x = np.linspace(-0.5, 0.5, 101)
    c = fl.lookahead_gain_numeric()(c0, x)
    assert np.all(c <= c0) and np.all(c > 0)
    assert np.all(1 / c + x >= 1 / c0 - 1e-15)
    assert np.array_equal(c[x >= 0], np.full(np.sum(x >= 0), c0))
    assert fl.lookahead_gain_numeric()(c0, -0.27) == pytest.approx(1 / (1 / c0 + 0.27))


class Rule:
    """One aid rule driven period by period: step(error m, applied surface speed m/s, binding) -> outputs."""

    def __init__(self, params=fl.DEFAULT_AIDS):
        self.params, self.state, self.t = params, fl.aid_init(), 0.0

    def step(self, error=0.0, surface=1.0, binding=0, ref=(1.0, 0.0), dt=0.01):
        reference = [[self.t, error, 0.0, *ref]]  # the reference `error` to the side of the measured pose
        code, self.state, out = fl.aid_update(self.state, [[self.t, 0.0]], reference, [[surface / R] * 2], R, 2.0,
                                              [binding], dt, self.params)
        self.t += 0.01
        assert code[0] == 0
        return {k: float(v[0]) for k, v in out.items()}


def test_a_standing_start_engages_and_a_rolling_start_does_not():
    assert Rule().step(surface=0.0)["engaged"] == 1
    assert Rule().step(surface=1.0)["engaged"] == 0


def test_release_waits_for_the_aids_to_stop_binding_and_the_error_to_be_small():
    rule = Rule()
    rule.step(surface=0.0)
    for _ in range(500):  # tracking but the ramp still clips: stays engaged
        assert rule.step(error=0.01, binding=1)["engaged"] == 1
    for _ in range(150):  # a large error resets the hold
        assert rule.step(error=0.2)["engaged"] == 1
    held = [rule.step(error=0.01)["engaged"] for _ in range(250)]
    assert held[:199] == [1] * 199 and held[200:] == [0] * 50  # released after t_hold = 2 s
    for error in (0.31, 5.0, 0.0):  # released: never engaged again, whatever the error
        assert rule.step(error=error, binding=1)["engaged"] == 0


def test_ramp_never_limits_below_the_references_own_acceleration():
    rule = Rule()
    rule.step(surface=0.0, ref=(0.0, 0.0))
    out = rule.step(surface=0.0, ref=(0.02, 0.0))  # 2 m/s^2 reference: the ramp allows 2 x that
    assert out["accel_limit"] == pytest.approx(4.0)
    out = rule.step(surface=0.0, ref=(0.02, 0.01))  # + 1 rad/s^2 at b chi / 2 = 1 m
    assert out["accel_limit"] == pytest.approx(2.0)
    assert rule.step(surface=0.0, ref=(0.02, 0.01))["accel_limit"] == 0.5  # steady reference: the floor
    assert out["turn_per_speed"] == 0.05 and out["turn_rate"] == 0.0


def test_bad_inputs_leave_the_state_and_give_codes():
    rule = Rule()
    rule.step(surface=0.0)
    state = rule.state.copy()
    for kwargs, expected in ((dict(dt=0.0), -4), (dict(measured=[[math.nan, 0.0]]), -1),
                             (dict(params=replace(fl.DEFAULT_AIDS, e_track=-1.0)), -4)):
        args = dict(measured=[[0.0, 0.0]], dt=0.01, params=fl.DEFAULT_AIDS) | kwargs
        code, new, out = fl.aid_update(state, args["measured"], [[0, 0, 0, 1.0, 0.0]], [[3.0, 3.0]], R, 2.0, [0],
                                       args["dt"], args["params"])
        assert int(code[0]) == expected and np.array_equal(new, state)
        assert out["engaged"][0] == 1  # the last state's decision
    assert "e_track=-1 must be > 0" in "; ".join(replace(fl.DEFAULT_AIDS, e_track=-1.0).problems())
    with pytest.raises(UserError, match="accel"):
        replace(fl.DEFAULT_AIDS, accel=0.0).check()
