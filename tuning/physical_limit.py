"""The physical limit of any tracking law: the minimum time in which the vehicle can meet its reference.

A minimum-time optimal control problem (CasADi ``Opti`` + IPOPT, direct multiple shooting, free
final time T): from the scenario's start pose, with wheel surface speeds R_c |omega| bounded by
the vehicle's limit, reach the reference *where the reference is at time T*, either the exact
pose (X_d, Y_d, theta_d modulo 2 pi) or the position only. The plant is the derivation's
kinematics (Eq. 8, then Eq. 11) through `derivations.to_casadi.plant_casadi`, optionally with a
constant slip (sigma, i_L, i_R). No control law enters: every law's settling time is bounded
below by this time, so a settle time divided by it says how far the law structure is from
what the vehicle can do.

``python -m tuning.physical_limit SCENARIO.toml [--mode pose|position|both] [--slip]`` prints it.
"""
import argparse
import math
import sys
from dataclasses import dataclass

import numpy as np

from common.cli import run
from common.errors import UserError

MODES = ("pose", "position")


@dataclass(frozen=True)
class Intercept:
    """A minimum-time intercept.

    Attributes
    ----------
    time : float
        Minimum time T (s).
    mode : str
        ``"pose"`` or ``"position"``.
    slip : tuple of float
        Constant (sigma, i_L, i_R) used in the plant.
    t : ndarray, shape (N + 1,)
        Shooting-node times.
    states : ndarray, shape (N + 1, 3)
        (X, Y, theta) at the nodes.
    wheels : ndarray, shape (N, 2)
        Wheel surface speeds (u_L, u_R) in m/s held over each interval.
    reference : ndarray, shape (5,)
        The reference (X_d, Y_d, theta_d, v_d, omega_d) at T.
    status : str
        IPOPT's return status of the best start.
    """

    time: float
    mode: str
    slip: tuple
    t: np.ndarray
    states: np.ndarray
    wheels: np.ndarray
    reference: np.ndarray
    status: str


def _reference_interpolant(trajectory, horizon, step=1e-3):
    """Cubic B-spline of the reference components (X_d, Y_d, theta_d) on [0, horizon] (CasADi)."""
    import casadi as ca

    n = int(math.ceil(horizon / step)) + 1
    grid = np.linspace(0.0, horizon, n)
    ref = trajectory.reference(grid)  # heading unwrapped along the grid
    return [ca.interpolant(f"ref{i}", "bspline", [grid], ref[:, i]) for i in range(3)], ref


def minimum_time(start, trajectory, wheel_radius, track_width, wheel_speed_limit, slip=(0.0, 0.0, 0.0),
                 mode="pose", intervals=60, substeps=4, horizon=10.0, guesses=(0.4, 0.8, 1.5)):
    """Minimum time to reach the reference from ``start`` within the wheel surface-speed limit.

    Parameters
    ----------
    start : sequence of 3 floats
        Initial (X, Y, theta) in m, m, rad.
    trajectory : verify.sim.trajectories.Trajectory
        The reference; it is met where it is at the final time.
    wheel_radius, track_width : float
        R_c and b_w (m).
    wheel_speed_limit : float
        Largest wheel surface speed (m/s); must be finite.
    slip : tuple of 3 floats
        Constant true (sigma, i_L, i_R) of the plant (Eqs. 8, 11).
    mode : {"pose", "position"}
        Meet the full pose (heading modulo 2 pi) or the position only.
    intervals : int
        Shooting intervals (piecewise-constant wheel speeds, equal length T / intervals).
    substeps : int
        RK4 steps per interval.
    horizon : float
        Largest final time considered (s).
    guesses : sequence of float
        Initial guesses of T; the best converged solution is kept.

    Returns
    -------
    Intercept

    Examples
    --------
    >>> from verify.sim.trajectories import Circle
    >>> r = minimum_time((0.5, 0.5, math.pi / 4), Circle(), 0.3, 1.0, 2.5, mode="position", intervals=20)
    >>> 0.3 < r.time < 0.45
    True
    """
    import casadi as ca

    from derivations.to_casadi import plant_casadi
    from verify.sim.plant import rk4

    if mode not in MODES:
        raise UserError(f"mode {mode!r}: choose one of {', '.join(MODES)}")
    if not (math.isfinite(wheel_speed_limit) and wheel_speed_limit > 0):
        raise UserError(f"wheel_speed_limit {wheel_speed_limit!r}: the minimum time needs a finite limit > 0")
    if intervals < 2 or substeps < 1:
        raise UserError("intervals must be >= 2 and substeps >= 1")
    plant = plant_casadi()
    refs, _ = _reference_interpolant(trajectory, horizon)
    geometry = ca.DM([wheel_radius, track_width])
    slip_dm = ca.DM(list(slip))
    x0 = np.asarray(start, dtype=float)
    best = None
    for guess in guesses:
        opti = ca.Opti()
        X = opti.variable(3, intervals + 1)
        U = opti.variable(2, intervals)
        T = opti.variable()
        opti.minimize(T)
        h = T / intervals / substeps
        opti.subject_to(X[:, 0] == x0)
        for k in range(intervals):
            w = U[:, k] / wheel_radius
            x = rk4(lambda state, slip, w=w: plant(state, w, slip, geometry), X[:, k], lambda j: slip_dm, h, substeps)
            opti.subject_to(X[:, k + 1] == x)
        opti.subject_to(opti.bounded(-wheel_speed_limit, ca.vec(U), wheel_speed_limit))
        opti.subject_to(opti.bounded(1e-3, T, horizon))
        opti.subject_to(X[0, -1] == refs[0](T))
        opti.subject_to(X[1, -1] == refs[1](T))
        if mode == "pose":
            dtheta = X[2, -1] - refs[2](T)
            opti.subject_to(ca.sin(dtheta) == 0)
            opti.subject_to(ca.cos(dtheta) >= 0)
        # Guess: straight-line states towards the reference at the guessed time, both wheels at the mean speed.
        end = trajectory.reference(np.array([0.0, guess]))[-1]
        dth = math.atan2(math.sin(end[2] - x0[2]), math.cos(end[2] - x0[2]))
        f = np.linspace(0, 1, intervals + 1)
        opti.set_initial(X, np.vstack([x0[0] + f * (end[0] - x0[0]), x0[1] + f * (end[1] - x0[1]),
                                       x0[2] + f * dth]))
        speed = min(math.hypot(end[0] - x0[0], end[1] - x0[1]) / guess, wheel_speed_limit)
        opti.set_initial(U, speed)
        opti.set_initial(T, guess)
        opti.solver("ipopt", {"print_time": False, "ipopt.print_level": 0, "ipopt.sb": "yes",
                              "error_on_fail": False}, {"max_iter": 500, "tol": 1e-9})
        try:
            sol = opti.solve_limited()
        except RuntimeError:  # an evaluation error at a trial point
            continue
        status = opti.stats()["return_status"]
        if status not in ("Solve_Succeeded", "Solved_To_Acceptable_Level"):
            continue
        t_f = float(sol.value(T))
        if best is None or t_f < best[0]:
            best = (t_f, np.array(sol.value(X)).T, np.array(sol.value(U)).reshape(2, -1).T, status)
    if best is None:
        raise UserError(f"minimum-time {mode} intercept: IPOPT found no feasible solution within {horizon:g} s")
    t_f, states, wheels, status = best
    return Intercept(t_f, mode, tuple(float(s) for s in slip), np.linspace(0.0, t_f, intervals + 1), states,
                     wheels, trajectory.reference(np.array([0.0, t_f]))[-1], status)


