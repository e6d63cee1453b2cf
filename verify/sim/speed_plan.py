"""Minimum-time speed profile along a fixed path (convex, cvxpy + Clarabel): a reference the robot
can physically follow.

`plan_scenario` plans the path a scenario's trajectory covers (`verify.sim.speed_path`) on the
scenario's vehicle and ground with the `verify.sim.plan_settings.PlanSettings`; the plan's table
``t, s, x, y, theta, v, omega`` (s, m, m, m, rad, m/s, rad/s), one row per path point, is what
``python -m tuning.speed_plan`` writes and `verify.sim.planned_reference.PlannedReference` runs as a
reference (a scenario's ``trajectory.speed_plan`` or ``[trajectory.plan]``).

The model (a point mass on the slope plane; Verscheure et al., IEEE TAC 2009; Lipp & Boyd,
Int. J. Control 2014). Symbols, per path point i = 0 .. N-1 at arc length s_i:

* b_i = v_i^2 (m^2/s^2) and, per segment [s_i, s_i+1], the tangential acceleration a_i (m/s^2),
  b_i+1 - b_i = 2 a_i (s_i+1 - s_i) (constant acceleration on a segment);
* T_i = (cos theta_i, sin theta_i), N_i = (-sin theta_i, cos theta_i): path tangent and left
  normal in the slope plane; kappa_i the signed curvature (> 0 turning left);
* g_par = g sin(phi) (cos psi, sin psi): gravity in the slope plane, phi = ``ground.slope_deg``,
  psi = ``ground.downhill_deg`` (the fall line), g = 9.81 m/s^2; mu = ``ground.friction``;
* b_w = ``vehicle.track_width`` (t in the rollover bound), h = ``vehicle.com_height``,
  V_max = ``vehicle.wheel_speed_limit``; chi the effective-track scale, rho the share of V_max
  the plan may use (1: all of it; below 1 leaves the feedback law headroom), eta the
  friction-use fraction, LTR_max, A the drive's acceleration limit at rest and k its growth with
  speed (``accel_per_speed``, 1/s; 0 by default), v_nom,i the path's nominal speed and v_0 the start
  speed (`PlanSettings`).

Constraints, at every point i (the acceleration terms for both segments that meet there):

1. wheel:    v_i |1 +- kappa_i chi b_w / 2| <= rho V_max                   (b_i bounded: linear)
2. friction: || a T_i + b_i kappa_i N_i - g_par || <= eta mu g cos(phi),  a = a_i-1 and a_i (SOC)
3. rollover: |(b_i kappa_i N_i - g_par) . N_i| = |b_i kappa_i - g_par . N_i|
             <= LTR_max (b_w / 2 h) g cos(phi)                           (linear)
4. drive:    |a_i| <= A + k min(v_i, v_i+1)                 (linear in a_i and c_i, c_i+1; below)
5. speed:    v_i <= v_nom,i;  v_0 = the start speed (free if none is given)

Objective: the traversal time sum_i 2 ds_i / (sqrt(b_i) + sqrt(b_i+1)) (exact for constant
acceleration on a segment), convex with c_i <= sqrt(b_i) (c_i^2 <= b_i, a second-order cone) and
2 ds_i inv_pos(c_i + c_i+1). The table's t is that sum, omega_i = kappa_i v_i. Limit 4 with k > 0 is
a_i <= A + k c_j and -a_i <= A + k c_j for j = i, i+1 (convex; c_j = v_j at the optimum, which wants
every c_j as large as b_j allows).

The drive limit's growth with speed is a low-speed traction limit: a tyre that creeps at a speed
proportional to its force (MuJoCo's soft contacts in `verify.physics`: about 0.031 s x a, in m/s,
on the 15 deg standing start, `verify.physics.speed_plan_study`) has a longitudinal slip ratio
creep / v, which a fixed acceleration drives up as v falls; a <= A + k v keeps it near
0.031 (A / v + k). A real tyre's slip ratio grows with its force rather than with force / v: k = 0
and A = the drive's limit.

Not in the model: the longitudinal slip i itself (a wheel's rim turns faster than its ground speed),
load transfer between the sides beyond the rollover bound (a per-side friction circle
mu N_side, N_side = m g cos(phi) (1/2 -+ h tan(phi) / b_w), is the point-mass circle when the sides
share the force in proportion to their loads) and the rate of change of curvature (the wheels' own
acceleration).
"""
import math
import time
import warnings
from dataclasses import dataclass, field, replace

