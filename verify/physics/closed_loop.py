"""The generated C controller closing the loop around the MuJoCo plant.

`run(scenario)` runs one scenario with ``plant = "physics"`` (any plant field is accepted:
the physics is what runs) and returns a `verify.sim.simulate.BatchResult` with the same
signals as the kinematic simulator, so `verify.sim.metrics` applies unchanged. Each
controller period T = 1 / rate:

1. the pose (chassis origin, heading unwrapped) is measured at the period start, plus the
   scenario's Gaussian noise; ticks, reference, noise and the believed slip come from the
   simulator's per-step sampler (`verify.sim.sampler.StepSampler`);
2. the reference at t_k from the scenario's trajectory; the controller's slip estimate (below);
3. with ``estimate.mode = "online"``, ``asmc_estimator_update`` of the **generated C**
   (`codegen.binding.OnlineEstimator`, parameters ``[estimate.online]``): the pose measured
   now and the wheel angular speeds applied over the period that just ended; its sigma goes to the
   law, its i_L, i_R to the wheel helper;
4. ``asmc_control`` (``controller.recovery.mode = "stop"``) or ``asmc_control_recover``
   (``"blend"``, the recovery of `derivations.recovery` as the kinematic simulator runs it: return
   code ``ASMC_RECOVERING`` is a valid command, counted as recovering) of the **generated C** (double
   build, loaded through `codegen.binding`, the ctypes binding), with the scenario's gains;
5. with a finite ``controller.turn_limit``, ``asmc_turn_limit`` bounds the turn correction
   omega - omega_d by the speed of the command applied over the last period (counted in the log's
   ``turn_limited``);
6. ``asmc_wheel_speeds`` with the scenario's vehicle (track width times ``estimate.icr_expansion``, the
   believed ICR expansion, as in the simulator); an error code gives a zero command (counted as
   singular), ``scale < 1`` counts as saturated;
7. with a finite ``controller.accel_limit``, ``asmc_ramp`` limits the change from the command
   applied over the last period (counted as ramped), also on a zero command, as the simulator's
   ramp (`verify.sim.plant.ramp`) does;
8. the wheel speeds are held (ZOH) for the period while MuJoCo steps at its own timestep.

The firmware's call order (`derivations.period_loop`): slip estimate -> law or recovery -> turn limit ->
wheel speeds -> ramp.

With ``estimate.mode = "imu"`` the loop is the firmware's field loop (`verify.physics.imu_loop`): the
IMU's body-frame gravity, ``asmc_estimator_set_reference`` / ``asmc_estimator_update_imu`` of the
generated C (prior ``estimate.prior``) giving sigma, i_L, i_R and the track scale chi, the look-ahead
gain c_k from the estimate's x_eff (``asmc_lookahead_gain``), the aid rule (``asmc_aid_rule_update``)
engaging the turn limit and the ramp or releasing them; the wheel helper gets track_width * chi.

The robot starts at the scenario's pose, at rest or (``physics.rolling_start``, the default)
moving at the reference's initial speed and turn rate.

The C code implements the ``exact`` law with the ``tanh`` reaching law; ``variant = "kanayama"``
runs the baseline of `verify.sim.kanayama` (Python: it is not firmware) through the same C wheel
helper, so a miss can be told apart from the law; other controllers are refused. The slip
estimate: ``estimate.mode`` none / exact / scaled / biased builds it from the scenario's [slip]
profiles (e.g. a constant identified by ``tuning/identify.py``), exactly as the kinematic
simulator builds it from the true slip. ``oracle`` gives the sigma measured on
the plant over the previous period (see `measured_slip`), low-pass filtered over `ORACLE_TAU`,
and i_L, i_R from the profiles as before: on a skid-steer robot the longitudinal slip is not a
property of the ground but of the wheel commands (soft tyres absorb any speed mismatch), so a
measured i fed back is neutrally stable -- on the 10 deg circle it drifted to i_L = +0.44,
i_R = -0.49 and the robot left the path. The recorded ``sigma`` is the measured one, whatever
the controller was told; ``sigma_est``, ``i_L_est``, ``i_R_est`` what it was told
(the online estimate where it runs), ``i_L``, ``i_R`` measured. ``blend`` is 1 where the
sliding-mode law alone gave the command and 0 where the C returned ``ASMC_RECOVERING`` (the C
does not return the blend weight); ``BatchResult.recovering`` and ``ramped`` count the steps.
"""
import math
from pathlib import Path

