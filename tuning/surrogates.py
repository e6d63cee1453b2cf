"""Smooth CasADi stand-ins of the requirement metrics, on the tuning copy of the closed loop.

For each requirement and scenario, a smooth function of the gains that follows the exact metric
of `tuning.requirements` (which is what every report uses):

* settle_time(band): time spent outside the band, sum_k T sigmoid((e_k - band) / w), w = band / 5
  (equal to the settling time when the error leaves the band once; never larger);
* error_at(at): the error interpolated at ``at``;
* steady_peak: a log-sum-exp soft maximum of e / bound over the steady state, width 0.01
  (never below the peak, at most 0.01 log N above it: conservative for a hard bound);
* steady_rms: sqrt(mean e^2) over the steady state;
* chattering: sum of sqrt(du^2 + eps^2) of both applied wheel surface speeds over the steady
  state, per second (eps = 1e-4 m/s);
* peak_wheel_speed: a log-sum-exp soft maximum of the applied |u| (width 1 % of the bound);
* peak_command: 1 + log of the soft maximum of the commanded (pre-saturation) peak |u| over the
  bound (the same met/unmet boundary at 1; the log keeps the runaway commands of poor gain sets,
  1e10 m/s and more, finite and their gradient usable);
* time_saturated: sum_k T sigmoid((peak_k - limit) / w) of the commanded peak, w = 1 % of the limit;
* singular_time: sum_k T sigmoid((eps - D_k) / 0.01) of the law's denominator D = 1 + c X_e
  (eps: `derivations.numeric.SINGULAR_EPS`, below which the exact loop zeroes the command);
* domain_use: a log-sum-exp soft maximum of |D_k - 1| = c |X_e| (at the measured pose the law sees;
  the exact metric takes the true pose).

Every value is divided by the requirement's bound (met when <= 1).
"""
import math

import numpy as np

from common.errors import UserError

from .closed_loop import N_ESTIMATE, N_REFERENCE

SOFTMAX_WIDTH = 0.01
CHATTER_EPS = 1e-4


def _sigmoid(x):
    import casadi as ca

    return 0.5 * (1 + ca.tanh(x / 2))


def goal_expression(req, stage, d):
    """Normalised surrogate of requirement ``req`` on one scenario (``stage``: 10 x steps MX)."""
    import casadi as ca

    if req.metric == "oscillation":
        raise UserError(f"requirement {req.label!r}: oscillation has no smooth stand-in in the kinematic tuner; "
                        "it is a physics-stage requirement (tuning/optimize.py --physics)")
    T, n = d.period, d.steps
    e = ca.sqrt(stage[0, :] / T + 1e-14)
    steady = d.data[N_REFERENCE + N_ESTIMATE + 1] > 0.5
    idx = np.flatnonzero(steady)
    b = req.bound
    if req.metric == "settle_time":
        w = req.band / 5
        return ca.sum2(T * _sigmoid((e - req.band) / w)) / b
    if req.metric == "error_at":
        k = int(math.floor(req.at / T + 1e-9))
        if k + 1 >= n:
            raise UserError(f"requirement {req.label!r}: at = {req.at:g} s is past the end of {d.name}")
        f = req.at / T - k
        return ((1 - f) * e[k] + f * e[k + 1]) / b
    if req.metric == "steady_peak":
        return SOFTMAX_WIDTH * ca.logsumexp(e[idx].T / b / SOFTMAX_WIDTH)
    if req.metric == "steady_rms":
        return ca.sqrt(ca.sum2((e[idx] / b) ** 2) / len(idx))
    u = stage[7:9, :]
    if req.metric == "chattering":
        du = u[:, idx[1:]] - u[:, idx[:-1]]
        span = (idx[-1] - idx[0]) * T
        return ca.sum2(ca.sum1(ca.sqrt(du ** 2 + CHATTER_EPS ** 2))) / span / b
    if req.metric == "peak_wheel_speed":
        return SOFTMAX_WIDTH * ca.logsumexp(ca.vec(ca.fabs(u)) / b / SOFTMAX_WIDTH)
    if req.metric == "peak_command":
        log_ratio = ca.log(ca.fmin(stage[9, :].T, 1e30) / b + 1e-12)
        return 1 + SOFTMAX_WIDTH * ca.logsumexp(log_ratio / SOFTMAX_WIDTH)
    if req.metric == "domain_use":
        return SOFTMAX_WIDTH * ca.logsumexp(ca.sqrt((stage[6, :].T - 1) ** 2 + CHATTER_EPS ** 2) / b / SOFTMAX_WIDTH)
    if req.metric == "singular_time":
        from derivations.numeric import SINGULAR_EPS

        return ca.sum2(T * _sigmoid((SINGULAR_EPS - stage[6, :]) / 0.01)) / b
    limit = d.vehicle[2]
    return ca.sum2(T * _sigmoid((stage[9, :] - limit) / (0.01 * limit))) / b