import cvxpy as cp
import numpy as np

from common.errors import UserError
from common.files import write_csv

from .plan_settings import PlanSettings
from .planned_reference import PLAN_COLUMNS
from .plant import DEFAULT_VEHICLE, GRAVITY
from .scenario_tables import Ground
from .speed_path import PlanPath, path_from_trajectory

__all__ = ["LIMITS", "PlanPath", "PlanSettings", "SpeedPlan", "margins", "plan_scenario", "plan_speed",
           "point_mass_ltr", "pointwise_caps", "scenario_settings", "write_plan"]

FLAT = Ground()
"""The default ground: flat, friction 0.8."""
DEFAULTS = PlanSettings()
"""The default settings (`verify.sim.plan_settings`)."""
LIMITS = ("wheel", "friction", "rollover", "drive", "speed")
VERBOSE = False
"""True: Clarabel prints its iterations (diagnosis)."""
FEASIBILITY_TOL = 1e-7
"""Largest excess over any limit (in its units) a returned plan may have."""
ACTIVE_TOL = 1e-5
"""A limit is active where its margin is within this fraction of (1 + the bound)."""


@dataclass(frozen=True)
class SpeedPlan:
    """A solved plan: per point v (m/s), t (s), omega (rad/s); per segment a (m/s^2); ``time`` the
    traversal time (s); ``active[name]`` and ``margin[name]`` per point for each of `LIMITS`."""

    path: PlanPath
    v: np.ndarray
    a: np.ndarray
    t: np.ndarray
    time: float
    active: dict
    margin: dict
    settings: PlanSettings
    solve_seconds: float
    nominal_time: float = field(default=math.nan)

    @property
    def omega(self):
        """Turn rate at each point, kappa v (rad/s)."""
        return self.path.kappa * self.v

    def columns(self):
        """The table columns in `PLAN_COLUMNS` order."""
        p = self.path
        return (self.t, p.s, p.x, p.y, p.theta, self.v, self.omega)

    def active_text(self, limit):
        """Where ``limit`` is active, as s ranges (``s 0-3.1 m, 10.2-12.4 m``), or ``-``."""
        idx = np.flatnonzero(self.active[limit])
        if idx.size == 0:
            return "-"
        runs = np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1)
        s = self.path.s
        parts = [f"{s[r[0]]:.3g}" if r.size == 1 else f"{s[r[0]]:.3g}-{s[r[-1]]:.3g}" for r in runs[:4]]
        more = f" (+{len(runs) - 4} more)" if len(runs) > 4 else ""
        return f"s {', '.join(parts)} m{more} ({100 * idx.size / s.size:.0f} % of points)"


def _terms(path, vehicle, ground, settings):
    """Per-point constants: gravity along T and N, friction and rollover bounds, wheel factor."""
    phi, psi = math.radians(ground.slope_deg), math.radians(ground.downhill_deg)
    g_par = GRAVITY * math.sin(phi) * np.array([math.cos(psi), math.sin(psi)])
    c, s = np.cos(path.theta), np.sin(path.theta)
    g_t, g_n = g_par[0] * c + g_par[1] * s, -g_par[0] * s + g_par[1] * c
    friction = settings.eta * ground.friction * GRAVITY * math.cos(phi)
    rollover = settings.ltr_max * vehicle.track_width / (2 * vehicle.com_height) * GRAVITY * math.cos(phi)
    chi = 1.0 if settings.chi is None else settings.chi
    wheel = 1 + np.abs(path.kappa) * chi * vehicle.track_width / 2  # max |1 +- kappa chi b / 2|
    return g_t, g_n, friction, rollover, wheel, float(np.hypot(*g_par))