import numpy as np

from codegen import binding
from codegen.binding import CODES, LAW_WIDTH, RECOVER_WIDTH, OnlineEstimator
from common.errors import UserError
from verify.sim.kanayama import control as kanayama_control
from verify.sim.sampler import StepSampler
from verify.sim.simulate import SIGNALS, BatchResult

from .imu_loop import C_INDEX, FieldLoop
from .model import Robot

ROOT = Path(__file__).resolve().parents[2]
DEFAULT_BUILD = ROOT / "build" / "physics"
ORACLE_TAU = 2.0
"""Time constant (s) of the low-pass filter on the measured slip the ``oracle`` estimate hands over."""
MIN_SPEED = 0.05
"""Below this speed (m/s, of the body or a wheel's surface) a slip ratio is not measured (held)."""
SLIP_CLIP = 0.5
"""Measured slip ratios are clipped to +-this before they reach the controller."""
RECORDED = ("x", "y", "theta", "xd", "yd", "thetad", "vd", "wd", "v", "w", "wl", "wr", "sigma", "sigma_est", "i_L",
            "i_R", "i_L_est", "i_R_est", "blend", "peak_command")
"""The `verify.sim.simulate.SIGNALS` a run records per period, in the order the loop lists them (``spin`` stays 0)."""

def controller_library(build_dir=None):
    """The generated C (double) of `codegen.binding.load`, compiled once per process (default ``build/physics``)."""
    return binding.load(build_dir or DEFAULT_BUILD, "double")


def measured_slip(start, end, period, w_left, w_right, wheel_radius, track_width):
    """(sigma, i_L, i_R) the paper's model (Eqs. 8, 11) would need to reproduce one period.

    From the pose change over the period (the body-frame displacement at the mid heading) and
    the wheel speeds held over it: sigma = -lateral / forward displacement (positive drifts right),
    and per side 1 - i = (v -+ omega b/2) / (R omega_wheel), the longitudinal slip that also
    absorbs a turning resistance (an effective track width above b shows as i_L < 0 < i_R in a
    left turn). None where a speed is below `MIN_SPEED`.
    """
    dx, dy, dth = end[0] - start[0], end[1] - start[1], end[2] - start[2]
    mid = start[2] + dth / 2
    fwd = (math.cos(mid) * dx + math.sin(mid) * dy) / period
    lat = (-math.sin(mid) * dx + math.cos(mid) * dy) / period
    w = dth / period
    sigma = -lat / fwd if abs(fwd) > MIN_SPEED else None
    out = [sigma]
    for wheel, sign in ((w_left, -1.0), (w_right, 1.0)):
        surface = wheel_radius * wheel
        out.append(1.0 - (fwd + sign * w * track_width / 2) / surface if abs(surface) > MIN_SPEED else None)
    return tuple(out)


def start_robot(scenario, speed, yaw_rate):
    """The scenario's `Robot` at its initial pose: at rest, or (``physics.rolling_start``) moving at the
    reference's initial ``speed`` (m/s) and ``yaw_rate`` (rad/s)."""
    robot = Robot(scenario.vehicle, scenario.ground, scenario.physics)
    if scenario.physics.rolling_start:
        robot.reset(scenario.initial_pose, speed, yaw_rate)
    else:
        robot.reset(scenario.initial_pose)
    return robot


def _check(scenario):
    c = scenario.controller
    if c.variant != "kanayama" and (c.variant, c.reaching) != ("exact", "tanh"):
        raise UserError(f"{scenario.name}: controller: the generated C implements exact/tanh, "
                        f"not {c.variant}/{c.reaching} (or use the kanayama baseline)")
    if scenario.physics.timestep * 2 > 1.0 / c.rate_hz:
        raise UserError(f"{scenario.name}: physics.timestep: {scenario.physics.timestep:g} s leaves fewer than "
                        f"2 steps per controller period")


