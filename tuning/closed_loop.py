"""The closed loop as one CasADi graph: ZOH controller, RK4 plant, unrolled over steps and scenarios.

Everything numeric here comes from the SymPy expressions of `derivations` through
`derivations.to_casadi.lambdify_casadi`: the control law (smoothed at its non-smooth points,
see `tuning_law_expressions`), the wheel-speed inverse of Eq. 8 and the plant of Eq. 8 followed
by Eq. 11. The timing follows the plant contract of `verify.sim.plant`: per controller period T the
law sees the sampled pose and the reference at t_k, its (v, omega) become wheel speeds through the
*estimated* slip, both wheels are scaled by one factor if either exceeds the surface-speed
limit, and the plant is integrated over T with zero-order-hold wheel speeds by classical RK4
in ``substeps`` equal substeps with the *true* slip evaluated at each RK4 stage time.

Only the tuning copy is smoothed; results are always re-evaluated on the exact law by
`verify.sim.simulate`.

The slip model of `derivations.slip_model` enters through the per-scenario ``vehicle`` vector
(`VEHICLE_FIELDS`): the plant turns with the true effective track chi b_w and adds the heading and
speed terms of sigma at every RK4 stage (`derivations.to_casadi.slip_model_plant_casadi`); the
wheel-speed inverse uses the believed chi; the law's sigma is the per-step estimate of the time
profile plus ``sigma_scale`` times the heading/speed terms at the measured heading and the
reference speed, as `verify.sim.simulate` gives it.

Scenarios with ``estimate.mode = "online"`` use the online step (``online=True``): the carry
also holds the estimator's state and the pose it measured the period before, and each period
first runs the online estimator on the measured pose and the wheel speeds applied during the
period that just ended -- the CasADi function `derivations.to_casadi.estimator_casadi`, the one
the generated C is made from -- then the law uses its sigma and the wheel inverse its i_L, i_R,
as `verify.sim.simulate` does. The estimator's parameters (`ESTIMATOR_PARAMS`, the C struct's
first nine fields) are an input, so the tuner can search them together with the gains.

Scenarios with a turn limit, a ramp or an ``[actuator]`` table use the actuated step
(``actuated=True``): ``asmc_turn_limit`` on omega, ``asmc_ramp`` after the saturation and the wheel
drive of `derivations.actuator` (delay, rate-limited lag) between the applied command and the plant,
evaluated at every RK4 node; the carry adds the queued command and the drive's wheel speeds.
"""
from functools import cache

import casadi as ca

from derivations.control_law import control_law, in_pose_coordinates
from derivations.numeric import LAW_ARGS
from derivations.slip_estimator import PARAM_NAMES as ESTIMATOR_PARAMS
from derivations.slip_estimator import STATE as ESTIMATOR_STATE
from derivations.to_casadi import (
    estimator_casadi,
    heading_slip_casadi,
    lambdify_casadi,
    slip_model_plant_casadi,
    wheel_inverse_casadi,
)
from verify.sim.plant import rk4

from .actuation import drive_function, ramp_function, turn_limit_function
from .smoothing import DEFAULT_SMOOTHING, smooth_expression

# Per-step data column: reference (5), estimated sigma, i_L, i_R (3), chattering mask and
# steady-state mask (2), measurement noise added to the pose the law sees (3), then the true
# (sigma, i_L, i_R) at the 2*substeps + 1 RK4 stage times t_k + j h / 2.
N_REFERENCE, N_ESTIMATE, N_MASK, N_NOISE = 5, 3, 2, 3
VEHICLE_FIELDS = ("wheel_radius", "track_width", "wheel_speed_limit", "icr_expansion", "icr_expansion_est",
                  "sigma_cos", "sigma_sin", "creep_cos", "creep_sin", "creep_v0", "sigma_scale",
                  "turn_rate", "turn_per_speed", "ramp_accel", "drive_lag", "drive_accel", "drive_delay",
                  "drive_dynamic")
