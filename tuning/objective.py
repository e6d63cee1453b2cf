"""The tuning objective: weights, scenario data for the CasADi loop, and its exact re-evaluation.

J = mean over scenarios of (1 / duration) * [ w_position * int |p_d - p|^2 dt
    + w_heading * int wrap(theta_d - theta)^2 dt + w_effort * int (u_L^2 + u_R^2) dt
    + w_chattering * sum_k |u_k - u_{k-1}|^2 + w_excess * int max(0, peak_k - limit)^2 dt ]
    + w_steady * mean over the steady state (the last third of the run) of |p_d - p|^2

with u the applied wheel surface speeds R_c omega (after saturation) and peak_k the larger
commanded surface speed before saturation. The integrals are rectangle sums over the controller
samples (the pose the controller measures). The steady term uses the steady-state window of
`verify.sim.metrics` (`steady_mask`, t >= 2 duration / 3): the integral alone is dominated by the initial transient
and would not care about a centimetre of steady-state error. `exact_costs` evaluates the same terms on the
unsmoothed law simulated by `verify.sim.simulate`.
"""
import math
from dataclasses import asdict, dataclass
from pathlib import Path

import casadi as ca
import numpy as np

from common.errors import UserError
from common.files import read_toml
from common.validate import table_number
from derivations.actuator import drive_parameters, has_dynamics
from derivations.estimator_numeric import estimator_init
from derivations.slip_estimator import PARAM_NAMES as ESTIMATOR_PARAMS
from tuning.closed_loop import group_function
from tuning.smoothing import Smoothing
from verify.sim.metrics import heading_error, position_error, steady_mask
from verify.sim.plant import wheel_commands
from verify.sim.sampler import StepSampler

from .closed_loop import N_ESTIMATE, N_ESTIMATOR_STATE, N_REFERENCE, N_VEHICLE, data_rows

COMPONENTS = ("position", "heading", "effort", "chattering", "excess", "steady")
LARGE_LIMIT = 1e6
"""Stand-in for an infinite wheel-speed limit, turn limit or ramp inside the CasADi loop (m/s, rad/s, m/s^2)."""
ESTIMATOR_TUNABLE = ("lambda_sigma", "lambda_p")
"""Online-estimator parameters the tuner searches together with the gains when a tuning scenario
runs the online estimator. The forgetting factors are the estimator's one continuous trade-off
(memory T / (1 - lambda): short follows a changing slip, long averages pose noise) and act
smoothly on the loop; the gates, v_min and cov_max are robustness thresholds (a gradient of zero
almost everywhere, set from the sensor and the physics), the clamps physical bounds and the
initial values "unknown": those stay as the scenario files give them. Decision variable
z = log(1 - lambda), so the memory is searched on a log scale."""


@dataclass(frozen=True)
class Weights:
    """Objective weights (see the module docstring); all >= 0, units make each term ~ m^2."""

    position: float = 1.0
    heading: float = 0.05
    effort: float = 1e-4
    chattering: float = 1e-3
    excess: float = 1e-4
    steady: float = 200.0

    def as_dict(self):
        return asdict(self)

    def vector(self):
        return np.array([getattr(self, n) for n in COMPONENTS])

    @classmethod
    def from_mapping(cls, values, where="weights"):
        """Weights from a dict (missing keys keep their defaults); `UserError` names the field."""
        if not isinstance(values, dict):
            raise UserError(f"{where}: expected a table of weights")
        extra = sorted(set(values) - set(COMPONENTS))
        if extra:
            raise UserError(f"{where}.{extra[0]}: unknown weight (allowed: {', '.join(COMPONENTS)})")
        out = {name: table_number(values, name, where, low=0.0) for name in values}
        return cls(**{**asdict(cls()), **out})


def load_weights(path):
    """Weights from a TOML file with a ``[weights]`` table (or top-level keys)."""
    path = Path(path)
    data = read_toml(path)
    try:
        return Weights.from_mapping(data.get("weights", data))
    except UserError as err:
        raise UserError(f"{path}: {err}") from None


@dataclass(frozen=True)
class ScenarioData:
    """Numeric inputs of `tuning.closed_loop.scenario_function` for one scenario."""

    name: str
    steps: int
    period: float
    x0: np.ndarray
    data: np.ndarray
    vehicle: np.ndarray
    duration: float
    online: bool = False
    estimator: np.ndarray = None
    """The online estimator's update parameters (`ESTIMATOR_PARAMS` order); ``x0`` of an online
    scenario is (pose, the estimator's initial state, the pose measured at t = 0)."""
    actuated: bool = False
    """A turn limit, a ramp or an ``[actuator]`` drive: the loop's actuated step."""