def pointwise_caps(path, vehicle=DEFAULT_VEHICLE, ground=FLAT, settings=DEFAULTS, terms=None):
    """The speed (m/s) each limit allows at each point on its own, at zero acceleration: ``speed``
    (v_nom), ``wheel`` (limit 1), ``rollover`` (limit 3) and ``friction`` (limit 2, lateral share)."""
    g_t, g_n, friction, rollover, wheel, _ = terms or _terms(path, vehicle, ground, settings)
    k = np.abs(path.kappa)
    with np.errstate(divide="ignore", invalid="ignore"):
        def lateral(bound):  # |b kappa - g_n| <= bound, b >= 0: b <= (bound + sign(kappa) g_n) / |kappa|
            return np.sqrt(np.where(k > 0, np.maximum(bound + np.sign(path.kappa) * g_n, 0.0) / k, np.inf))
        return {"speed": path.v_nom, "wheel": settings.wheel_use * vehicle.wheel_speed_limit / wheel,
                "rollover": lateral(rollover), "friction": lateral(friction)}


def point_mass_ltr(path, vehicle, ground, v):
    """The load-transfer ratio limit 3 bounds, at speeds ``v`` (m/s) along ``path``: the lateral specific force
    |v^2 kappa - g_par . N| over (b_w / 2h) g cos(phi), what a rigid robot's wheels would read (-).

    Examples
    --------
    >>> s = np.linspace(0.0, 1.0, 3)              # a 1 m arc of radius 1 on flat ground at 1 m/s
    >>> path = PlanPath(s, np.sin(s), 1 - np.cos(s), s, np.ones_like(s), np.ones_like(s))
    >>> point_mass_ltr(path, DEFAULT_VEHICLE, FLAT, path.v_nom).round(4).tolist()  # 2 h v^2 kappa / (b g)
    [0.1468, 0.1468, 0.1468]
    """
    _, g_n, _, unit, _, _ = _terms(path, vehicle, ground, DEFAULTS.replaced(ltr_max=1.0))
    return np.abs(v * v * path.kappa - g_n) / unit


def _check_feasible(path, vehicle, ground, settings, terms):
    g_t, g_n, friction, rollover, wheel, g_slope = terms
    if g_slope > friction:
        raise UserError(f"speed plan infeasible: the robot cannot hold the slope at all: tan(slope) = "
                        f"{math.tan(math.radians(abs(ground.slope_deg))):.3f} > eta mu = "
                        f"{settings.eta * ground.friction:.3f} (friction limit)")
    bad = np.flatnonzero(~np.isfinite(path.kappa))
    if bad.size:
        raise UserError(f"speed plan infeasible: wheel limit: the curvature at {path.where(bad[0])} is infinite "
                        f"(the nominal speed is zero inside the path, a turn on the spot); no wheel-speed limit "
                        f"allows it")
    tip = np.flatnonzero(np.abs(g_n) > rollover)
    if tip.size:
        raise UserError(f"speed plan infeasible: rollover limit: standing at {path.where(tip[0])} the slope alone "
                        f"gives a lateral load of {abs(g_n[tip[0]]):.3g} m/s^2 > LTR_max (b/2h) g cos(phi) = "
                        f"{rollover:.3g} m/s^2")
    v0 = settings.start_speed
    if v0 is not None:
        for name, cap in pointwise_caps(path, vehicle, ground, settings, terms).items():
            if v0 > cap[0] + 1e-9:
                raise UserError(f"speed plan infeasible: {name} limit: the start speed {v0:g} m/s exceeds the "
                                f"{cap[0]:.4g} m/s it allows at {path.where(0)}")