"""Per-scenario constants of the loop, in order (the ``vehicle`` input). The last seven act in the
actuated step only (``actuated=True``): the turn limit (rad/s, rad/m), the ramp (m/s^2), the drive's lag
(s) and rate limit (m/s^2) as `derivations.actuator.drive_parameters` gives them, its delay (0 or 1
period) and 1 where it lags or limits (0: the received command acts at once)."""
TURN, DRIVE = VEHICLE_FIELDS.index("turn_rate"), VEHICLE_FIELDS.index("drive_lag")
N_VEHICLE = len(VEHICLE_FIELDS)
N_ESTIMATOR = len(ESTIMATOR_PARAMS)
"""Length of the ``estimator`` input: the update parameters of `derivations.slip_estimator` (PARAM_NAMES)."""
N_ESTIMATOR_STATE = len(ESTIMATOR_STATE)
N_CARRY, N_CARRY_ONLINE = 5, 5 + N_ESTIMATOR_STATE + 3
"""Carry of a period: (X, Y, theta, u_L, u_R); online, then the estimator state and the last measured pose."""
N_DRIVE = 4
"""What the actuated carry appends: the command queued for the delay and the drive's wheel speeds (rad/s)."""


def carry_length(online=False, actuated=False):
    """Length of a period's carry (`N_CARRY`, `N_CARRY_ONLINE`, plus `N_DRIVE` when actuated)."""
    return (N_CARRY_ONLINE if online else N_CARRY) + (N_DRIVE if actuated else 0)
ONLINE_STAGE_NAMES = ("sigma_est", "i_L_est", "i_R_est")
"""Rows the online step appends to `STAGE_NAMES`: the estimate the law and the wheel inverse used."""
STAGE_NAMES = ("position", "heading", "effort", "chattering", "excess", "steady", "denominator",
               "u_left", "u_right", "peak")
"""Per-step outputs of the loop: squared position error * T, squared heading error * T,
squared applied wheel surface speeds * T, squared command increments, squared commanded excess
over the wheel limit * T, squared position error * T inside the steady-state window, the
law's denominator 1 + c X_e (for the singular-set constraint), the applied wheel surface speeds
and the larger commanded (pre-saturation) surface speed (for the requirement surrogates of
`tuning.surrogates`)."""


def data_rows(substeps):
    """Number of rows of one step's data column for ``substeps`` RK4 substeps."""
    return N_REFERENCE + N_ESTIMATE + N_MASK + N_NOISE + 3 * (2 * substeps + 1)


def tuning_law_expressions(variant, reaching, smoothing):
    """(v, omega, omega_denominator) in pose coordinates (`LAW_ARGS`), smoothed for the tuner.

    The same expressions as `derivations.numeric.pose_law_expressions`, with the substitutions
    of `smooth_expression` applied in error coordinates before the change to pose coordinates.
    """
    law = control_law(variant, reaching)
    den = law.omega_denominator
    exprs = (smooth_expression(law.v, den, smoothing), smooth_expression(law.omega, den, smoothing), den)
    return tuple(in_pose_coordinates(e, law.frame_slip) for e in exprs)


@cache
def law_function(variant="exact", reaching="tanh", smoothing=DEFAULT_SMOOTHING):
    """``casadi.Function`` (pose[3], reference[5], sigma, gains[7]) -> (v, omega, omega_denominator)."""
    pose, reference = ca.SX.sym("pose", 3), ca.SX.sym("reference", 5)
    slip, gains = ca.SX.sym("sigma"), ca.SX.sym("gains", 7)
    f = lambdify_casadi(LAW_ARGS, tuning_law_expressions(variant, reaching, smoothing))
    out = f(*ca.vertsplit(pose), *ca.vertsplit(reference), slip, *ca.vertsplit(gains))
    return ca.Function("tuning_law", [pose, reference, slip, gains], list(out),
                       ["pose", "reference", "sigma", "gains"], ["v", "omega", "omega_denominator"])


def _smooth_abs(x, eps):
    return ca.sqrt(x ** 2 + eps ** 2)


def _smooth_max(a, b, eps):
    return (a + b + ca.sqrt((a - b) ** 2 + eps ** 2)) / 2


def _saturate(wheels, surface, limit, eps):
    """(applied wheels, scale, peak): wheels scaled by min(1, limit / peak), smoothed (``surface``: R_c wheels)."""
    peak = _smooth_max(_smooth_abs(surface[0], eps), _smooth_abs(surface[1], eps), eps)
    scale = limit / _smooth_max(limit, peak, eps)  # one factor keeps the curvature
    return scale * wheels, scale, peak


