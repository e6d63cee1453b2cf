"""Checks that the MuJoCo robot behaves like a robot before any controller is trusted on it.

Open-loop runs (wheel speeds held, no controller): the robot starts at rest, settles for
`SETTLE` s with the wheels held still, is driven for `DRIVE` s and averaged over the last
`AVERAGE` s. Each check runs at two MuJoCo timesteps (1 ms and 0.5 ms), so a result that
depends on the step size shows.

* **straight, flat**: both sides at v/R; longitudinal slip i = 1 - v_forward/v and sigma
  (expected: both about 0, nothing resists rolling);
* **turn**: wheel speeds (v -+ omega b/2)/R for v = 1 m/s, omega = 0.2 rad/s (a 5 m circle by the
  geometric track b); effective track b_eff = R (w_R - w_L) / yaw rate from the wheels' actual
  speeds. Expected: about b (1 + L^2/b^2) = 2 m for the square skid-steer robot (with an
  isotropic friction force along each contact's slip, zero net moment needs the contact slip
  to point at the turn centre; Mandow et al., IROS 2007 measure this ICR expansion), b for the
  differential robot (measured 0.975 b: its centre of mass sits behind the axle, so the side
  force at the axle makes a yaw moment the tyres balance with a small fore-aft creep of
  opposite sign on the two sides);
* **creep**: straight along the contour line of a 10 deg slope at 0.5, 1 and 1.5 m/s;
  sigma = -v_left / v_forward (expected: a creep speed set by the side load, so sigma falls
  as 1/v: about 0.057 / 0.029 / 0.019 with the default tyre compliance);
* **slow start**: flat ground, both wheels ramped from rest at `SLOW_RAMP` m/s^2 (no settling
  first); the body's forward speed over the wheels' surface speed after 1 s (expected: about 1,
  a little below; nothing but the tyres pushes the robot). Measured 0.98 at both timesteps (and at
  0.25 and 2 ms): the soft tyre's longitudinal slip under the ramp's traction force. The model's
  earlier drive (a stiff P servo under MuJoCo's implicit integrator) gave 2.8 and 1.9 here, a body
  outrunning its wheels (see `verify.physics.model`, *Integrator*).
"""
from dataclasses import dataclass

import numpy as np

from verify.sim.plant import DEFAULT_VEHICLE
from verify.sim.scenario import Ground, PhysicsSettings

from .model import Robot

SETTLE, DRIVE, AVERAGE = 1.0, 8.0, 2.0
TIMESTEPS = (0.001, 0.0005)
CREEP_SPEEDS = (0.5, 1.0, 1.5)
CREEP_SLOPE = 10.0
SLOW_RAMP = 0.2
"""m/s^2: wheel-surface acceleration of the slow-start check."""
TURN = (1.0, 0.2)
"""(v m/s, omega rad/s) of the turn check."""


@dataclass(frozen=True)
class OpenLoop:
    """Mean chassis motion of an open-loop run."""

    forward: float
    left: float
    yaw_rate: float
    wheel_left: float
    wheel_right: float


def open_loop(w_left, w_right, vehicle=DEFAULT_VEHICLE, ground=None, physics=None):
    """Hold (w_left, w_right) rad/s from rest at the origin heading +X; the mean motion at the end.

    ``ground`` and ``physics`` default to flat ground and the default physics settings.

    Examples
    --------
    >>> r = open_loop(1 / 0.3, 1 / 0.3)
    >>> abs(r.forward - 1.0) < 0.01
    True
    """
    robot = Robot(vehicle, ground or Ground(), physics or PhysicsSettings())
    robot.reset((0.0, 0.0, 0.0))
    robot.advance(SETTLE)
    robot.command(w_left, w_right)
    robot.advance(DRIVE - AVERAGE)
    n = int(round(AVERAGE / 0.02))
    samples = []
    for _ in range(n):
        robot.advance(0.02)
        b = robot.velocity()
        samples.append((b.forward, b.left, b.yaw_rate, *robot.wheel_speeds()))
    return OpenLoop(*(float(v) for v in np.mean(samples, axis=0)))


def straight(speed=1.0, slope_deg=0.0, timestep=0.001, vehicle=DEFAULT_VEHICLE, friction=0.8):
    """(i, sigma) driving straight at ``speed`` along the contour line of a ``slope_deg`` slope."""
    w = speed / vehicle.wheel_radius
    r = open_loop(w, w, vehicle, Ground(slope_deg, -90.0, friction), PhysicsSettings(timestep=timestep))
    return 1.0 - r.forward / speed, -r.left / r.forward