def margins(path, vehicle, ground, settings, v, a):
    """Each limit's margin (bound - value; >= 0 where it holds) per point, in its own units."""
    g_t, g_n, friction, rollover, wheel, _ = _terms(path, vehicle, ground, settings)
    lateral = v * v * path.kappa - g_n
    before, after = np.concatenate([[a[0]], a]), np.concatenate([a, [a[-1]]])  # the segments meeting at a point
    force = np.maximum(np.hypot(before - g_t, lateral), np.hypot(after - g_t, lateral))
    drive = _drive_limit(settings, np.minimum(v[:-1], v[1:])) - np.abs(a)  # per segment
    return {"wheel": settings.wheel_use * vehicle.wheel_speed_limit - v * wheel, "friction": friction - force,
            "rollover": rollover - np.abs(lateral),
            "drive": np.minimum(np.concatenate([[drive[0]], drive]), np.concatenate([drive, [drive[-1]]])),
            "speed": path.v_nom - v}


def _drive_limit(settings, v):
    """Limit 4's bound A + k v (m/s^2) at speeds ``v`` (inf without a finite A)."""
    if settings.accel_limit is None or not math.isfinite(settings.accel_limit):
        return np.full_like(v, math.inf)
    return settings.accel_limit + settings.accel_per_speed * v


def plan_speed(path, vehicle=DEFAULT_VEHICLE, ground=FLAT, settings=DEFAULTS):
    """The minimum-time speed profile along ``path`` under the model of this module's docstring.

    Returns
    -------
    SpeedPlan

    Raises
    ------
    UserError
        Infeasible (naming the violated limit and where on the path) or a solver failure.

    Examples
    --------
    >>> s = np.linspace(0.0, 10.0, 101)          # 10 m straight, flat, from rest, nominal 2 m/s
    >>> path = PlanPath(s, s, 0 * s, 0 * s, 0 * s, np.full_like(s, 2.0))
    >>> plan = plan_speed(path, settings=PlanSettings(accel_limit=1.0, start_speed=0.0))
    >>> round(plan.time, 3)                       # 2 s to reach 2 m/s over 2 m, then 8 m at 2 m/s
    6.0
    >>> plan.active_text("drive")
    's 0-2 m (21 % of points)'
    """
    terms = _terms(path, vehicle, ground, settings)
    _check_feasible(path, vehicle, ground, settings, terms)
    g_t, g_n, friction, rollover, wheel, _ = terms
    n, ds = path.s.size, np.diff(path.s)
    started = time.perf_counter()
    v0 = settings.start_speed
    free = n if v0 is None else n - 1  # a given start speed is a constant, not a variable (no empty cone)
    b_free, c_free = cp.Variable(free), cp.Variable(free)
    b = b_free if v0 is None else cp.hstack([v0 * v0, b_free])
    c = c_free if v0 is None else cp.hstack([v0, c_free])
    a = cp.multiply(1 / (2 * ds), b[1:] - b[:-1])
    # Limits 1, 3 and 5 bound b alone (linear in b for a fixed point): one upper bound per point.
    caps = pointwise_caps(path, vehicle, ground, settings, terms)
    cap = np.minimum.reduce([caps[k] for k in ("speed", "wheel", "rollover")]) ** 2
    lateral = cp.multiply(path.kappa, b) - g_n
    cons = [cp.square(c_free) <= b_free, b_free <= cap[n - free:]]
    for end in (slice(0, n - 1), slice(1, n)):  # each segment's acceleration at both of its points
        cons.append(cp.SOC(np.full(n - 1, friction), cp.vstack([a - g_t[end], lateral[end]]), axis=0))
    if settings.accel_limit is not None and math.isfinite(settings.accel_limit):
        for end in (c[:-1], c[1:]):  # at the slower end of each segment
            bound = settings.accel_limit + settings.accel_per_speed * end
            cons += [a <= bound, a >= -bound]
    problem = cp.Problem(cp.Minimize(2 * ds @ cp.inv_pos(c[:-1] + c[1:])), cons)
    try:
        with warnings.catch_warnings():  # an inaccurate solution is checked below, not warned about
            warnings.filterwarnings("ignore", message="Solution may be inaccurate")
            problem.solve(solver=cp.CLARABEL, verbose=VERBOSE)
    except cp.error.SolverError as err:
        raise UserError(f"speed plan: solver failure (Clarabel: {err})") from None
    if problem.status in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE):
        start = "" if v0 is None else f" from the start speed {v0:g} m/s"
        raise UserError(f"speed plan infeasible: no speed profile{start} meets every limit "
                        f"(Clarabel: {problem.status})")
    if problem.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) or b_free.value is None:
        raise UserError(f"speed plan: solver failure (Clarabel status {problem.status})")
    v = np.sqrt(np.maximum(np.atleast_1d(b.value), 0.0))
    acc = np.diff(v * v) / (2 * ds)  # the table's own accelerations (what a check of it recomputes)
    with np.errstate(divide="ignore"):
        t = np.concatenate([[0.0], np.cumsum(2 * ds / (v[:-1] + v[1:]))])
    if not np.isfinite(t[-1]):
        stop = int(np.flatnonzero((v[:-1] + v[1:]) == 0)[0])
        raise UserError(f"speed plan infeasible: the plan stops at {path.where(stop)} (every limit allows only "
                        f"v = 0 there)")
    margin = margins(path, vehicle, ground, settings, v, acc)
    worst = min(LIMITS, key=lambda k: np.min(margin[k]))
    if np.min(margin[worst]) < -FEASIBILITY_TOL:  # Clarabel's "almost solved" is accepted only if it holds
        raise UserError(f"speed plan: solver failure (Clarabel status {problem.status}: the {worst} limit is "
                        f"exceeded by {-np.min(margin[worst]):.2g} at {path.where(int(np.argmin(margin[worst])))})")
    bounds = {"wheel": settings.wheel_use * vehicle.wheel_speed_limit, "friction": friction, "rollover": rollover,
              "drive": math.inf if settings.accel_limit is None else settings.accel_limit, "speed": path.v_nom}
    active = {k: np.isfinite(bounds[k]) & (margin[k] <= ACTIVE_TOL * (1 + np.abs(bounds[k]))) for k in LIMITS}
    return SpeedPlan(path, v, acc, t, float(t[-1]), active, margin, settings, time.perf_counter() - started)


