"""Online estimator of the slip (sigma, i_L, i_R) from the pose and the applied wheel speeds.

The controller sees, once per period T, the pose measured at the period's ends and the wheel
angular speeds (omega_L, omega_R) it held during the period (zero-order hold). On the paper's
model (Eq. 8: v = R_c/2 (omega_R p_R + omega_L p_L), omega = R_c/b_w (omega_R p_R - omega_L p_L)
with p = 1 - i; Eq. 11: X' = v (cos th + sigma sin th), Y' = v (sin th - sigma cos th),
th' = omega) and with v, omega, sigma constant over the period, the exact discretisation is

    dX = v T S (cos th_m + sigma sin th_m),   dY = v T S (sin th_m - sigma cos th_m),
    dth = omega T,   th_m = th_0 + dth/2,   S = sin(dth/2) / (dth/2),

so the displacement rotated into the body frame at the mid-heading th_m is
(forward d_f, lateral-right d_l) = (v T S, sigma v T S). Divided by T this gives three equations
per period, each linear in one group of unknowns:

    y_f = d_f / T         = phi_f . (p_L, p_R),   phi_f = S R_c/2 (omega_L, omega_R)
    y_h = (b_w/2) dth / T = phi_h . (p_L, p_R),   phi_h = R_c/2 (-omega_L, omega_R)
    y_l = d_l / T         = phi_l sigma,          phi_l = S R_c/2 (omega_L p_L + omega_R p_R)

The estimator is a cascade of two recursive least-squares filters with exponential forgetting:
(p_L, p_R) from the forward and heading rows, then sigma from the lateral row whose regressor is
the forward speed *predicted* from the wheel speeds and the current p estimate (a regressor built
from the noisy measured d_f would bias sigma low: errors in variables). Every regressor uses the
measured heading only inside cos/sin/sinc, where pose noise enters at second order.

`period_displacement`, `regression_rows` and `estimator_update` return SymPy expressions; the
numeric reference (`derivations.estimator_numeric`) and the generated C lambdify them.
`estimator_checks` proves what can be proved and states the excitation conditions; the
derivation report renders it.
"""
from functools import cache

import sympy as sp

from .kinematics import global_velocity_slip, wheel_to_body
from .symbols import R_c, b_w, omega_L, omega_p, omega_R, sigma, v_p

# Measured poses at the start (0) and end (1) of the period, and the period length.
X_0, Y_0, theta_0 = sp.symbols("X_0 Y_0 theta_0", real=True)
X_1, Y_1, theta_1 = sp.symbols("X_1 Y_1 theta_1", real=True)
T = sp.Symbol("T", positive=True)
t = sp.Symbol("t", nonnegative=True)
p_L, p_R = sp.symbols("p_L p_R", real=True)  # p = 1 - i, the share of the wheel speed that moves the robot

# Estimator state: sigma and its covariance, (p_L, p_R) and their symmetric covariance.
sigma_hat, P_s = sp.symbols("sigma_hat P_s", real=True)
pL_hat, pR_hat = sp.symbols("pL_hat pR_hat", real=True)
P_11, P_12, P_22 = sp.symbols("P_11 P_12 P_22", real=True)
STATE = (sigma_hat, P_s, pL_hat, pR_hat, P_11, P_12, P_22)
STATE_NAMES = ("sigma", "P_sigma", "p_left", "p_right", "P_11", "P_12", "P_22")

# Parameters (the C struct asmc_estimator_params has the same fields in this order).
lam_s, lam_p = sp.symbols("lambda_sigma lambda_p", positive=True)
v_min, gate_pos, gate_head, cov_max = sp.symbols("v_min gate_position gate_heading cov_max", positive=True)
sigma_max, i_min, i_max = sp.symbols("sigma_max i_min i_max", real=True)
PARAMS = (lam_s, lam_p, v_min, gate_pos, gate_head, cov_max, sigma_max, i_min, i_max)
PARAM_NAMES = ("lambda_sigma", "lambda_p", "v_min", "gate_position", "gate_heading", "cov_max",
               "sigma_max", "i_min", "i_max")