def effective_track(timestep=0.001, vehicle=DEFAULT_VEHICLE):
    """(b_eff from the actual wheel speeds, b_eff from the commanded ones) in a turn on flat ground."""
    v, w = TURN
    R, b = vehicle.wheel_radius, vehicle.track_width
    wl, wr = (v - w * b / 2) / R, (v + w * b / 2) / R
    r = open_loop(wl, wr, vehicle, Ground(), PhysicsSettings(timestep=timestep))
    return R * (r.wheel_right - r.wheel_left) / r.yaw_rate, R * (wr - wl) / r.yaw_rate


def slow_start(timestep=0.001, vehicle=DEFAULT_VEHICLE, tyre_compliance=None, accel=SLOW_RAMP, seconds=1.0):
    """(body forward speed, wheel surface speed) in m/s after ``seconds`` of a wheel ramp from rest
    at ``accel`` (m/s^2 of surface speed), flat ground, friction 0.8, open loop, no settling.

    Examples
    --------
    >>> body, wheel = slow_start(accel=5.0)
    >>> abs(wheel - 1.0) < 0.01 and 0.9 < body < 1.05
    True
    """
    physics = PhysicsSettings(timestep=timestep) if tyre_compliance is None else \
        PhysicsSettings(timestep=timestep, tyre_compliance=tyre_compliance)
    robot = Robot(vehicle, Ground(), physics)
    robot.reset((0.0, 0.0, 0.0))
    R, period = vehicle.wheel_radius, 0.01
    for k in range(1, int(round(seconds / period)) + 1):
        v = min(accel * k * period, 1.0)
        robot.command(v / R, v / R)
        robot.advance(period)
    return robot.velocity().forward, R * robot.wheel_speeds()[0]


def model_checks(progress=None):
    """Every check at every timestep: list of (check, expected, {timestep: measured text})."""
    rows = []

    def each(fn):
        out = {}
        for dt in TIMESTEPS:
            out[dt] = fn(dt)
            if progress:
                progress(f"{len(rows) + 1} at {dt * 1e3:g} ms")
        return out

    flat = each(lambda dt: straight(1.0, 0.0, dt))
    rows.append(("straight, flat, 1 m/s: longitudinal slip i", "about 0",
                 {dt: f"{v[0]:.4f}" for dt, v in flat.items()}))
    rows.append(("straight, flat, 1 m/s: sigma", "0", {dt: f"{v[1]:.1e}" for dt, v in flat.items()}))
    for drive, expect in (("skid_steer", "about 2 (b (1 + L^2/b^2))"),
                          ("differential", "about 1 (b; a little less: see the docstring)")):
        veh = DEFAULT_VEHICLE.replaced(drive=drive)
        tr = each(lambda dt, veh=veh: effective_track(dt, veh))
        rows.append((f"turn 1 m/s, 0.2 rad/s, {drive}: effective track (m), actual wheel speeds", expect,
                     {dt: f"{v[0]:.3f}" for dt, v in tr.items()}))
        rows.append((f"turn, {drive}: effective track (m), commanded wheel speeds",
                     "the same (PI drive: no steady speed error)",
                     {dt: f"{v[1]:.3f}" for dt, v in tr.items()}))
    expected = {0.5: "about 0.057", 1.0: "about 0.028", 1.5: "about 0.019"}
    for v in CREEP_SPEEDS:
        cr = each(lambda dt, v=v: straight(v, CREEP_SLOPE, dt))
        rows.append((f"creep on {CREEP_SLOPE:g} deg, {v:g} m/s: sigma", expected[v],
                     {dt: f"{s[1]:.4f}" for dt, s in cr.items()}))
        rows.append((f"creep on {CREEP_SLOPE:g} deg, {v:g} m/s: longitudinal slip i", "about 0",
                     {dt: f"{s[0]:.4f}" for dt, s in cr.items()}))
    slow = each(lambda dt: slow_start(dt))
    rows.append((f"slow start, flat, wheels ramped at {SLOW_RAMP:g} m/s^2 from rest: body / wheel surface speed "
                 "after 1 s", "about 1 (at most 1)", {dt: f"{b / w:.2f}" for dt, (b, w) in slow.items()}))
    return rows


def checks_table(rows):
    """Markdown table of `model_checks` rows."""
    head = "| check | expected | " + " | ".join(f"{dt * 1e3:g} ms step" for dt in TIMESTEPS) + " |"
    lines = [head, "|" + "---|" * (2 + len(TIMESTEPS))]
    for name, expect, values in rows:
        lines.append(f"| {name} | {expect} | " + " | ".join(values[dt] for dt in TIMESTEPS) + " |")
    return "\n".join(lines)
