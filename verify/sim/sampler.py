"""What the controller and the plant are given at each step of a run: the one per-step sampler.

The simulator (`verify.sim.simulate`), the tuner's CasADi loop (`tuning.objective`) and the
C closed-loop check (`verify.c.closed_loop`) all take their time tables from here, so they
sample the same reference, estimate, noise and true slip at the same instants:

* controller ticks ``t_k = k T`` (T = 1 / rate), k = 0 .. n_steps;
* the reference ``(x_d, y_d, theta_d, v_d, omega_d)`` at ``t_k`` (`Scenario.reference`: a planned one
  where the trajectory has ``speed_plan`` or ``[trajectory.plan]``);
* the controller's slip estimate at ``t_k``: ``a * true + b`` per the scenario's estimate mode
  (`estimate_coefficients`; zero for ``mode = "online"``, whose estimate comes from the online
  estimator run on the measured poses: `derivations.estimator_numeric` in the simulator,
  `derivations.to_casadi.estimator_casadi` in the tuner's loop); with heading/speed terms of sigma
  (`derivations.slip_model`) the controller's sigma adds ``a`` times those terms at the *measured*
  heading and the reference speed (`StepSampler.heading_belief`, which needs the measurement, so it
  is not a table);
* the pose noise added to the measurement at ``t_k`` (seeded per run, one standard-normal
  (x, y, theta) triple per tick, in order, scaled by ``noise_std`` for x, y and
  ``heading_noise_std`` for theta), plus the optional one-tick pose outlier;
* on a sloped ground (`verify.sim.ground_slip`) the true slip adds the slip model's sigma_0, i_0 and
  heading terms, and chi is the model's;
* the true slip at the RK4 *nodes* of the period starting at ``t_k``: ``t_k + j h / 2``,
  j = 0 .. 2 substeps, h = T / substeps (substep i uses nodes 2i, 2i + 1, 2i + 2; see
  `verify.sim.plant.rk4`).

Examples
--------
>>> from verify.sim.scenario import load_scenario, shipped_scenarios
>>> s = load_scenario(shipped_scenarios()[0]).with_(duration=0.05)
>>> sampler = StepSampler([s])
>>> sampler.t.shape, sampler.reference(0).shape, sampler.slip_nodes(0).shape
((6,), (5, 1), (5, 21, 3))
"""
import json
import math

import numpy as np

from common.errors import UserError

from .slip_profiles import SLIP_CHANNELS, HeadingBatch, ProfileBatch


def estimate_coefficients(estimate):
    """(a_sigma, b_sigma, a_i, b_i): what the controller believes is ``a * true + b``.

    Examples
    --------
    >>> from verify.sim.scenario import Estimate
    >>> estimate_coefficients(Estimate(mode="scaled", scale=0.7))
    (0.7, 0.0, 0.7, 0.0)
    """
    if estimate.mode in ("exact", "oracle"):  # oracle: the truth, on the kinematic plant
        return 1.0, 0.0, 1.0, 0.0
    if estimate.mode == "scaled":
        return estimate.scale, 0.0, estimate.scale, 0.0
    if estimate.mode == "biased":
        return 1.0, estimate.bias, 1.0, estimate.i_bias
    return 0.0, 0.0, 0.0, 0.0


def step_count(duration, rate):
    """Number of controller periods in ``duration`` s at ``rate`` Hz (the last tick at n T <= duration)."""
    return int(math.floor(duration * rate + 1e-9))


def node_offsets(period, substeps):
    """Offsets ``j h / 2`` (j = 0 .. 2 substeps) of the RK4 nodes from the period start."""
    return np.arange(2 * substeps + 1) * (period / substeps / 2)