def scenario_settings(scenario, settings=DEFAULTS):
    """``settings`` with the scenario's defaults filled in: chi believed by the controller, the wheel
    ramp as the drive limit, v_0 = 0 for a physics run that starts at rest (otherwise free)."""
    changes = {}
    if settings.chi is None:
        changes["chi"] = scenario.believed_icr_expansion
    if settings.accel_limit is None and math.isfinite(scenario.controller.accel_limit):
        changes["accel_limit"] = scenario.controller.accel_limit
    if settings.start_speed is None and scenario.plant == "physics" and not scenario.physics.rolling_start:
        changes["start_speed"] = 0.0
    return settings.replaced(**changes) if changes else settings


def plan_scenario(scenario, settings=DEFAULTS):
    """The speed plan of a `verify.sim.scenario.Scenario`'s path (the stretch its trajectory covers in
    ``settings.path_duration``, or in the scenario's duration), vehicle and ground."""
    settings = scenario_settings(scenario, settings)
    nominal = settings.path_duration or scenario.duration
    path = path_from_trajectory(scenario.trajectory, nominal, settings.n_points)
    plan = plan_speed(path, scenario.vehicle, scenario.ground, settings)
    return replace(plan, nominal_time=nominal)


def write_plan(plan, path):
    """Write the plan table (`verify.sim.planned_reference.PLAN_COLUMNS`) atomically."""
    write_csv(path, PLAN_COLUMNS, plan.columns())