MEASUREMENT = (X_0, Y_0, theta_0, X_1, Y_1, theta_1, omega_L, omega_R, T)
VEHICLE = (R_c, b_w)
UPDATE_ARGS = STATE + MEASUREMENT + VEHICLE + PARAMS
"""Argument order of the lambdified update (numeric reference and generated C)."""

SINC_SERIES_BELOW = sp.Rational(1, 100)
"""|x| below which sinc(x) is its Taylor polynomial (error x^6/5040 < 2e-16): no 0/0."""

OUTPUT_NAMES = STATE_NAMES + ("accepted_p", "accepted_sigma", "outlier")


def sinc(x):
    """sin(x)/x with its value 1 at 0, as a Piecewise both NumPy and CasADi can evaluate."""
    return sp.Piecewise((1 - x ** 2 / 6 + x ** 4 / 120, sp.Abs(x) < SINC_SERIES_BELOW), (sp.sin(x) / x, True))


def period_displacement(v=v_p, omega=omega_p, slip=sigma):
    """(dX, dY, dth) over one period by integrating Eq. 11 with v, omega, sigma held.

    Returns the antiderivative form SymPy integrates to (valid for omega != 0; omega = 0 is the
    limit, which the sinc form covers).
    """
    rate = global_velocity_slip(theta_0 + omega * t, v, omega, slip)
    return tuple(sp.integrate(rate[i], (t, 0, T), conds="none") for i in range(3))


def closed_form_displacement(v=v_p, omega=omega_p, slip=sigma, chord=None):
    """The same displacement in the sinc form (mid-heading, chord factor S).

    ``chord`` replaces S = sin(dth/2) / (dth/2) (e.g. by `sinc`, whose Piecewise has no 0/0 at omega = 0).
    """
    dth = omega * T
    th_m = theta_0 + dth / 2
    S = sp.sin(dth / 2) / (dth / 2) if chord is None else chord
    return (v * T * S * (sp.cos(th_m) + slip * sp.sin(th_m)),
            v * T * S * (sp.sin(th_m) - slip * sp.cos(th_m)), dth)


def measured_quantities():
    """(dth, th_m, S, d_f, d_l) from the two measured poses; dth wrapped to (-pi, pi]."""
    dth = sp.atan2(sp.sin(theta_1 - theta_0), sp.cos(theta_1 - theta_0))
    th_m = theta_0 + dth / 2
    S = sinc(dth / 2)
    dX, dY = X_1 - X_0, Y_1 - Y_0
    d_f = sp.cos(th_m) * dX + sp.sin(th_m) * dY
    d_l = sp.sin(th_m) * dX - sp.cos(th_m) * dY  # body y-axis to the right (Eq. 10)
    return dth, th_m, S, d_f, d_l


def regression_rows(S, d_f, d_l, dth, pl=p_L, pr=p_R):
    """((y_f, phi_f), (y_h, phi_h), (y_l, phi_l)) of one period, rates in m/s.

    phi_f, phi_h multiply (p_L, p_R); phi_l multiplies sigma and is built from ``pl``, ``pr``
    (the true p in the proof, the current estimate in the filter).
    """
    phi_f = sp.Matrix([S * R_c / 2 * omega_L, S * R_c / 2 * omega_R])
    phi_h = sp.Matrix([-R_c / 2 * omega_L, R_c / 2 * omega_R])
    phi_l = S * R_c / 2 * (omega_L * pl + omega_R * pr)
    return (d_f / T, phi_f), (b_w / 2 * dth / T, phi_h), (d_l / T, phi_l)


