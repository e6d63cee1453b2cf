"""The physics plant's field loop (``estimate.mode = "imu"``): the generated C IMU estimator, the
look-ahead schedule and the aid rule, in the firmware's order (`verify.physics.imu_loop`)."""
import math

import numpy as np
import pytest

pytest.importorskip("mujoco")

from common.errors import UserError
from derivations.field_loop import lookahead_gain_numeric
from derivations.slope_model import plane_gravity_numeric
from verify.physics.closed_loop import run
from verify.physics.model import Robot
from verify.physics.report_runs import shipped_gains
from verify.sim.metrics import off_path_error, steady_peak
from verify.sim.scenario import load_scenario, parse_scenario
from verify.sim.simulate import simulate_batch

SCENARIOS = "verify/physics/scenarios/"


def flat_start(duration):
    """The flat circle from rest, its reference ramping up at 0.5 m/s^2: the aid rule engages, then releases."""
    s = load_scenario(SCENARIOS + "circle5m_flat_imu.toml")
    return s.with_(duration=duration, controller={"gains": shipped_gains()}, physics={"rolling_start": False},
                   trajectory={"start_accel": 0.5})


def test_flat_circle_imu_loop_estimates_releases_and_returns_no_error_codes():
    log = {}
    result = run(flat_start(5.0), log=log)
    for name in ("sigma_est", "i_L_est", "i_R_est"):
        assert np.all(np.isfinite(getattr(result, name)))
    chi = log["track_scale"]
    assert np.all(np.isfinite(chi)) and np.all(np.isfinite(log["x_eff"]))
    assert abs(chi[-1] - chi[0]) > 0.02  # the track scale adapts away from the prior's
    engaged = log["aid_engaged"]
    assert engaged[0] and not engaged[-1]  # a start from rest engages the aids; tracking releases them
    assert not np.any(log["codes"]) and not np.any(log["estimator_codes"])
    c0 = result.scenarios[0].controller.gains.c
    assert np.all(log["c"] > 0) and np.all(log["c"] <= c0)
    # the generated asmc_lookahead_gain in the loop is the derivation's schedule (double: to rounding)
    assert np.allclose(log["c"], lookahead_gain_numeric()(c0, log["x_eff"]), rtol=1e-15, atol=0)


@pytest.mark.parametrize("heading_deg", [0.0, 40.0, 135.0, -100.0])
def test_imu_gravity_on_a_slope_is_the_plane_gravity_at_the_heading(heading_deg):
    s = load_scenario(SCENARIOS + "circle5m_slope10deg_imu.toml")
    robot = Robot(s.vehicle, s.ground, s.physics)
    robot.reset((0.0, 0.0, math.radians(heading_deg)))  # the chassis lies in the plane
    plane = lambda: np.array(plane_gravity_numeric()(math.radians(s.ground.slope_deg),
                                                     math.radians(s.ground.downhill_deg), robot.pose()[2]), dtype=float)
    assert np.max(np.abs(robot.gravity_body() - plane())) < 1e-3
    robot.advance(1.0)  # settled on its tyres, the chassis rolls a little on their compliance: not the plane
    tilt = math.degrees(math.acos(float(np.clip(robot.gravity_body() @ plane(), -1, 1))))
    assert 0.1 < tilt < 3.0


def test_imu_mode_refuses_fixed_aids_and_the_kinematic_simulator():
    s = flat_start(0.1)
    with pytest.raises(UserError, match="aid rule"):
        run(s.with_(controller={"accel_limit": 0.5}))
    with pytest.raises(UserError, match='estimate.mode = "imu" runs on the physics plant only'):
        simulate_batch([s.with_(plant="kinematic")])


def test_model_prior_is_the_scenarios_slip_model_and_needs_one():
    """estimate.prior = "model": the C estimator starts from [slip.model] (its chi the model's 1/k_0)."""
    s = flat_start(1.0)  # within start_hold: the estimate is the prior's
    model = {"k_0": 0.8, "a_g": 0.1}
    log = {}
    run(s.with_(estimate={"prior": "model"}, slip={"model": model}), log=log)
    assert log["track_scale"][0] == pytest.approx(1 / 0.8, rel=1e-9)
    calibrated = {}
    run(s, log=calibrated)
    assert abs(calibrated["track_scale"][0] - 1 / 0.8) > 0.3  # the calibrated prior is another robot's
    with pytest.raises(UserError, match=r'estimate.prior = "model" needs a \[slip.model\] table'):
        run(s.with_(estimate={"prior": "model"}), log={})



def small_robot(estimate):
    """A robot of other sizes than the calibrated prior's (the slope walk-through's), on a sloped racetrack."""
    return parse_scenario({
        "name": "small_robot", "duration": 30.0, "plant": "physics",
        "trajectory": {"kind": "line_arc", "start": [0.0, 0.0, 0.0], "speed": 1.5,
                       "segments": [{"line": 4.0}, {"arc": 3.0, "angle_deg": 180.0}, {"line": 4.0},
                                    {"arc": 3.0, "angle_deg": 180.0}]},
        "initial_pose": {"x": 0.0, "y": -0.2, "theta_deg": 0.0},
        "controller": {"variant": "exact", "rate_hz": 20.0, "recovery": {"mode": "blend"}},
        "vehicle": {"wheel_radius": 0.15, "track_width": 0.55, "mass": 60.0, "com_height": 0.3, "wheelbase": 0.45},
        "ground": {"slope_deg": 12.0, "downhill_deg": -90.0}, "simulation": {"noise_std": 0.002},
        "estimate": estimate})


def test_calibrated_prior_is_refused_on_a_robot_of_other_sizes():
    with pytest.raises(UserError, match='prior = "calibrated" is the prior fitted on the default vehicle'):
        run(small_robot({"mode": "imu", "prior": "calibrated"}))


@pytest.mark.slow
def test_field_loop_with_the_naive_prior_is_no_worse_than_uncompensated_on_another_robot():
    """The aids are start-up aids only: engaged again on a large error, they kept themselves engaged
    and took this robot off its path by metres."""
    log = {}
    results = (run(small_robot({"mode": "imu", "prior": "naive"}), log=log), run(small_robot({"mode": "none"})))
    peaks = [float(steady_peak(r.t, off_path_error(r))[0]) for r in results]
    assert not np.any(log["aid_engaged"])  # a rolling start: never engaged
    assert peaks[0] < peaks[1] < 1.0