def rebound(req, goal, bound):
    """The normalised surrogate ``goal`` of ``req`` re-normalised by ``bound`` instead of
    ``req.bound`` (for an epsilon-constraint sweep); works on CasADi expressions and NumPy arrays.

    Examples
    --------
    >>> from tuning.requirements import Requirement
    >>> float(rebound(Requirement("chattering", 10.0), 0.5, 5.0))
    1.0
    >>> float(rebound(Requirement("peak_command", 20.0), 1.0, 10.0)) > 1  # 20 m/s is over a 10 m/s bound
    True
    """
    if req.metric == "peak_command":  # 1 + log(peak / bound)
        return goal + math.log(req.bound / bound)
    return goal * (req.bound / bound)


def build_goals(datas, requirements, variant="exact", reaching="tanh", substeps=1, smoothing=None, jit=True,
                softmin_width=0.02, estimator_names=()):
    """``casadi.Function`` z -> (goals[G], den_min[S]) and the requirement index of each goal.

    z = (7 gains as `tuning.objective.z_from_gains`, then the online estimator's parameters
    ``estimator_names`` as `tuning.objective.z_from_estimator`; they act on the online scenarios).
    A requirement with a scenario gives one goal; one without gives a goal per scenario (the
    tuner bounds their maximum). den_min is the soft minimum of 1 + c X_e per scenario.

    Examples
    --------
    >>> # see tests/test_requirements.py for a run
    """
    import casadi as ca

    from .closed_loop import signals_function
    from .objective import estimator_vector, gains_from_z
    from .smoothing import Smoothing

    smoothing = smoothing or Smoothing()
    z = ca.MX.sym("z", 7 + len(estimator_names))
    gains = gains_from_z(z)
    stages = {}
    dens = []
    for d in datas:
        f = signals_function(d.steps, variant, reaching, substeps, smoothing, jit, d.online, d.actuated)
        stage = f(gains, d.x0, d.data, d.vehicle, d.period, estimator_vector(d, z, estimator_names))
        stages[d.name] = (stage, d)
        dens.append(-softmin_width * ca.logsumexp(-stage[6, :].T / softmin_width))
    goals, owner = [], []
    for i, req in enumerate(requirements):
        names = [req.scenario] if req.scenario is not None else list(stages)
        for name in names:
            stage, d = stages[name]
            goals.append(goal_expression(req, stage, d))
            owner.append(i)
    fn = ca.Function("goals", [z], [ca.vertcat(*goals), ca.vertcat(*dens)], ["z"], ["goals", "den_min"])
    return fn, np.array(owner)


def per_requirement(goal_values, owner, count):
    """Largest goal value of each requirement: (N, G) -> (N, count)."""
    g = np.atleast_2d(goal_values)
    out = np.full((g.shape[0], count), -np.inf)
    for j, i in enumerate(owner):
        out[:, i] = np.maximum(out[:, i], g[:, j])
    return out