def _noise_free_substitution():
    """Measured quantities on noise-free data: poses from the exact discretisation (true p, sigma)."""
    v, w = wheel_to_body(omega_L, omega_R, 1 - p_L, 1 - p_R)
    dX, dY, dth = closed_form_displacement(v, w, sigma)
    th_m = theta_0 + dth / 2
    S = sp.sin(dth / 2) / (dth / 2)
    d_f = sp.cos(th_m) * dX + sp.sin(th_m) * dY
    d_l = sp.sin(th_m) * dX - sp.cos(th_m) * dY
    return S, d_f, d_l, dth


def _rls_row(theta, P, phi, y, lam):
    """One scalar RLS step: (theta+, P+) with P+ = (P - P phi phi' P / (lam + phi' P phi)) / lam.

    Written as the outer product of P phi with itself, so P+ is symmetric by construction; the
    denominator is >= lam > 0 for any P >= 0: never a division by zero.
    """
    Pphi = P * phi
    den = lam + (phi.T * Pphi)[0, 0]
    err = y - (phi.T * theta)[0, 0]
    return theta + Pphi * (err / den), (P - Pphi * Pphi.T / den) / lam


def estimator_update():
    """One estimator period as ordered assignments ``[(symbol, expr), ...]`` and the outputs.

    Each ``expr`` uses `UPDATE_ARGS` and the symbols assigned before it, so NumPy and CasADi
    evaluate the stages in order without expanding nested expressions. Steps (every branch a
    Piecewise, so the same expressions run in NumPy and in CasADi's C):

    1. measured dth (wrapped), th_m, S, d_f, d_l from the two poses;
    2. outlier test with the *prior* estimates: |e_f| T or |e_l| T above ``gate_position`` (m),
       the heading residual above ``gate_heading`` (rad), or |dth| > pi/2 in one period;
    3. (p_L, p_R): forward row with forgetting lambda_p, then heading row, applied only if the
       nominal forward speed R_c |omega_L + omega_R| / 2 >= v_min (frozen when standing or
       turning on the spot) and no outlier; covariance scaled down to trace <= cov_max;
       clamped to 1 - i_max <= p <= 1 - i_min;
    4. sigma: scalar RLS on the lateral row with the regressor from the *updated* p, applied
       only if |phi_l| >= v_min and no outlier; P_s <= cov_max; |sigma| <= sigma_max.

    Returns
    -------
    stages : list of (sympy.Symbol, sympy.Expr)
    outputs : list of sympy.Symbol
        (sigma, P_sigma, p_left, p_right, P_11, P_12, P_22, accepted_p, accepted_sigma, outlier).
    """
    stages = []

    def let(name, expr):
        sym = sp.Symbol(name, real=True)
        stages.append((sym, expr))
        return sym

    dth_e, _th_m, S_e, d_f_e, d_l_e = measured_quantities()
    dth = let("dth", dth_e)
    let("th_m", theta_0 + dth / 2)  # a named stage of the generated C
    S = let("S", sinc(dth / 2))
    d_f = let("d_f", d_f_e.subs(dth_e, dth))
    d_l = let("d_l", d_l_e.subs(dth_e, dth))
    (y_f, phi_f), (y_h, phi_h), (y_l, phi_l_prior) = regression_rows(S, d_f, d_l, dth, pL_hat, pR_hat)
    p_hat = sp.Matrix([pL_hat, pR_hat])
    P = sp.Matrix([[P_11, P_12], [P_12, P_22]])
    e_f = (y_f - (phi_f.T * p_hat)[0, 0]) * T
    e_h = (y_h - (phi_h.T * p_hat)[0, 0]) * T * 2 / b_w
    e_l = (y_l - phi_l_prior * sigma_hat) * T
    outlier = let("outlier", sp.Piecewise((1, sp.Or(sp.Abs(e_f) > gate_pos, sp.Abs(e_l) > gate_pos,
                                                    sp.Abs(e_h) > gate_head, sp.Abs(dth) > sp.pi / 2)),
                                          (0, True)))
    moving = R_c * sp.Abs(omega_L + omega_R) / 2 >= v_min
    accept_p = let("accepted_p", sp.Piecewise((1, sp.And(moving, sp.Eq(outlier, 0))), (0, True)))

    p1, P1 = _rls_row(p_hat, P, phi_f, y_f, lam_p)
    p1 = sp.Matrix([let("p1_L", p1[0]), let("p1_R", p1[1])])
    P1 = sp.Matrix([[let("P1_11", P1[0, 0]), let("P1_12", P1[0, 1])], [0, let("P1_22", P1[1, 1])]])
    P1[1, 0] = P1[0, 1]
    p2, P2 = _rls_row(p1, P1, phi_h, y_h, 1)
    trace = let("trace", P2[0, 0] + P2[1, 1])
    shrink = let("shrink", sp.Piecewise((cov_max / trace, trace > cov_max), (1, True)))
    p_lo, p_hi = 1 - i_max, 1 - i_min
    new_p = [let(n, sp.Piecewise((sp.Min(sp.Max(p2[j], p_lo), p_hi), sp.Eq(accept_p, 1)), (p_hat[j], True)))
             for j, n in enumerate(("new_pL", "new_pR"))]
    new_P = [let(n, sp.Piecewise((shrink * P2[a, b], sp.Eq(accept_p, 1)), (P[a, b], True)))
             for n, (a, b) in zip(("new_P11", "new_P12", "new_P22"), ((0, 0), (0, 1), (1, 1)))]

    phi_l = let("phi_l", regression_rows(S, d_f, d_l, dth, new_p[0], new_p[1])[2][1])
    accept_s = let("accepted_sigma", sp.Piecewise((1, sp.And(sp.Abs(phi_l) >= v_min, sp.Eq(outlier, 0))),
                                                  (0, True)))
    den = let("den_s", lam_s + phi_l ** 2 * P_s)
    s_upd = sigma_hat + P_s * phi_l * (y_l - phi_l * sigma_hat) / den
    new_sigma = let("new_sigma", sp.Piecewise((sp.Min(sp.Max(s_upd, -sigma_max), sigma_max),
                                               sp.Eq(accept_s, 1)), (sigma_hat, True)))
    new_Ps = let("new_Ps", sp.Piecewise((sp.Min(P_s / den, cov_max), sp.Eq(accept_s, 1)), (P_s, True)))
    return stages, [new_sigma, new_Ps, new_p[0], new_p[1], *new_P, accept_p, accept_s, outlier]