class StepSampler:
    """Per-step inputs of a batch of scenarios that share rate, duration and substeps.

    Attributes
    ----------
    t : ndarray, shape (n_steps + 1,)
        Controller ticks (s).
    period : float
    substeps : int
    n_steps : int
    noise : ndarray, shape (n_steps + 1, 3, N), or None
        Pose noise (m, m, rad) added to the measurement at each tick; None without noise.
    """

    def __init__(self, scenarios, substeps=None):
        self.scenarios = list(scenarios)
        if not self.scenarios:
            raise UserError("simulate: no scenarios given")
        timing = {(s.controller.rate_hz, s.duration) for s in self.scenarios}
        if len(timing) != 1:
            raise UserError("scenarios differ in rate or duration; sample them one group at a time")
        rate, self.duration = timing.pop()
        self.substeps = substeps if substeps is not None else self.scenarios[0].simulation.substeps
        self.n = len(self.scenarios)
        self.period = 1.0 / rate
        self.n_steps = step_count(self.duration, rate)
        self.t = np.arange(self.n_steps + 1) * self.period
        self._reference_tables()
        self._true = [ProfileBatch([s.slip[c] for s in self.scenarios], self.duration) for c in SLIP_CHANNELS]
        self._offset = np.array([s.slip_offsets for s in self.scenarios]).T  # a ground's slip model: sigma_0, i_0
        self.constant_slip = all(b.constant for b in self._true)
        self._coef = np.array([estimate_coefficients(s.estimate) for s in self.scenarios]).T
        self.noise = self._noise()
        # The slip model: heading/speed terms of sigma (None without), true and believed chi.
        self.heading = HeadingBatch.of(s.slip_heading for s in self.scenarios)
        self.icr_expansion = np.array([s.true_icr_expansion for s in self.scenarios])
        self.icr_expansion_est = np.array([s.believed_icr_expansion for s in self.scenarios])

    def _reference_tables(self):
        # One table per distinct trajectory, gathered per step.
        keys, tables = {}, []
        self._ref_index = np.empty(self.n, dtype=int)
        for j, s in enumerate(self.scenarios):
            reference = s.reference  # the trajectory, or its planned reference (trajectory.speed_plan / plan)
            key = json.dumps(reference.params(), sort_keys=True)
            if key not in keys:
                keys[key] = len(tables)
                tables.append(reference.reference(self.t))
            self._ref_index[j] = keys[key]
        self._tables = np.stack(tables)  # (U, n_t, 5)

    def _noise(self):
        sims = [s.simulation for s in self.scenarios]
        if not any(m.noise_std > 0 or m.heading_noise_std > 0 or math.isfinite(m.outlier.time) for m in sims):
            return None
        noise = np.zeros((self.n_steps + 1, 3, self.n))
        for j, m in enumerate(sims):
            if m.noise_std > 0 or m.heading_noise_std > 0:  # heading std defaults to noise_std (rad)
                rng = np.random.default_rng(m.seed)
                noise[:, :, j] = np.array([m.noise_std, m.noise_std, m.heading_noise_std]) * \
                    rng.standard_normal((self.n_steps + 1, 3))
            if math.isfinite(m.outlier.time):  # one displaced measurement: the first tick at or after it
                k = int(math.ceil(m.outlier.time / self.period - 1e-9))
                if k <= self.n_steps:
                    noise[k, :2, j] += (m.outlier.dx, m.outlier.dy)
        return noise

    def reference(self, k):
        """Reference at tick k, shape (5, N)."""
        if len(self._tables) == 1:
            return np.broadcast_to(self._tables[0, k][:, None], (5, self.n))
        return self._tables[self._ref_index, k].T

    def reference_table(self, run):
        """Reference of one run at every tick, shape (n_steps + 1, 5)."""
        return self._tables[self._ref_index[run]]

    def true_slip(self, t):
        """True (sigma, i_L, i_R) at time t, each of shape (N,): the profiles plus a ground's sigma_0, i_0."""
        return tuple(b(t) + off for b, off in zip(self._true, self._offset))

    def estimate(self, k):
        """The controller's (sigma, i_L, i_R) at tick k, each of shape (N,)."""
        s, il, ir = self.true_slip(self.t[k])
        a_s, b_s, a_i, b_i = self._coef
        return (np.broadcast_to(a_s * s + b_s, (self.n,)), np.broadcast_to(a_i * il + b_i, (self.n,)),
                np.broadcast_to(a_i * ir + b_i, (self.n,)))

    @property
    def sigma_scale(self):
        """Weight of the heading terms in the controller's sigma per run, shape (N,): ``a`` of the
        sigma estimate, 0 where ``estimate.heading_terms`` is false."""
        believes = np.array([s.estimate.heading_terms for s in self.scenarios], dtype=float)
        return np.broadcast_to(self._coef[0], (self.n,)) * believes

    def heading_belief(self, k, measured_theta):
        """The heading/speed share of the controller's sigma at tick k, shape (N,) (0 without terms).

        ``a`` times the heading terms at the measured heading and the reference speed v_d(t_k).
        """
        if self.heading is None:
            return np.zeros(self.n)
        return self.sigma_scale * self.heading(measured_theta, self.reference(k)[3])

    def estimate_table(self, run):
        """The controller's (sigma, i_L, i_R) of one run at every tick, shape (n_steps + 1, 3)."""
        if self.constant_slip:  # the same row at every tick: evaluated once
            return np.array([[c[run] for c in self.estimate(0)]] * (self.n_steps + 1))
        return np.array([[c[run] for c in self.estimate(k)] for k in range(self.n_steps + 1)])

    def noise_table(self, run):
        """Pose noise of one run at every tick, shape (n_steps + 1, 3)."""
        return np.zeros((self.n_steps + 1, 3)) if self.noise is None else self.noise[:, :, run]

    def node_slip(self, t0):
        """True slip at the RK4 nodes of the period starting at ``t0``: a function j -> (sigma, i_L, i_R)."""
        if self.constant_slip:
            value = self.true_slip(0.0)
            return lambda j: value
        offsets = node_offsets(self.period, self.substeps)
        nodes = {}  # a substep's end node is the next one's start: each evaluated once

        def at(j):
            if j not in nodes:
                nodes[j] = self.true_slip(t0 + offsets[j])
            return nodes[j]
        return at

    def slip_nodes(self, run):
        """True slip of one run at every RK4 node of every period, shape (n_steps, 2 substeps + 1, 3)."""
        offsets = node_offsets(self.period, self.substeps)
        out = np.empty((self.n_steps, len(offsets), 3))
        for k in range(self.n_steps):
            for j, dt in enumerate(offsets):
                out[k, j] = [c[run] for c in self.true_slip(self.t[k] + dt)]
        return out
