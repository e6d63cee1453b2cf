"""The wheel drive of the kinematic plant over a batch of runs (the scenarios' ``[actuator]`` table).

Per side and period: the applied wheel command (after saturation and ramp), optionally one period
late (``delay``), drives the wheel speed through the rate-limited lag of `derivations.actuator`,
evaluated exactly at every RK4 node of the period (`derivations.numeric.drive_function`); the plant
integrates Eq. 8 with those node speeds (`verify.sim.plant.integrate_period`'s ``node_wheels``).
The drive works in wheel angular speed (rad/s, its rate limit accel / R_c): the formula is the
same in any unit of speed, and a run without a drive gets its command back bit for bit. The drive
starts at rest (wheels and queued command zero), like the ground speed of the traction limit.

Examples
--------
>>> from verify.sim.scenario import Scenario
>>> s = Scenario("x", 0.1).with_(actuator={"lag": 0.05, "accel": 1.0})
>>> drive = Drive([s], period=0.01, substeps=1)
>>> wheels = drive.period_nodes(np.array([10.0]), np.array([10.0]), np.array([0.3]))
>>> [round(float(wheels(j)[0][0]) * 0.3, 4) for j in range(3)]   # 1 m/s^2 at the wheel: 5, then 10 mm/s
[0.0, 0.005, 0.01]
"""
import numpy as np

from derivations.actuator import drive_parameters, has_dynamics
from derivations.numeric import drive_function

from .sampler import node_offsets


class Drive:
    """The drive state of N runs: the queued command and the wheel speeds (rad/s), shape (2, N) each."""

    def __init__(self, scenarios, period, substeps):
        acts = [s.actuator for s in scenarios]
        lag = np.array([a.lag for a in acts])
        accel = np.array([a.accel for a in acts])
        self.delayed = np.array([a.delay > 0 for a in acts])
        self.dynamic = has_dynamics(lag, accel)
        self.active = bool(self.dynamic.any() or self.delayed.any())
        self.lag, self.accel = drive_parameters(lag, accel)
        self.offsets = node_offsets(period, substeps)
        n = len(acts)
        self.queued = np.zeros((2, n))
        self.speed = np.zeros((2, n))

    def period_nodes(self, w_left, w_right, wheel_radius):
        """Take this period's applied commands (rad/s); return ``j -> (omega_L, omega_R)`` at the RK4 nodes.

        The state moves to the period's end (the last node).
        """
        command = np.stack([w_left, w_right])
        received = np.where(self.delayed, self.queued, command)
        self.queued = command
        f = drive_function()
        accel = self.accel / np.asarray(wheel_radius, dtype=float)
        with np.errstate(all="ignore"):  # every branch of the expression is evaluated
            nodes = [np.where(self.dynamic, f(received, self.speed, accel, self.lag, tau), received)
                     for tau in self.offsets]
        self.speed = nodes[-1]
        return lambda j: (nodes[j][0], nodes[j][1])
