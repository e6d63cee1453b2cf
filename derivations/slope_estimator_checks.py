"""What is proved about the slope-model estimator (`derivations.slope_estimator`) and what is stated.

Proved in SymPy (residual 0):

* ``window_exact``: on the model's own data (each period's pose change the exact discretisation
  with (v, v_y, omega) held, `derivations.slope_model.period_displacement`), the running sums of
  rotated per-period predictions give window residuals identically zero at the true coefficients
  (two periods, any speeds, turn rates, headings, period): the incremental, buffer-free window is
  exact, and so the update does not move a true estimate;
* ``lateral_jacobian``: the accumulated lateral Jacobian, rotated at the window's end, is the exact
  derivative of the predicted lateral displacement in the window frame;
* ``reversion_bounded``: the covariance reversion P' = rho^2 P + (1 - rho^2) P0 gives
  P0 - P' = rho^2 (P0 - P) and P' = rho^2 P + (1 - rho^2) P0: a P between 0 and P0 stays there
  (Loewner order), so an unexcited direction's variance never exceeds the prior's;
* ``blend_monotone``: the output blend b' = b + min(1, T/tau)(target - b) moves monotonically to
  its target and stays in [0, 1].
"""
from functools import cache

import sympy as sp

from .slope_estimator import rotated_increment, window_residuals
from .slope_model import period_displacement

T = sp.Symbol("T", positive=True)


def _two_periods():
    """Symbols and the exact poses of a two-period window from (X_s, Y_s, theta_s)."""
    Xs, Ys, th = sp.symbols("X_s Y_s theta_s", real=True)
    v = sp.symbols("v_1 v_2", positive=True)
    vy = sp.symbols("vy_1 vy_2", real=True)
    w = sp.symbols("omega_1 omega_2", real=True)
    theta0 = sp.Symbol("theta_0", real=True)
    pose = [Xs, Ys, th]
    records = []
    for k in range(2):
        dX, dY, dth = (e.subs({theta0: pose[2]}) for e in period_displacement(v[k], vy[k], w[k]))
        dX, dY = (e.subs(sp.Symbol("T", positive=True), T) for e in (dX, dY))
        records.append((w[k] * T, pose[2] - th + w[k] * T / 2))  # (dtheta, mid heading rel. to the start)
        pose = [pose[0] + dX, pose[1] + dY, pose[2] + w[k] * T]
    return (Xs, Ys, th), v, vy, w, records, pose


def check_window_exact():
    (Xs, Ys, th), v, vy, w, records, end = _two_periods()
    px = py = ph = 0
    for k, (dth, mu) in enumerate(records):
        S = sp.sin(dth / 2) / (dth / 2)
        dx, dy = rotated_increment(S, T, mu, v[k], vy[k])
        px, py, ph = px + dx, py + dy, ph + w[k] * T
    turn = sum(d for d, _ in records)
    res = window_residuals(end[0] - Xs, end[1] - Ys, th, turn, px, py, ph)
    return [sp.simplify(sp.expand_trig(sp.expand(r))) for r in res]


def check_lateral_jacobian():
    c = sp.symbols("c_1 c_2", real=True)
    phi = sp.symbols("phi_11 phi_12 phi_21 phi_22", real=True)
    (Xs, Ys, th), v, _, w, records, _ = _two_periods()
    vy = [phi[0] * c[0] + phi[1] * c[1], phi[2] * c[0] + phi[3] * c[1]]
    px = py = 0
    jc, js = [0, 0], [0, 0]
    for k, (dth, mu) in enumerate(records):
        S = sp.sin(dth / 2) / (dth / 2)
        dx, dy = rotated_increment(S, T, mu, v[k], vy[k])
        px, py = px + dx, py + dy
        for j in range(2):
            jc[j] += S * T * phi[2 * k + j] * sp.cos(mu)
            js[j] += S * T * phi[2 * k + j] * sp.sin(mu)
    m = sum(d for d, _ in records) / 2
    p_lat = -px * sp.sin(m) + py * sp.cos(m)
    return [sp.simplify(sp.expand_trig(sp.diff(p_lat, c[j]) - (jc[j] * sp.cos(m) + js[j] * sp.sin(m))))
            for j in range(2)]


