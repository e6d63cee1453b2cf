"""The firmware's field-loop pieces around the law, for ``estimate.mode = "imu"`` on the physics plant.

`FieldLoop` holds what a firmware keeps between periods besides the law: the generated C IMU slope
estimator (``asmc_estimator_init_imu``, ``asmc_estimator_set_reference``, ``asmc_estimator_update_imu``
through `codegen.binding.OnlineSlopeEstimator`) and the start-up aid rule's state
(``asmc_aid_rule_update`` through `codegen.binding.Library.aid`, parameters ``ASMC_DEFAULT_AID_RULE``);
the look-ahead schedule is the generated ``asmc_lookahead_gain`` (`codegen.binding.Library.lookahead`).
`verify.physics.closed_loop.run` calls it each period in the firmware's order (`derivations.period_loop`):

1. the IMU's gravity direction in body axes (`FieldLoop.gravity`: the chassis orientation, plus a seeded
   random tilt of ``physics.imu_noise_deg``);
2. `FieldLoop.estimate`: set the reference (v_d, omega_d), update the estimator with the measured pose,
   the gravity and the wheels applied over the last period -> sigma, i_L, i_R, chi, x_eff;
3. `FieldLoop.filtered_pose`: the pose the law and the aid rule get (``asmc_pose_filter_update``,
   `derivations.pose_filter`; the measured pose at the default gains 1);
4. `FieldLoop.lookahead`: the surface gain c_k = 1 / max(1/c0 - x_eff, 1/c0)
   (`derivations.field_loop.lookahead_gain`, generated as ``asmc_lookahead_gain``);
5. `FieldLoop.aids`: the aid rule -> (turn_rate, turn_per_speed) and the ramp's accel limit while engaged,
   (None, None) once released;

then the law with sigma and c_k, the turn limit, ``asmc_wheel_speeds`` with track_width * chi and
i_L, i_R, the ramp.
"""
import math

import numpy as np

from codegen.binding import OnlineSlopeEstimator
from common.errors import UserError
from derivations.field_loop import aid_init
from derivations.gains import GAIN_NAMES
from derivations.pose_filter import pose_filter_init
from verify.sim.slope_estimator_settings import pose_filter_params, slope_estimator_params

IMU_STREAM = 1
"""The IMU noise is drawn from ``default_rng([simulation.seed, IMU_STREAM])``: apart from the pose noise."""
C_INDEX = GAIN_NAMES.index("c")
"""Position of the surface gain c in `derivations.gains.Gains.as_tuple`."""


def tilt(gravity, std_rad, rng):
    """``gravity`` turned by a small random rotation (each axis N(0, std_rad)), renormalised.

    Examples
    --------
    >>> g = tilt(np.array([0.0, 0.0, -1.0]), 0.01, np.random.default_rng(0))
    >>> round(float(np.linalg.norm(g)), 12), bool(abs(g[2] + 1) < 1e-3)
    (1.0, True)
    """
    if std_rad <= 0:
        return gravity
    turned = gravity + np.cross(rng.normal(0.0, std_rad, 3), gravity)  # first order in the small angles
    return turned / np.linalg.norm(turned)


class FieldLoop:
    """Estimator, look-ahead and aid-rule state of one run (see the module doc for the order).

    Parameters
    ----------
    lib : codegen.binding.Library
    scenario : verify.sim.scenario.Scenario
        With ``estimate.mode = "imu"``; fixed aids (finite ``controller.turn_limit`` or
        ``accel_limit``) are refused: the aid rule decides them.
    """

    def __init__(self, lib, scenario):
        c = scenario.controller
        if math.isfinite(c.turn_limit) or math.isfinite(c.accel_limit):
            raise UserError(f'{scenario.name}: controller.turn_limit / accel_limit: estimate.mode = "imu" '
                            "engages the aids by the aid rule; leave them unset")
        veh = scenario.vehicle
        self.lib, self.radius, self.track = lib, veh.wheel_radius, veh.track_width
        self.estimator = OnlineSlopeEstimator(lib, slope_estimator_params(scenario),
                                              (veh.wheel_radius, veh.track_width))
        self.aid_params = tuple(lib.default_params("aid").tolist())
        self.aid_state = tuple(aid_init()[0].tolist())
        self.filter_gains = pose_filter_params(scenario).as_tuple()
        self.filter_state = tuple(pose_filter_init()[0].tolist())
        self.c_calls = lib.row_calls()
        self.rng = np.random.default_rng([scenario.simulation.seed, IMU_STREAM])
        self.imu_std = math.radians(scenario.physics.imu_noise_deg)
        self.track_scale = self.x_eff = None

    def gravity(self, robot):
        """The IMU's unit gravity in body axes (with its noise)."""
        return tilt(robot.gravity_body(), self.imu_std, self.rng)

    def estimate(self, measured, gravity, applied, reference, dt):
        """(code, (sigma, i_L, i_R)) of this period; keeps track_scale and x_eff for the steps after."""
        code, (sigma, il, ir, self.track_scale, self.x_eff) = self.estimator.update(
            measured, gravity, applied, (reference[3], reference[4]), dt)
        return code, (sigma, il, ir)

    def effective_track(self):
        """track_width * chi (m): what ``asmc_wheel_speeds`` and the aid rule get."""
        return self.track * self.track_scale

    def filtered_pose(self, measured, applied, slip, dt):
        """The pose the law and the aid rule get this period (the estimator keeps the measured one)."""
        row = (*self.filter_state, *measured, *applied, *slip, self.radius, self.effective_track(), dt,
               *self.filter_gains)
        out, code = self.c_calls.pose_filter(row)
        if code < 0:
            raise RuntimeError(f"asmc_pose_filter_update returned {code} on {row}")
        self.filter_state = tuple(out[3:])
        return tuple(out[:3])

    def lookahead(self, gains):
        """The gains tuple with c replaced by this period's c_k."""
        row = (gains[C_INDEX], self.x_eff)
        (c,), code = self.c_calls.lookahead(row)
        if code < 0:
            raise RuntimeError(f"asmc_lookahead_gain returned {code} on (c0, x_eff) = {row}")
        out = list(gains)
        out[C_INDEX] = c
        return tuple(out)

    def aids(self, measured, reference, applied, binding, dt):
        """((turn_rate, turn_per_speed), accel_limit) while the aid rule is engaged, else (None, None)."""
        row = (*self.aid_state, measured[0], measured[1], reference[0], reference[1], reference[3], reference[4],
               *applied, self.radius, self.effective_track(), float(binding), dt, *self.aid_params)
        out, code = self.c_calls.aid(row)
        if code < 0:
            raise RuntimeError(f"asmc_aid_rule_update returned {code} on {row}")
        engaged, turn_rate, per_speed, accel = out[1:5]  # out[0]: the code
        self.aid_state = tuple(out[5:])
        if engaged < 0.5:
            return None, None
        return (turn_rate, per_speed), accel