@cache
def estimator_checks():
    """What is proved about the estimator, and the conditions that cannot be proved away (computed once
    per process: the report's table and its checks.json entry share it; do not modify the result).

    Returns
    -------
    dict
        ``name -> {"status": "proved" | "stated", "claim": str, "expression": sympy.Expr}``;
        for a proved entry ``expression`` is the residual that simplifies to 0.
    """
    out = {}
    v, w = sp.symbols("v_p omega_p", real=True)
    exact = period_displacement(v, w, sigma)
    closed = closed_form_displacement(v, w, sigma)
    res = [sp.simplify(sp.expand_trig(sp.expand(a - b))) for a, b in zip(exact, closed)]
    out["exact_discretisation"] = {
        "status": "proved" if all(r == 0 for r in res) else "failed",
        "claim": "integrating Eq. 11 over one period with v, omega, sigma held gives the sinc form "
                 "(dX, dY) = v T S (cos th_m + sigma sin th_m, sin th_m - sigma cos th_m), dth = omega T",
        "expression": sp.Matrix(res)}
    th_m = theta_0 + w * T / 2
    d_f = sp.cos(th_m) * closed[0] + sp.sin(th_m) * closed[1]
    d_l = sp.sin(th_m) * closed[0] - sp.cos(th_m) * closed[1]
    S = sp.sin(w * T / 2) / (w * T / 2)
    body = [sp.simplify(d_f - v * T * S), sp.simplify(d_l - sigma * v * T * S)]
    out["body_frame_displacement"] = {
        "status": "proved" if all(r == 0 for r in body) else "failed",
        "claim": "rotated by the mid-heading the displacement is (v T S, sigma v T S): forward and "
                 "lateral parts separate, the lateral one is sigma times the forward one",
        "expression": sp.Matrix(body)}
    S_, d_f_, d_l_, dth_ = _noise_free_substitution()
    rows = regression_rows(S_, d_f_, d_l_, dth_)
    resid = [sp.simplify(rows[0][0] - (rows[0][1].T * sp.Matrix([p_L, p_R]))[0, 0]),
             sp.simplify(rows[1][0] - (rows[1][1].T * sp.Matrix([p_L, p_R]))[0, 0]),
             sp.simplify(rows[2][0] - rows[2][1] * sigma)]
    out["regressor_unbiased"] = {
        "status": "proved" if all(r == 0 for r in resid) else "failed",
        "claim": "on noise-free data (poses from the exact discretisation, ZOH wheel speeds, Eq. 8 with "
                 "p = 1 - i) every regression residual is identically zero at the true (p_L, p_R, sigma), "
                 "for any heading, period and turn rate: the least-squares estimate is unbiased, with "
                 "no chord bias on flat ground",
        "expression": sp.Matrix(resid)}
    # The naive alternative: rotate by the start heading and ignore S.
    naive = sp.simplify((sp.sin(theta_0) * closed[0] - sp.cos(theta_0) * closed[1]) /
                        (sp.cos(theta_0) * closed[0] + sp.sin(theta_0) * closed[1])).subs(sigma, 0)
    out["chord_bias_of_start_heading"] = {
        "status": "proved" if sp.simplify(naive + sp.tan(w * T / 2)) == 0 else "failed",
        "claim": "rotating by the start heading instead of the mid-heading, a robot that does not slip "
                 "shows the lateral/forward ratio -tan(omega T / 2) (0.005 at omega = 1 rad/s, 100 Hz): "
                 "the bias the mid-heading removes",
        "expression": sp.simplify(naive + sp.tan(w * T / 2))}
    S_sym = sp.Symbol("S", positive=True)
    sym_rows = regression_rows(S_sym, 0, 0, 0)
    det = sp.factor(sp.Matrix.hstack(sym_rows[0][1], sym_rows[1][1]).T.det())
    out["excitation_longitudinal"] = {
        "status": "stated",
        "claim": "one period's forward and heading rows determine (p_L, p_R) iff their determinant "
                 f"{sp.sstr(det)} is non-zero: both wheels must turn (S > 0 for abs(dth) < 2 pi). With a "
                 "known track width no turning is needed; an unknown effective track width (skid-steer) "
                 "is separable from p only with varying curvature. Updates freeze below "
                 "R_c abs(omega_L + omega_R) / 2 < v_min (standing still, turning on the spot)",
        "expression": det}
    out["excitation_lateral"] = {
        "status": "stated",
        "claim": "sigma is observable iff phi_l = S R_c/2 (omega_L p_L + omega_R p_R) = S v != 0: the robot "
                 "must move forward; standing still or spinning on the spot it is unobservable, and the "
                 "filter freezes (no forgetting, estimate and covariance kept) while abs(phi_l) < v_min. With "
                 "forgetting lambda the estimate follows a varying sigma with a lag of about "
                 "T / (1 - lambda) and a noise gain of about (1 - lambda)",
        "expression": sym_rows[2][1]}
    return out


