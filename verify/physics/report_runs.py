"""The physics report's run helpers: the case files, the numbers kept of one run (`summary`) and the open-loop
start (`open_loop_start`). What the report runs is data: ``verify/physics/report.toml`` (`PLAN`), a
``kind = "plan"`` campaign spec run by `verify.campaign.plan`.

Examples
--------
>>> base_scenario("contour_10deg").name
'contour_10deg_uncompensated'
"""
from pathlib import Path

import numpy as np

from codegen.gains_header import load_tuned_gains
from verify.sim.metrics import off_path_error, steady_mask
from verify.sim.scenario import load_scenario

HERE = Path(__file__).resolve().parent
SCENARIOS = HERE / "scenarios"
GENERATED = HERE / "generated"
PLAN = HERE / "report.toml"
"""The report's runs: cases x gains x variants (`verify.campaign.plan.load_plan`)."""
SLIDING = 0.95
"""A tyre whose tangential force is at least this fraction of its friction limit counts as sliding."""
SLIP_WINDOW = 0.5
"""m of a wheel's surface travel over which `wheel_slip` compares the body's travel with it."""


def shipped_gains():
    """The gains the committed C was generated with (`codegen.gains_header.load_tuned_gains`)."""
    return load_tuned_gains()[0]


def base_scenario(case, gains=None, variant="uncompensated"):
    """The case's scenario file (``{case}_{variant}.toml``) with the shipped (or the given) gains."""
    s = load_scenario(SCENARIOS / f"{case}_{variant}.toml")
    return s.with_(controller={"gains": gains or shipped_gains()})


def off_path(result, j=0):
    """Signed offset of run ``j`` normal to the reference heading (m; + is left of the path)."""
    return off_path_error(result)[j]


def steady(result):
    """Mask of the steady state (`verify.sim.metrics.steady_mask`: the last third of the run)."""
    return steady_mask(result.t)


def wheel_slip(surface, forward, period, window=SLIP_WINDOW):
    """Fastest-wheel longitudinal slip, distance-based: the largest share of a wheel's own surface travel
    that the body did not cover, 1 - (body travel) / (wheel travel), over any stretch of ``window`` m of
    that wheel's travel, over the run and every wheel (0 if no wheel rolls ``window`` m).

    Why distances: the pointwise ratio (surface - forward) / surface (SAE J670's, Pacejka's
    (omega R - v) / max(|omega R|, |v|)) needs a low-speed floor, and on this plant it is at its largest
    right at that floor. Its tyre creeps at a speed proportional to the traction force (the soft contact,
    `verify.physics.model`, *Tyre compliance*), so at a constant acceleration the ratio falls as 1/v: a
    start that creeps 0.03 m/s behind its wheels reads 30 % at 0.1 m/s and 3 % at 1 m/s, and the peak
    is the floor's, not the run's. Over a stretch of travel the ratio is the share of the wheel's
    travel lost (the way a rover's slip is read from odometry against a position fix), defined from
    rest. ``window`` is shorter than the starts measured (a speed plan at its default eta 0.7 on 15 deg,
    friction 0.4 reaches 1 m/s after 0.72 m) so a start's slip is not averaged with the cruise.

    Parameters
    ----------
    surface : (N, W) array
        Each wheel's surface speed R |omega| at each period (m/s).
    forward : (N,) array
        The body's forward speed magnitude at each period (m/s).
    period : float
        The sample period (s).
    window : float
        m of a wheel's travel per stretch.

    Examples
    --------
    A start at 0.77 m/s^2 to 1 m/s that creeps 0.03 m/s behind its wheel (30 % pointwise at 0.1 m/s):

    >>> t = np.arange(0.0, 3.0, 0.01)
    >>> wheel = np.minimum(0.77 * t, 1.0)
    >>> round(wheel_slip(wheel[:, None], np.maximum(wheel - 0.03, 0.0), 0.01), 3)
    0.062
    >>> round(wheel_slip(np.full((300, 1), 1.0), np.full(300, 0.9), 0.01), 3)  # a steady 10 %
    0.1
    """
    return float(max((np.max(lost) for lost in travel_shares(surface, forward, period, window)), default=0.0))