def scenario_slip(scenario):
    """The scenario's true slip (sigma, i_L, i_R) if it is constant; `UserError` otherwise."""
    from verify.sim.slip_profiles import ProfileBatch

    out = []
    for name in ("sigma", "i_L", "i_R"):
        batch = ProfileBatch([scenario.slip[name]], scenario.duration)
        if not batch.constant:
            raise UserError(f"scenario {scenario.name}: slip.{name} is not constant; the minimum-time "
                            "intercept takes constant slip only")
        out.append(float(np.asarray(batch(0.0)).ravel()[0]))
    return tuple(out)


def scenario_minimum_time(scenario, mode="pose", with_slip=False, **options):
    """`minimum_time` for a `verify.sim.scenario.Scenario`: its start, reference and vehicle.

    ``with_slip``: use the scenario's (constant) true slip; otherwise no slip.

    Examples
    --------
    >>> from verify.sim.scenario import load_scenario
    >>> s = load_scenario("tuning/scenarios/targets/paper_circle_noslip.toml")
    >>> round(scenario_minimum_time(s, "position", intervals=20).time, 2)
    0.39
    """
    v = scenario.vehicle
    slip = scenario_slip(scenario) if with_slip else (0.0, 0.0, 0.0)
    options.setdefault("horizon", min(scenario.duration, 10.0))
    return minimum_time(scenario.initial_pose, scenario.reference, v.wheel_radius, v.track_width,
                        v.wheel_speed_limit, slip, mode, **options)


def main(argv=None):
    from verify.sim.scenario import load_scenario

    p = argparse.ArgumentParser(prog="python -m tuning.physical_limit", description=__doc__.splitlines()[0])
    p.add_argument("scenario", help="scenario TOML file (start, reference, vehicle)")
    p.add_argument("--mode", choices=("pose", "position", "both"), default="both")
    p.add_argument("--slip", action="store_true", help="use the scenario's constant true slip")
    p.add_argument("--intervals", type=int, default=60, help="shooting intervals (default 60)")
    args = p.parse_args(argv)
    s = load_scenario(args.scenario)
    for mode in (MODES if args.mode == "both" else (args.mode,)):
        r = scenario_minimum_time(s, mode, args.slip, intervals=args.intervals)
        print(f"{s.name}: minimum time to the {mode}: {r.time:.4f} s (peak wheel "
              f"{np.max(np.abs(r.wheels)):.3g} m/s, slip sigma={r.slip[0]:.4g}, i_L={r.slip[1]:.4g}, "
              f"i_R={r.slip[2]:.4g})")
    return 0


if __name__ == "__main__":
    sys.exit(run(main))