def _drive_nodes(drive_carry, command, vehicle, T, substeps, smoothing):
    """The wheel drive over one period (`derivations.actuator`, as `verify.sim.actuator.Drive`).

    ``drive_carry`` = (queued command, wheel speeds) in rad/s, ``command`` the period's applied wheel
    commands (rad/s). Returns (wheel speeds at the 2 substeps + 1 RK4 nodes, 2 x J; the next drive carry).
    """
    drive = drive_function(smoothing)
    delay, dynamic = vehicle[DRIVE + 2], vehicle[DRIVE + 3]
    received = delay * drive_carry[:2] + (1 - delay) * command  # exact for a delay of 0 or 1
    lag = ca.fmax(vehicle[DRIVE], smoothing.drive_lag)
    accel = vehicle[DRIVE + 1] / vehicle[0]  # the surface-speed limit in wheel angular speed
    h = T / substeps
    nodes = ca.horzcat(*[ca.vertcat(*[dynamic * drive(received[i], drive_carry[2 + i], accel, lag, j * h / 2)
                                      + (1 - dynamic) * received[i] for i in (0, 1)])
                         for j in range(2 * substeps + 1)])
    return nodes, ca.vertcat(command, nodes[:, -1])


@cache
def step_function(variant="exact", reaching="tanh", substeps=10, smoothing=DEFAULT_SMOOTHING, online=False,
                  actuated=False):
    """One controller period as a ``casadi.Function``.

    Inputs: carry = (X, Y, theta, u_L, u_R) with u the previous applied wheel surface speeds
    (online: then the estimator state, `derivations.slip_estimator.STATE`, and the pose measured
    the period before; `N_CARRY_ONLINE`; actuated: then `N_DRIVE`); data[`data_rows`]; gains[7];
    vehicle[`N_VEHICLE`] (`VEHICLE_FIELDS`: R_c, b_w, wheel surface-speed limit, true and believed
    chi, heading/speed coefficients of sigma, the estimate's scale on them, the limits and the drive);
    T (the period); estimator[`N_ESTIMATOR`] (the online estimator's parameters; unused unless
    ``online``). Outputs: the next carry and stage (`STAGE_NAMES`, online followed by
    `ONLINE_STAGE_NAMES`).

    ``actuated``: the turn limit on omega before the wheel inverse, the ramp after the saturation
    (both with the command applied the period before), then the wheel drive between the applied
    command and the plant (`tuning.actuation`, smoothed), in the order of `derivations.period_loop`.
    """
    law, plant, inverse = law_function(variant, reaching, smoothing), slip_model_plant_casadi(), wheel_inverse_casadi()
    heading_slip = heading_slip_casadi()
    carry = ca.SX.sym("carry", carry_length(online, actuated))
    data = ca.SX.sym("data", data_rows(substeps))
    gains, vehicle, T = ca.SX.sym("gains", 7), ca.SX.sym("vehicle", N_VEHICLE), ca.SX.sym("T")
    est_params = ca.SX.sym("estimator", N_ESTIMATOR)
    pose, u_prev = carry[:3], carry[3:5]
    reference = data[:N_REFERENCE]
    est = data[N_REFERENCE:N_REFERENCE + N_ESTIMATE]
    mask = data[N_REFERENCE + N_ESTIMATE]
    steady = data[N_REFERENCE + N_ESTIMATE + 1]
    first = N_REFERENCE + N_ESTIMATE + N_MASK
    noise = data[first:first + N_NOISE]
    nodes = ca.reshape(data[first + N_NOISE:], 3, 2 * substeps + 1)
    geometry, limit = vehicle[:2], vehicle[2]
    coefficients = vehicle[5:10]
    model = ca.vertcat(vehicle[3], coefficients)  # the plant's true chi and sigma terms
    believed = ca.vertcat(vehicle[0], vehicle[1] * vehicle[4])  # the wheel inverse's effective track

    measured = pose + noise  # the law sees the measured pose
    if online:
        # The estimator first (derivations.period_loop's order): the pose measured now, the one measured
        # the period before and the wheel speeds applied in between (rad/s; none before the first
        # period, where the update changes nothing: nothing moved), with the believed track.
        state, measured_prev = carry[5:5 + N_ESTIMATOR_STATE], carry[5 + N_ESTIMATOR_STATE:N_CARRY_ONLINE]
        applied_prev = u_prev / vehicle[0]
        update = estimator_casadi()(state, ca.vertcat(measured_prev, measured, applied_prev, T), believed, est_params)
        state_next = update[:N_ESTIMATOR_STATE]
        sigma_est, slip_est = state_next[0], 1 - state_next[2:4]  # p = 1 - i
    else:
        sigma_est = est[0] + vehicle[10] * heading_slip(measured[2], reference[3], coefficients)
        slip_est = est[1:3]
    v, omega, den = law(measured, reference, sigma_est, gains)
    if actuated:  # the turn correction bounded by the speed of the command applied over the last period
        omega = turn_limit_function(smoothing)(omega, reference[4], (u_prev[0] + u_prev[1]) / 2, vehicle[TURN],
                                               vehicle[TURN + 1])
    wheels = inverse(ca.vertcat(v, omega), slip_est, believed)
    u = vehicle[0] * wheels  # commanded surface speeds
    eps = smoothing.sat_eps
    applied, scale, peak = _saturate(wheels, u, limit, eps)
    if actuated:
        prev = u_prev / vehicle[0]
        applied = ca.vertcat(*ramp_function(smoothing)(applied[0], applied[1], prev[0], prev[1], vehicle[0],
                                                       vehicle[TURN + 2], T))
        u_applied = vehicle[0] * applied
        tail = carry[carry_length(online):]
        turning, drive_next = _drive_nodes(tail, applied, vehicle, T, substeps, smoothing)
        x = rk4(lambda state, node: plant(state, node[3:], node[:3], geometry, model), pose,
                lambda j: ca.vertcat(nodes[:, j], turning[:, j]), T / substeps, substeps)
    else:
        u_applied = scale * u
        x = rk4(lambda state, slip: plant(state, applied, slip, geometry, model), pose, lambda j: nodes[:, j],
                T / substeps, substeps)

    dtheta = reference[2] - pose[2]
    heading = ca.atan2(ca.sin(dtheta), ca.cos(dtheta))
    excess = _smooth_max(peak - limit, 0, eps)
    e2 = (reference[0] - pose[0]) ** 2 + (reference[1] - pose[1]) ** 2
    stage = ca.vertcat(
        e2 * T,
        heading ** 2 * T,
        ca.sumsqr(u_applied) * T,
        mask * ca.sumsqr(u_applied - u_prev),
        excess ** 2 * T,
        steady * e2 * T,
        den,
        u_applied,
        peak,
    )
    carry_next = ca.vertcat(x, u_applied)
    if online:
        stage = ca.vertcat(stage, sigma_est, slip_est)
        carry_next = ca.vertcat(carry_next, state_next, measured)
    if actuated:
        carry_next = ca.vertcat(carry_next, drive_next)
    return ca.Function("step", [carry, data, gains, vehicle, T, est_params], [carry_next, stage],
                       ["carry", "data", "gains", "vehicle", "T", "estimator"], ["carry_next", "stage"])