def check_reversion():
    rho = sp.Symbol("rho", positive=True)
    P = sp.MatrixSymbol("P", 2, 2).as_explicit()
    P0 = sp.MatrixSymbol("P_0", 2, 2).as_explicit()
    Pr = rho ** 2 * P + (1 - rho ** 2) * P0
    return list(sp.simplify(P0 - Pr - rho ** 2 * (P0 - P))) + list(sp.simplify(Pr - rho ** 2 * P - (1 - rho ** 2) * P0))


def check_blend():
    b, target, a = sp.symbols("b target a", real=True)
    new = b + a * (target - b)  # a = min(1, T/tau) in [0, 1]
    return [sp.simplify((new - target) - (1 - a) * (b - target)), sp.simplify(new - ((1 - a) * b + a * target))]


@cache
def estimator_checks():
    """name -> {"status": "proved"|"stated", "claim": str, "residual": list}, computed once per process (do
    not modify the result)."""
    out = {}
    for key, claim, f in (
            ("window_exact", "on the model's data the buffer-free window (running sums of S T R(mu)(v, v_y), "
             "rotated at the window's end) has zero residuals at the true coefficients: lateral, forward, heading",
             check_window_exact),
            ("lateral_jacobian", "the accumulated lateral Jacobian sum S T phi (cos mu, sin mu) rotated by the "
             "window's half turn is the exact derivative of the predicted lateral displacement",
             check_lateral_jacobian),
            ("reversion_bounded", "P' = rho^2 P + (1 - rho^2) P0: P0 - P' = rho^2 (P0 - P), so 0 <= P <= P0 stays "
             "0 <= P' <= P0 (an unexcited direction never exceeds the prior's variance)", check_reversion),
            ("blend_monotone", "b' - target = (1 - a)(b - target), a = min(1, T/tau) in [0, 1]: the output blend "
             "moves monotonically to its target and stays in [0, 1]", check_blend)):
        res = f()
        out[key] = {"status": "proved" if all(r == 0 for r in res) else "failed", "claim": claim, "residual": res}
    stated = {
        "excitation": "a coefficient is learned only along directions the path excites (the excitation table): a "
                      "contour line gives the sum sigma_0 v - a_s g_y v - a_g g_y c(v) and i_0, a flat circle "
                      "a_c + a_cc|omega| with sigma_0, k_0 + k_w|omega|, i_0; the rest stay at the prior (their "
                      "variance reverts to P0, never beyond)",
        "closed_loop_bias": "the residual's noise is the pose noise at the window's ends; the wheels the law "
                            "computed from the start pose are in the regressor, so a plain Kalman step is biased "
                            "in closed loop. The instruments (instrumental = 2) are the regressors of the wheels "
                            "that give the reference's motion, independent of the noise; the previous-period "
                            "instruments (each record rebuilt from the previous period's wheels, instrumental = 1) "
                            "contain the "
                            "start wheels again and do not remove the bias (tests/test_slope_estimator.py)",
        "instrument_guard": "a block whose J'PZ <= 0 in a window is not updated. The covariance takes the "
                            "regressor's Kalman step (positive semi-definite); the mean the instrument's gain "
                            "P Z / (J'PZ + R), whose fixed point is E[Z r] = 0 (stochastic approximation with "
                            "a positive-definite gain, stable while E[Z J'] is near E[J J'], i.e. while the "
                            "robot tracks). The symmetrised IV step P - sym(K J'P) (instrumental = 1) is not "
                            "positive semi-definite when Z differs from J",
        "bandwidth": "one update per window (0.2 s); excited directions converge in seconds noise-free and tens "
                     "of seconds with 2 mm pose noise, against the law's k2 ~ 5 rad/s",
        "monitor": "the NIS gate is relative to the prior's covariance: a prior from another robot with a narrow "
                   "std is rejected until the monitor's unfit state blends the output back to that prior (physics "
                   "plant: the differential robot with the skid-steer prior stays 99 % unfit)",
        "evaluation_point": "the output is the model at the reference's (v_d, omega_d); evaluated at the applied "
                            "wheels' motion it closes a positive feedback through sigma(omega) (measured: "
                            "unstable on the physics plant)",
    }
    out.update({k: {"status": "stated", "claim": v, "residual": []} for k, v in stated.items()})
    return out