def travel_shares(surface, ground, period, window=SLIP_WINDOW):
    """Per wheel, 1 - (ground travel) / (wheel travel) over each stretch of ``window`` m of that wheel's
    travel (`wheel_slip`'s windows): > 0 where the wheel outran the ground under it (spin), < 0 where the
    ground outran the wheel (skid). ``ground`` is (N,) for one speed under every wheel or (N, W) per wheel;
    a wheel that never rolls ``window`` m gives no array.

    Examples
    --------
    >>> [round(float(x.max()), 3) for x in travel_shares(np.ones((100, 2)), np.c_[np.full(100, 0.9), np.full(100, 1.1)],
    ...                                                    0.01)]
    [0.1, -0.1]
    """
    surface = np.asarray(surface, dtype=float)
    ground = np.broadcast_to(np.asarray(ground, dtype=float).reshape(len(surface), -1), surface.shape)
    out = []
    for speed, under in zip(surface.T, ground.T):
        travel = np.concatenate([[0.0], np.cumsum(speed) * period])
        ground_travel = np.concatenate([[0.0], np.cumsum(under) * period])
        end = np.nonzero(travel >= window)[0]
        if end.size:
            start = np.searchsorted(travel, travel[end] - window, side="right") - 1
            out.append(1.0 - (ground_travel[end] - ground_travel[start]) / (travel[end] - travel[start]))
    return out


def summary(result, log=None):
    """Numbers of one run: steady peak off-path and RMS position error (m), whole-run figures."""
    e = off_path(result)
    pos = np.hypot(result.x[0] - result.xd[0], result.y[0] - result.yd[0])
    m = steady(result)
    out = {"ss_offpath_peak": float(np.max(np.abs(e[m]))), "ss_pos_rms": float(np.sqrt(np.mean(pos[m] ** 2))),
           "max_offpath": float(np.max(np.abs(e))), "max_cmd_v": float(np.max(np.abs(result.v[0]))),
           "max_yaw_dev_deg": float(np.degrees(np.max(np.abs(result.theta[0] - result.thetad[0])))),
           "singular_steps": int(np.sum(result.singular[0])), "saturated_steps": int(np.sum(result.saturated[0])),
           "recovering_steps": int(np.sum(result.recovering[0])) if result.recovering is not None else 0,
           "ramped_steps": int(np.sum(result.ramped[0])) if result.ramped is not None else 0}
    if log is not None:
        R = result.wheel_radius[0]
        out["max_wheel_slip"] = wheel_slip(R * np.abs(log["wheel_actual"]), np.abs(log["body"][:, 0]),
                                           result.t[1] - result.t[0])
        # Per side: the ground speed under it, v -+ omega b_eff / 2 with the track the controller
        # believes (b chi_est), against the wheel's surface speed: spin without the turning share,
        # over stretches of travel as `wheel_slip` (a pointwise ratio peaks at its low-speed floor).
        s = result.scenarios[0]
        half = s.vehicle.track_width * s.estimate.icr_expansion / 2
        side = np.stack([log["body"][:, 0] - log["body"][:, 2] * half, log["body"][:, 0] + log["body"][:, 2] * half], 1)
        shares = travel_shares(R * np.abs(log["wheel_actual"]), side * np.sign(log["wheel_actual"]),
                               result.t[1] - result.t[0])
        out["max_side_spin"] = float(max((np.max(x) for x in shares), default=0.0))
        out["max_side_skid"] = float(max((np.max(-x) for x in shares), default=0.0))
        out["max_slide_speed"] = float(np.max(np.abs(log["body"][:, 1])))
        out["sliding_fraction"] = float(np.mean(log["friction_usage"] >= SLIDING))
    return out


SLOW_START_FOLLOWS = (0.95, 1.0)
"""Body over wheel-surface speed of the slow-start check that counts as the body following its wheels."""
OPEN_LOOP_RAMPS = (0.25, 0.5)
"""m/s^2: straight wheel ramps from rest on the standing start's ground, run open loop."""


def open_loop_start(accel, duration=6.0):
    """Peak sideways slide (m/s) and fastest-wheel slip (`wheel_slip`) of a straight wheel-speed ramp from rest
    at ``accel`` (m/s^2 of surface speed, to 1 m/s) on the standing start's ground, no controller."""
    from .model import Robot

    s = load_scenario(SCENARIOS / "standing_start_15deg_mu04_uncompensated.toml")
    robot = Robot(s.vehicle, s.ground, s.physics)
    robot.reset(s.initial_pose)
    R, period = s.vehicle.wheel_radius, 1.0 / s.controller.rate_hz
    slide, surface, forward = 0.0, [], []
    for k in range(int(round(duration / period))):
        v = min(1.0, accel * k * period)
        robot.command(v / R, v / R)
        robot.advance(period)
        body = robot.velocity()
        slide = max(slide, abs(body.left))
        surface.append([R * abs(w) for w in robot.wheel_speeds()])
        forward.append(abs(body.forward))
    return slide, wheel_slip(np.array(surface), np.array(forward), period)