def scenario_data(scenario, substeps):
    """Reference, slip estimate and true slip of a `verify.sim.scenario.Scenario`, per step.

    The reference is sampled at the controller times t_k, the estimate is the one
    `verify.sim.simulate` gives the controller (a * true + b at t_k), and the true slip is sampled
    at every RK4 stage time t_k + j h / 2 of ``substeps`` substeps.
    """
    if scenario.controller.variant == "kanayama":
        raise UserError(f"scenario {scenario.name}: controller.variant = kanayama has no gains to tune")
    c = scenario.controller
    if math.isfinite(scenario.vehicle.traction_accel):  # the CasADi loop would tune another loop than it reports
        raise UserError(f"scenario {scenario.name}: vehicle.traction_accel = {scenario.vehicle.traction_accel:g}: "
                        "the tuner's loop does not model it; give the limit as actuator.accel (the same rate limit "
                        "on each side's speed, without the wheelspin) and check the traction limit with "
                        "python -m verify.sim.simulate")
    sampler = StepSampler([scenario], substeps)
    steps, period = sampler.n_steps, sampler.period
    mask = np.ones((steps, 2))
    mask[0, 0] = 0.0  # no "previous command" before the first step
    mask[:, 1] = steady_mask(sampler.t)[:steps]  # the metrics' window, on the same samples
    data = np.hstack([sampler.reference_table(0)[:steps], sampler.estimate_table(0)[:steps], mask,
                      sampler.noise_table(0)[:steps], sampler.slip_nodes(0).reshape(steps, -1)]).T
    assert data.shape[0] == data_rows(substeps)
    v = scenario.vehicle
    limit = v.wheel_speed_limit if math.isfinite(v.wheel_speed_limit) else LARGE_LIMIT
    a = scenario.actuator
    lag, accel = drive_parameters(a.lag, a.accel)
    actuated = a.active or math.isfinite(c.accel_limit) or math.isfinite(c.turn_limit)
    vehicle = np.array([v.wheel_radius, v.track_width, limit, scenario.true_icr_expansion,  # VEHICLE_FIELDS
                        scenario.believed_icr_expansion, *scenario.slip_heading.coefficients(), sampler.sigma_scale[0],
                        min(c.turn_limit, LARGE_LIMIT), c.turn_limit_per_speed, min(c.accel_limit, LARGE_LIMIT),
                        lag, accel, a.delay, float(has_dynamics(a.lag, a.accel))])
    assert vehicle.shape == (N_VEHICLE,)
    x0 = np.array(scenario.initial_pose, dtype=float)
    online = scenario.estimate.mode == "online"
    params = scenario.estimate.online
    if online:  # the simulator's initial estimator state (its first update only stores the pose)
        code, state = estimator_init(params, (v.wheel_radius, v.track_width * scenario.estimate.icr_expansion))
        if code[0] != 0:
            raise UserError(f"scenario {scenario.name}: estimate.online: invalid estimator parameters or vehicle")
        x0 = np.concatenate([x0, state[0, :N_ESTIMATOR_STATE], x0 + sampler.noise_table(0)[0]])
    estimator = np.array([getattr(params, name) for name in ESTIMATOR_PARAMS])
    return ScenarioData(scenario.name, steps, period, x0, data, vehicle, steps * period, online, estimator, actuated)


def exact_costs(batch, index, scenario):
    """The objective's components on an exact run (row ``index`` of a `verify.sim.simulate.BatchResult`).

    Returns
    -------
    dict
        Component name -> value already divided by the duration, as in the tuner.
    """
    t = batch.t
    period = t[1] - t[0]
    n = len(t) - 1  # the tuner sums the n controller samples before the final pose
    e = position_error(batch)[index, :n]
    h = heading_error(batch)[index, :n]
    r = batch.wheel_radius[index]
    u = r * np.stack([batch.wl[index, :n], batch.wr[index, :n]])
    duration = n * period
    # Commanded (pre-saturation) wheel speeds, for the excess term: the law's (v, omega) through
    # Eq. 8 solved with the controller's estimated i_L, i_R, as verify.sim.simulate does.
    estimate = StepSampler([scenario]).estimate_table(0)[:n]
    wl, wr = wheel_commands(batch.v[index, :n], batch.w[index, :n], estimate[:, 1], estimate[:, 2], r,
                            scenario.vehicle.track_width, scenario.believed_icr_expansion)
    peak = r * np.maximum(np.abs(wl), np.abs(wr))
    excess = np.maximum(peak - scenario.vehicle.wheel_speed_limit, 0.0)
    return {
        "position": float(np.sum(e * e) * period / duration),
        "heading": float(np.sum(h * h) * period / duration),
        "effort": float(np.sum(u * u) * period / duration),
        "chattering": float(np.sum(np.diff(u, axis=1) ** 2) / duration),
        "excess": float(np.sum(excess * excess) * period / duration),
        "steady": float(np.mean((e * e)[steady_mask(t)[:n]])),  # the run's window, as scenario_data's mask
    }