def run(scenario, progress=None, build_dir=None, log=None):
    """Run one scenario on the MuJoCo plant with the generated C controller.

    Parameters
    ----------
    scenario : verify.sim.scenario.Scenario
    progress : callable, optional
        ``progress(fraction)`` about every 10 % of the run.
    build_dir : path, optional
        Where the controller library is compiled (default ``build/physics``).
    log : dict, optional
        If given, filled with per-period arrays ``wheel_actual`` (N, 2: turning speeds, rad/s),
        ``body`` (N, 3: forward, left m/s and yaw rate rad/s at the period start) and
        ``codes`` (the C return codes of the law or recovery and wheel helper), ``ramp_codes``
        (of ``asmc_ramp``; 0 without a ramp), ``turn_limited`` (bool: ``asmc_turn_limit`` was active),
        ``estimator_codes`` (of ``asmc_estimator_update``; 0 without the online estimate), ``i_est``
        (N, 2: the i_L, i_R handed to the controller)
        ``i_measured`` (N, 2: measured over the previous period), ``friction_usage`` (N: the
        largest tangential-to-limit force ratio of a tyre contact, `Robot.friction_usage`) and ``ltr``
        (N: the load-transfer ratio (N_right - N_left) / (N_right + N_left) of the tyres' normal
        forces, `Robot.load_transfer_ratio`); with ``estimate.mode = "imu"`` also ``gravity`` (N, 3: the
        IMU's, noise included), ``track_scale``, ``x_eff``, ``c`` (the look-ahead gain used) and
        ``aid_engaged`` (bool).

    Returns
    -------
    verify.sim.simulate.BatchResult
        One run (signals of shape (1, n_t)).

    Examples
    --------
    >>> from verify.sim.scenario import load_scenario
    >>> s = load_scenario("verify/physics/scenarios/contour_10deg_uncompensated.toml").with_(duration=1.0)
    >>> result = run(s)
    >>> result.x.shape
    (1, 101)
    """
    _check(scenario)
    lib = controller_library(build_dir)
    rate, veh = scenario.controller.rate_hz, scenario.vehicle
    period = 1.0 / rate
    # Ticks, reference, estimate (from the [slip] profiles) and noise: the one per-step sampler.
    sampler = StepSampler([scenario])
    n_steps, t = sampler.n_steps, sampler.t
    ref = sampler.reference_table(0)
    believed = sampler.estimate_table(0)
    oracle = scenario.estimate.mode == "oracle"
    # The track width the controller believes: b chi_est (estimate.icr_expansion), as the simulator's
    # wheel-speed inverse and estimator use it; the plant's own track is what the physics makes of it.
    track = veh.track_width * float(sampler.icr_expansion_est[0])
    estimator = (OnlineEstimator(lib, scenario.estimate.online, (veh.wheel_radius, track))
                 if scenario.estimate.mode == "online" else None)
    field = FieldLoop(lib, scenario) if scenario.estimate.mode == "imu" else None
    noise = sampler.noise_table(0)
    robot = start_robot(scenario, float(ref[0, 3]), float(ref[0, 4]))
    gains = scenario.controller.gains.as_tuple()
    assert 3 + 5 + 1 + len(gains) == LAW_WIDTH  # pose, reference, sigma, gains: the harness row
    k = scenario.controller.kanayama
    kanayama = (k.kx, k.ky, k.ktheta) if scenario.controller.variant == "kanayama" else None
    recovery = scenario.controller.recovery
    blend = recovery.mode == "blend" and kanayama is None
    recovery_row = (1.0, k.kx, k.ky, k.ktheta, *recovery.params())  # ASMC_RECOVERY_BLEND, RECOVERY_PARAMS
    assert LAW_WIDTH + len(recovery_row) == RECOVER_WIDTH
    accel = scenario.controller.accel_limit
    turn = scenario.controller.turn_limit, scenario.controller.turn_limit_per_speed
    ramp = math.isfinite(accel)
    rec = {name: np.zeros(n_steps + 1) for name in SIGNALS}
    signals = []  # per period, the RECORDED values (stored in rec after the loop)
    singular = np.zeros(n_steps + 1, dtype=bool)
    saturated = np.zeros(n_steps + 1, dtype=bool)
    recovering = np.zeros(n_steps + 1, dtype=bool)
    ramped = np.zeros(n_steps + 1, dtype=bool)
    extra = {"wheel_actual": np.zeros((n_steps + 1, 2)), "body": np.zeros((n_steps + 1, 3)),
             "codes": np.zeros(n_steps + 1, dtype=int), "ramp_codes": np.zeros(n_steps + 1, dtype=int),
             "estimator_codes": np.zeros(n_steps + 1, dtype=int),
             "turn_limited": np.zeros(n_steps + 1, dtype=bool), "i_est": np.zeros((n_steps + 1, 2)),
             "i_measured": np.zeros((n_steps + 1, 2)), "friction_usage": np.zeros(n_steps + 1),
             "ltr": np.zeros(n_steps + 1)}
    if field is not None:
        extra.update(gravity=np.zeros((n_steps + 1, 3)), track_scale=np.zeros(n_steps + 1),
                     x_eff=np.zeros(n_steps + 1), c=np.zeros(n_steps + 1),
                     aid_engaged=np.zeros(n_steps + 1, dtype=bool))
    c_calls = lib.row_calls()  # one row of Python numbers per call: no arrays built per period
    # the tables as Python numbers, read once (the same doubles)
    ref_rows, believed_rows, noise_rows = ref.tolist(), believed.tolist(), noise.tolist()
    heading_terms = sampler.heading is not None
    R, speed_limit = veh.wheel_radius, veh.wheel_speed_limit
    measured = [0.0, 0.0, 0.0]  # last measured (sigma, i_L, i_R)
    filtered = [0.0, 0.0, 0.0]  # only filtered[0] (sigma) reaches the controller
    alpha = 1.0 - math.exp(-period / ORACLE_TAU)
    pose = robot.pose()
    wl, wr = robot.wheel_speeds()  # what the wheels were held at before t = 0 (zero at rest)
    next_report = 0.1
    for k in range(n_steps + 1):
        ref_k, noise_k = ref_rows[k], noise_rows[k]
        meas = (pose[0] + noise_k[0], pose[1] + noise_k[1], pose[2] + noise_k[2])
        s_est, il_est, ir_est = believed_rows[k]
        # the heading/speed terms the controller believes ([slip] heading, e.g. identified from a
        # log), at the measured heading, as the kinematic simulator adds them
        s_est += float(sampler.heading_belief(k, np.array([meas[2]]))[0]) if heading_terms else 0.0
        if oracle:
            s_est = filtered[0]
        if estimator is not None:  # the pose measured now, the wheels applied over the last period
            extra["estimator_codes"][k], (s_est, il_est, ir_est) = estimator.update(meas, (wl, wr), period)
        gains_k, track_k, turn_k, accel_k = gains, track, turn, (accel if ramp else None)
        if field is not None:  # IMU, estimator, pose filter, look-ahead, aid rule: derivations.period_loop's order
            gravity = field.gravity(robot)
            extra["estimator_codes"][k], (s_est, il_est, ir_est) = field.estimate(meas, gravity, (wl, wr), ref_k,
                                                                                  period)
            meas = field.filtered_pose(meas, (wl, wr), (s_est, il_est, ir_est), period)  # what the law gets
            gains_k, track_k = field.lookahead(gains), field.effective_track()
            binding = k > 0 and (extra["turn_limited"][k - 1] or ramped[k - 1])
            turn_k, accel_k = field.aids(meas, ref_k, (wl, wr), binding, period)
            turn_k = turn_k or (math.inf, math.inf)
            extra["gravity"][k], extra["track_scale"][k], extra["x_eff"][k] = gravity, field.track_scale, field.x_eff
            extra["c"][k], extra["aid_engaged"][k] = gains_k[C_INDEX], accel_k is not None
        if kanayama is not None:  # NumPy numbers into the lambdified law, as the simulator gives it
            v, w, _ = (float(a) for a in kanayama_control(*np.array(meas), *ref[k], *kanayama))
            code_law = 0 if math.isfinite(v) and math.isfinite(w) else -1
        else:
            row = (*meas, *ref_k, s_est, *gains_k)  # derivations.numeric.LAW_ARGS order
            (v, w), code_law = c_calls.recover(row + recovery_row) if blend else c_calls.control(row)
            if code_law == CODES["ASMC_RECOVERING"]:
                recovering[k] = True
                code_law = CODES["ASMC_OK"]
        if math.isfinite(turn_k[0]) and code_law == 0:  # the speed the wheels were held at over the last period
            out, code_turn = c_calls.turn_limit((v, w, ref_k[4], R * (wl + wr) / 2, *turn_k))
            if code_turn < 0:
                raise RuntimeError(f"asmc_turn_limit returned {code_turn} on {v, w, ref_k[4], wl, wr}")
            v, w = out
            extra["turn_limited"][k] = code_turn == CODES["ASMC_TURN_LIMITED"]
        wheels, code_wheels = c_calls.wheels((v, w, il_est, ir_est, R, track_k, speed_limit))
        code = code_law or code_wheels
        previous = (wl, wr)
        if code != 0:
            v = w = wl = wr = 0.0
            scale = 0.0
            singular[k] = True
            peak_command = 0.0
        else:
            wl, wr, scale = wheels
            saturated[k] = scale < 1.0
            # what the law asked of the wheels before saturation (and ramp), as the simulator records it
            peak_command = R * max(abs(wl), abs(wr)) / scale
        if accel_k is not None:
            ramp_call = c_calls.ramp if field is None else c_calls.ramp_turn_first  # the aids ramp the turn first
            out, code_ramp = ramp_call((wl, wr, scale, *previous, accel_k, R, period))
            extra["ramp_codes"][k] = code_ramp
            if code_ramp < 0:
                raise RuntimeError(f"asmc_ramp returned {code_ramp} on {wl, wr, previous}")
            wl, wr = out[:2]
            ramped[k] = code_ramp == CODES["ASMC_RAMPED"]
        # The heading is read again here (Robot.velocity reads it through Robot.pose): a second read can move
        # the unwrapped heading by an ulp, so the read stays, logged or not, and the runs stay as they were.
        body = robot.velocity() if log is not None else robot.pose()
        signals.append((*pose, *ref_k, v, w, wl, wr, measured[0], s_est, *measured[1:], il_est, ir_est,
                        0.0 if recovering[k] else 1.0, peak_command))
        if log is not None:  # the plant's own state, read only for the log
            contacts = robot._contacts()
            extra["wheel_actual"][k] = robot.wheel_speeds()
            extra["body"][k] = (body.forward, body.left, body.yaw_rate)
            extra["codes"][k] = code
            extra["i_est"][k] = il_est, ir_est
            extra["i_measured"][k] = measured[1:]
            extra["friction_usage"][k] = robot.friction_usage(contacts)
            extra["ltr"][k] = robot.load_transfer_ratio(contacts)
        if k == n_steps:
            break
        robot.command(wl, wr)
        robot.advance(period)
        new = robot.pose()
        m = measured_slip(pose, new, period, wl, wr, R, veh.track_width)
        for i, value in enumerate(m):
            if value is not None:
                measured[i] = min(max(value, -SLIP_CLIP), SLIP_CLIP)  # np.clip's value, as a float
                filtered[i] += alpha * (measured[i] - filtered[i])
        pose = new
        if progress is not None and k >= next_report * n_steps:
            progress(k / max(n_steps, 1))
            next_report += 0.1
    for name, column in zip(RECORDED, zip(*signals)):
        rec[name][:] = column
    if log is not None:
        log.update(extra)
    return BatchResult([scenario], t, {name: a[None, :] for name, a in rec.items()}, singular[None, :],
                       saturated[None, :], np.array([veh.wheel_radius]), recovering[None, :], ramped[None, :])