def report_entries(checks=None):
    """The checks as the ``slip_estimator`` entry of checks.json (strings only)."""
    checks = estimator_checks() if checks is None else checks
    out = {k: {"status": v["status"], "claim": v["claim"], "expression": sp.sstr(v["expression"])}
           for k, v in checks.items()}
    out["method"] = ("cascaded recursive least squares with exponential forgetting: (p_L, p_R) from the "
                     "forward and heading rows, then sigma from the lateral row; outlier gate, freeze when "
                     "unobservable, covariance bound, clamps")
    return out


def report_lines(checks=None):
    """The report.md section on the online estimator (Markdown lines)."""
    checks = estimator_checks() if checks is None else checks
    dX, dY, dth = closed_form_displacement()
    _, _th_m, _S, d_f, d_l = measured_quantities()
    S_sym = sp.Symbol("S", positive=True)
    rows = regression_rows(S_sym, sp.Symbol("d_f"), sp.Symbol("d_l"), sp.Symbol(r"\Delta\theta"))
    L = ["## Online slip estimation (`derivations/slip_estimator.py`)\n",
         "Each control period $T$ the estimator gets the pose measured at both ends and the wheel speeds "
         "held in between (ZOH). Integrating Eq. 11 with Eq. 8 over the period ($v$, $\\omega$, $\\sigma$ "
         "constant) gives the exact discretisation, with $\\theta_m = \\theta_0 + \\omega T/2$ and "
         "$S = \\sin(\\omega T/2)/(\\omega T/2)$:\n",
         f"$$\n\\Delta X = {sp.latex(dX)}, \\quad \\Delta Y = {sp.latex(dY)}, "
         f"\\quad \\Delta\\theta = {sp.latex(dth)}\n$$\n",
         "From the measured poses: $\\Delta\\theta$ wrapped to $(-\\pi, \\pi]$, $\\theta_m = \\theta_0 + "
         "\\Delta\\theta/2$, $S = \\operatorname{sinc}(\\Delta\\theta/2)$ and the displacement rotated by "
         f"$\\theta_m$: $d_f = {sp.latex(d_f)}$, $d_l = {sp.latex(d_l)}$. With $p = 1 - i$ the three rows "
         "(m/s) are linear in their unknowns:\n",
         f"$$\n\\frac{{d_f}}{{T}} = {sp.latex(rows[0][1].T)} \\begin{{pmatrix}}p_L\\\\p_R\\end{{pmatrix}}, \\quad "
         f"\\frac{{b_w \\Delta\\theta}}{{2T}} = {sp.latex(rows[1][1].T)} \\begin{{pmatrix}}p_L\\\\p_R\\end{{pmatrix}}, "
         f"\\quad \\frac{{d_l}}{{T}} = {sp.latex(rows[2][1])}\\,\\sigma\n$$\n",
         "Method: recursive least squares with exponential forgetting, cascaded: $(p_L, p_R)$ from the first "
         "two rows (forgetting $\\lambda_p$), then $\\sigma$ from the third with the regressor built from the "
         "wheel speeds and the updated $\\hat p$ (a regressor from the measured $d_f$ would bias $\\sigma$ "
         "low under pose noise: errors in variables). Least squares rather than a Lyapunov adaptive law "
         "because the rows are exact on the sampled model (no chord bias, no dependence on the tracking "
         "error) and the lateral row telescopes position noise; rather than an EKF because every row is "
         "linear, so RLS is the exact Kalman update for a random-walk parameter model without "
         "linearisation. Robustness: a period is an outlier (not used) if a position residual exceeds "
         "`gate_position` or the heading residual `gate_heading` or $|\\Delta\\theta| > \\pi/2$; updates freeze "
         "(no forgetting) below `v_min`; covariances are bounded by `cov_max`; "
         "$|\\hat\\sigma| \\le$ `sigma_max`, `i_min` $\\le \\hat i \\le$ `i_max`.\n",
         "| check | status | claim | expression (0 when proved) |", "|---|---|---|---|"]
    for key, v in checks.items():
        L.append(f"| `{key}` | {v['status']} | {v['claim']} | ${sp.latex(v['expression'])}$ |")
    L.append("")
    return L