JIT_OPTIONS = {"compiler": "shell", "jit_options": {"flags": ["-O1"], "verbose": False}}
"""-O1: the derivative functions IPOPT needs are compiled once per run, and gcc -O1 builds them in
half the time of -O2 (4.7 against 9.0 s for a 16-direction forward derivative of the online step)
with the same evaluation speed (measured on this 2-core machine)."""


@cache
def compiled_step(variant="exact", reaching="tanh", substeps=10, smoothing=DEFAULT_SMOOTHING, online=False,
                  actuated=False):
    """`step_function` JIT-compiled to C (derivatives too), or None if no C compiler works.

    The Hessian through a 1000-step loop is about 5x faster compiled than interpreted.
    """
    step = step_function(variant, reaching, substeps, smoothing, online, actuated)
    args = step.sx_in()
    opts = {"jit": True, **JIT_OPTIONS, "der_options": {"jit": True, **JIT_OPTIONS}}
    try:
        f = ca.Function("step_jit", args, step.call(args), step.name_in(), step.name_out(), opts)
        f(*[ca.DM.zeros(a.sparsity()) for a in args])  # compile now, not inside IPOPT
    except RuntimeError:
        return None
    return f


def initial_length(online=False):
    """Length of the ``x0`` input: the start pose (3); online also the estimator's initial state
    and the pose measured at t = 0 (the first period's "before")."""
    return N_CARRY_ONLINE - 2 if online else 3