def total_cost(components, weights):
    """Weighted sum of a components dict."""
    return float(sum(getattr(weights, k) * components[k] for k in COMPONENTS))


def gains_from_z(z):
    """Gains (GAIN_NAMES order) from the decision vector: logs of the positive gains, and
    alpha, beta as they are (their bounds carry the paper's alpha > 1, 0 < beta < 1)."""

    symbolic = isinstance(z, (ca.SX, ca.MX))
    e = ca.exp if symbolic else np.exp
    parts = [e(z[0]), e(z[1]), e(z[2]), e(z[3]), z[4], z[5], e(z[6])]
    return ca.vertcat(*parts) if symbolic else np.array(parts, dtype=float)


def z_from_gains(g):
    """Inverse of `gains_from_z`."""
    g = np.asarray(g, dtype=float)
    return np.array([np.log(g[0]), np.log(g[1]), np.log(g[2]), np.log(g[3]), g[4], g[5], np.log(g[6])])


def estimator_from_z(z, names=ESTIMATOR_TUNABLE):
    """Values of the tuned estimator parameters ``names`` from the decision vector's tail z[7:]
    (lambda = 1 - exp(z)); NumPy floats or CasADi expressions.

    Examples
    --------
    >>> [round(float(v), 6) for v in estimator_from_z(np.r_[np.zeros(7), np.log([0.05, 0.002])])]
    [0.95, 0.998]
    """
    e = ca.exp if isinstance(z, (ca.SX, ca.MX)) else np.exp
    return [1 - e(z[7 + i]) for i, _ in enumerate(names)]


def z_from_estimator(values, names=ESTIMATOR_TUNABLE):
    """Inverse of `estimator_from_z`: the decision tail of a mapping or sequence of values."""
    vals = [values[n] for n in names] if isinstance(values, dict) else list(values)
    return np.log1p(-np.asarray(vals, dtype=float))


def estimator_vector(d, z, names=ESTIMATOR_TUNABLE):
    """A scenario's estimator parameters (`ESTIMATOR_PARAMS`) with ``names`` taken from z (CasADi)."""
    parts = [ca.DM(float(x)) for x in d.estimator]
    for name, value in zip(names, estimator_from_z(z, names)):
        parts[ESTIMATOR_PARAMS.index(name)] = value
    return ca.vertcat(*parts)


def build_objective(datas, weights, variant="exact", reaching="tanh", substeps=1, smoothing=None,
                    parallel=True, jit=True, estimator_names=()):
    """``casadi.Function`` z -> (J, g[S], components[5 x S]) over the scenario data.

    z = (`z_from_gains` (7), then `z_from_estimator` of ``estimator_names``: the online
    estimator's parameters tuned with the gains; the others as each scenario gives them).
    g_s is the smooth lower bound of min_k (1 + c X_e) on scenario s (the singular-set
    constraint g_s >= den_min). Scenarios of equal length and kind are mapped in one call.
    """
    smoothing = smoothing or Smoothing()
    z = ca.MX.sym("z", 7 + len(estimator_names))
    gains = gains_from_z(z)
    groups = {}
    for j, d in enumerate(datas):
        groups.setdefault((d.steps, d.online, d.actuated), []).append(j)
    comps, dens = [None] * len(datas), [None] * len(datas)
    for (steps, online, actuated), ix in groups.items():
        f = group_function(steps, len(ix), variant, reaching, substeps, smoothing, parallel and len(ix) > 1, jit,
                           online, actuated)
        x0 = np.stack([datas[j].x0 for j in ix], axis=1)
        data = np.hstack([datas[j].data for j in ix])
        vehicle = np.stack([datas[j].vehicle for j in ix], axis=1)
        period = np.array([[datas[j].period for j in ix]])
        est = ca.horzcat(*[estimator_vector(datas[j], z, estimator_names) for j in ix])
        totals, den_min = f(gains, x0, data, vehicle, period, est)
        for pos, j in enumerate(ix):
            steady_time = datas[j].period * float(np.sum(datas[j].data[N_REFERENCE + N_ESTIMATE + 1]))
            comps[j] = ca.vertcat(totals[:5, pos] / datas[j].duration, totals[5, pos] / steady_time)
            dens[j] = den_min[pos]
    C = ca.horzcat(*comps)
    J = ca.dot(ca.DM(weights.vector()), ca.sum2(C)) / len(datas)
    return ca.Function("objective", [z], [J, ca.vertcat(*dens), C], ["z"], ["J", "g", "components"])