def _loop(steps, variant, reaching, substeps, smoothing, jit, online, actuated=False):
    """(mapaccum'd loop, inputs, its result) of one scenario over ``steps`` periods."""
    step = (jit and compiled_step(variant, reaching, substeps, smoothing, online, actuated)) or \
        step_function(variant, reaching, substeps, smoothing, online, actuated)
    loop = step.mapaccum("loop", steps, ["carry"], ["carry_next"])
    gains, x0 = ca.MX.sym("gains", 7), ca.MX.sym("x0", initial_length(online))
    data = ca.MX.sym("data", data_rows(substeps), steps)
    vehicle, T = ca.MX.sym("vehicle", N_VEHICLE), ca.MX.sym("T")
    estimator = ca.MX.sym("estimator", N_ESTIMATOR)
    carry0 = ca.vertcat(x0[:3], 0, 0, x0[3:])  # no wheel speed before the first period
    if actuated:  # the drive starts at rest, nothing queued
        carry0 = ca.vertcat(carry0, ca.DM.zeros(N_DRIVE))
    res = loop(carry=carry0, data=data, gains=gains, vehicle=vehicle, T=T, estimator=estimator)
    return [gains, x0, data, vehicle, T, estimator], res


IN_NAMES = ["gains", "x0", "data", "vehicle", "T", "estimator"]


@cache
def scenario_function(steps, variant="exact", reaching="tanh", substeps=10, smoothing=DEFAULT_SMOOTHING,
                      softmin_width=0.02, jit=False, online=False, actuated=False):
    """One scenario's closed loop over ``steps`` periods, unrolled with ``Function.mapaccum``.

    Inputs: gains[7], x0[`initial_length`], data[rows x steps], vehicle[N_VEHICLE], T,
    estimator[N_ESTIMATOR]. Outputs: totals[6] (the first six `STAGE_NAMES` summed over the
    steps) and den_min, a smooth lower bound ``-w log sum exp(-D_k / w)`` of min_k (1 + c X_e)
    used as the singular-set constraint.
    """
    inputs, res = _loop(steps, variant, reaching, substeps, smoothing, jit, online, actuated)
    stage = res["stage"]
    totals = ca.sum2(stage[:6, :])
    den = stage[6, :].T
    den_min = -softmin_width * ca.logsumexp(-den / softmin_width)
    return ca.Function("scenario", inputs, [totals, den_min], IN_NAMES, ["totals", "den_min"])


def group_function(steps, count, variant="exact", reaching="tanh", substeps=10, smoothing=DEFAULT_SMOOTHING,
                   parallel=False, jit=False, online=False, actuated=False):
    """``count`` scenarios of equal length mapped in one call (``Function.map``).

    Inputs as `scenario_function`, scenarios side by side: x0[initial_length x count],
    data[rows x steps*count], vehicle[N_VEHICLE x count], T[1 x count], estimator[N_ESTIMATOR x count];
    gains broadcast.
    """
    f = scenario_function(steps, variant, reaching, substeps, smoothing, jit=jit, online=online, actuated=actuated)
    return f.map(count, "thread", 2) if parallel else f.map(count)


@cache
def signals_function(steps, variant="exact", reaching="tanh", substeps=1, smoothing=DEFAULT_SMOOTHING, jit=False,
                     online=False, actuated=False):
    """One scenario's per-step stage outputs (`STAGE_NAMES` x ``steps``; online also
    `ONLINE_STAGE_NAMES`), unrolled with ``mapaccum``.

    Inputs as `scenario_function`; output ``stage``.
    """
    inputs, res = _loop(steps, variant, reaching, substeps, smoothing, jit, online, actuated)
    return ca.Function("signals", inputs, [res["stage"]], IN_NAMES, ["stage"])
