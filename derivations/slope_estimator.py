"""Online estimator of the coefficients of `derivations.slope_model`.

Three independent linear-Gaussian blocks (lateral: sigma_0, a_s, a_g, a_c, a_x, a_w, a_cc; track:
k_0, k_y, k_w, k_yw; longitudinal: i_0, i_x), each a mean and a covariance, updated once per window
of N periods by a Kalman step in instrumental-variable (IV) form. Per period the estimator gets the
pose measured now, the IMU gravity now, the wheel speeds applied over the period that just ended,
the period length and this period's reference speeds (v_d, omega_d).

Per period (no ring buffer; every window quantity is a running sum)
--------------------------------------------------------------------
1. Body lag: the applied wheels low-passed by tau_b (first order); their mean over the period
   drives the prediction (the body follows its wheels with about 40 ms on the physics plant).
2. The period's record, with the values known at its start (gravity, reference) and the
   current coefficients: i, s, d, v = s(1 - i), kappa at |omega_d| (clamped), omega = (1 - i) kappa d,
   v_y; the measured heading change (wrapped), the mid heading mu relative to the window's start
   heading, S = sinc(dtheta/2). Added to the sums: the predicted displacement S T R(mu)(v, v_y),
   the predicted heading change omega T, the regressors times S T cos(mu), S T sin(mu) (so they can
   be rotated into the window frame at its end), and the instruments' regressors: by default
   (instrumental = 2) those of the wheels that give the reference's motion (v_d, omega_d) under the
   current model, independent of the pose noise the law's wheels react to; (1) rebuilt from the
   previous period's wheels; none (0).
3. At the window's end, in the frame of the window's mid heading: residuals r_lat, r_fwd [m],
   r_head [rad]; Jacobians J and instruments Z; NIS = r^2 / (J'PJ + R) per block; wheelspin when
   |r_fwd| exceeds spin_gate times the wheels' distance. A window is skipped (no update, no
   reversion; state 'frozen') during the first start_hold seconds or when the reference or wheel
   speed is below v_min. Otherwise: the monitor (rejection history; unfit after unfit_windows
   rejections in the last unfit_memory windows or on wheelspin; fit again after refit_windows
   accepted), the covariance's Ornstein-Uhlenbeck reversion P <- rho^2 P + (1 - rho^2) P0,
   rho = exp(-T_w/tau_revert), and on an accepted window outside the unfit state the IV update
   K = P Z/(J'P Z + R), theta += K r, theta within bound_std prior std of the prior (no update of a
   block whose J'P Z <= 0: its instrument does not correlate with the regressor). The covariance takes
   the regressor's Kalman step P -= P J J'P/(J'PJ + R) (positive semi-definite, so the NIS stays a
   variance ratio); with the previous-period instruments (instrumental = 1) the symmetrised IV step
   P -= sym(K J'P).
4. Output: blend b -> 0 (time constant tau_fallback) while unfit, -> 1 (tau_return) otherwise; the
   coefficients prior + b (theta - prior) evaluated at this period's gravity and (v_d, omega_d):
   sigma, i_left = i_right = i, chi, x_eff, clamped.

`estimator_update` returns the ordered assignments (every branch a Piecewise) that the NumPy
reference (`derivations.slope_estimator_numeric`) evaluates and that CasADi/C can evaluate the same
way. `STATE_NAMES` is the future C struct's field order, `PARAM_NAMES` its parameter struct's.
"""
import sympy as sp

from .slip_estimator import X_1, Y_1, sinc, theta_1
from .slope_model import (
    COEFFICIENT_NAMES,
    LATERAL,
    LONGITUDINAL,
    TRACK,
    clamp,
    dot,
    evaluate,
    g_x,
    g_y,
    g_z,
    lateral_regressor,
    longitudinal_regressor,
    track_regressor,
)
from .symbols import R_c, b_w, omega_d, omega_L, omega_R, v_d

T_k = sp.Symbol("dt", real=True)  # this period's length (s); real only: the wrapper checks dt > 0
HISTORY = 8
"""Slots of the rejection history (unfit_memory <= HISTORY)."""
NL, NK, NI = len(LATERAL), len(TRACK), len(LONGITUDINAL)


def _tri(prefix, n):
    return tuple(f"{prefix}_{i}{j}" for i in range(n) for j in range(i, n))


def _vec(prefix, n):
    return tuple(f"{prefix}_{j}" for j in range(n))


COEF_FIELDS = tuple("c_" + n for n in COEFFICIENT_NAMES)
COV_FIELDS = _tri("P_lat", NL) + _tri("P_trk", NK) + _tri("P_lon", NI)
SUM_FIELDS = (("px_win", "py_win", "ph_win", "t_win", "dist_win", "vref_win")
              + _vec("jc_lat", NL) + _vec("js_lat", NL) + _vec("zc_lat", NL) + _vec("zs_lat", NL)
              + _vec("j_trk", NK) + _vec("z_trk", NK)
              + _vec("jc_lon", NI) + _vec("js_lon", NI) + _vec("zc_lon", NI) + _vec("zs_lon", NI))
STATE_NAMES = (COEF_FIELDS + COV_FIELDS
               + ("wf_left", "wf_right", "wz_left", "wz_right")
               + ("x_prev", "y_prev", "theta_prev", "gx_prev", "gy_prev", "vd_prev", "wd_prev", "has_prev")
               + ("n_win", "x_start", "y_start", "theta_start", "turn_win") + SUM_FIELDS
               + ("flag",) + _vec("rej", HISTORY) + ("run_ok", "blend", "time")
               + ("out_sigma", "out_i_left", "out_i_right", "out_chi", "out_x_eff", "ready"))
"""The estimator state (the future C struct's fields, in order). c_*: coefficient means; P_*: upper
triangles of the block covariances; wf: low-passed wheels; wz: the previous record's (instrument 1);
*_prev: the previous call's pose, gravity, reference; window sums; monitor (flag 0 fit, 1 unfit,
2 frozen; rej_j: window j back was rejected); the last good output; ready (a successful init)."""
OUTPUT_NAMES = ("sigma", "i_left", "i_right", "chi", "x_eff")
FLAG_NAMES = ("window_end", "frozen", "accepted", "rejected", "wheelspin", "unfit", "nis_lat", "nis_trk",
              "nis_lon", "r_lat", "r_fwd", "r_head")
SCALAR_PARAMS = ("tau_body", "window", "tau_revert", "nis_gate", "spin_gate", "unfit_windows", "unfit_memory",
                 "refit_windows", "tau_fallback", "tau_return", "v_min", "start_hold", "pos_std", "head_std",
                 "lat_floor", "fwd_floor", "head_floor", "bound_std", "sigma_max", "chi_min", "chi_max", "i_max",
                 "v_floor", "creep_v0", "instrumental", "gravity_tolerance")
PARAM_NAMES = tuple("prior_" + n for n in COEFFICIENT_NAMES) + tuple("std_" + n for n in COEFFICIENT_NAMES) \
    + SCALAR_PARAMS
"""Parameter order (the future C parameter struct): prior means, prior std, then `SCALAR_PARAMS`."""

STATE = tuple(sp.Symbol(n, real=True) for n in STATE_NAMES)
PARAMS = tuple(sp.Symbol(n, real=True) for n in PARAM_NAMES)
MEASUREMENT = (X_1, Y_1, theta_1, g_x, g_y, g_z, omega_L, omega_R, T_k, v_d, omega_d)
VEHICLE = (R_c, b_w)
UPDATE_ARGS = STATE + MEASUREMENT + VEHICLE + PARAMS
"""Argument order of the staged update."""
S_ = dict(zip(STATE_NAMES, STATE))
P_ = dict(zip(PARAM_NAMES, PARAMS))
DIST_MIN = sp.Float(1e-6)  # m: wheel distance floor of the wheelspin ratio


def pw(cond, a, b):
    """Piecewise((a, cond), (b, True))."""
    return sp.Piecewise((a, cond), (b, True))


def is_unfit(flag):
    return sp.And(flag > 0.5, flag < 1.5)


def rotated_increment(S, T, mu, v, vy):
    """(dx, dy) of one period in the window-start frame: S T R(mu) (v, v_y)."""
    return S * T * (v * sp.cos(mu) - vy * sp.sin(mu)), S * T * (v * sp.sin(mu) + vy * sp.cos(mu))


def window_residuals(dX, dY, theta_start, turn, px, py, ph):
    """(r_lat, r_fwd, r_head) in the frame of the window's mid heading theta_start + turn/2."""
    m = turn / 2
    href = theta_start + m
    m_fwd, m_lat = sp.cos(href) * dX + sp.sin(href) * dY, -sp.sin(href) * dX + sp.cos(href) * dY
    p_fwd, p_lat = px * sp.cos(m) + py * sp.sin(m), -px * sp.sin(m) + py * sp.cos(m)
    return m_lat - p_lat, m_fwd - p_fwd, turn - ph


def _sym_matrix(prefix, n, source):
    return [[source[f"{prefix}_{min(i, j)}{max(i, j)}"] for j in range(n)] for i in range(n)]


def estimator_update():
    """One period as ordered assignments ``[(symbol, expr), ...]`` and the output symbols.

    Returns
    -------
    stages : list of (sympy.Symbol, sympy.Expr)
        Each expression uses `UPDATE_ARGS` and earlier stages only.
    outputs : list of sympy.Symbol
        The new state (`STATE_NAMES` order), the output (`OUTPUT_NAMES`), the flags (`FLAG_NAMES`).
    """
    stages, names = [], set(STATE_NAMES) | set(PARAM_NAMES) | {str(s) for s in MEASUREMENT + VEHICLE}

    def let(name, expr):
        assert name not in names, name
        names.add(name)
        sym = sp.Symbol(name, real=True)
        stages.append((sym, expr))
        return sym

    s, p, T = S_, P_, T_k
    c_lat = [s["c_" + str(c)] for c in LATERAL]
    c_trk = [s["c_" + str(c)] for c in TRACK]
    c_lon = [s["c_" + str(c)] for c in LONGITUDINAL]
    first = let("first", pw(s["has_prev"] < 0.5, 1, 0)) > 0.5
    record = sp.Not(first)

    # 1. body lag on the applied wheels
    a_body = let("a_body", pw(p["tau_body"] > 0, 1 - sp.exp(-T / p["tau_body"]), 1))
    used, filt = [], []
    for side, w in (("left", omega_L), ("right", omega_R)):
        w0 = let(f"wf0_{side}", pw(first, w, s[f"wf_{side}"]))
        w1 = let(f"wf1_{side}", w0 + a_body * (w - w0))
        filt.append(w1)
        used.append(let(f"u_{side}", pw(p["tau_body"] > 0, (w0 + w1) / 2, w)))

    # 2. the period's record: predictions at the start values, current coefficients
    dth = let("dth", sp.atan2(sp.sin(theta_1 - s["theta_prev"]), sp.cos(theta_1 - s["theta_prev"])))
    mu = let("mu", s["turn_win"] + dth / 2)
    S = let("S", sinc(dth / 2))
    cmu, smu = let("cos_mu", sp.cos(mu)), let("sin_mu", sp.sin(mu))
    gx0, gy0 = s["gx_prev"], s["gy_prev"]
    i_p = let("i_pred", clamp(dot(longitudinal_regressor(gx0), c_lon), -p["i_max"], p["i_max"]))
    phi_k = [let(f"phik_{j}", e) for j, e in enumerate(track_regressor(gy0, s["wd_prev"]))]
    kap = let("kappa_pred", clamp(dot(phi_k, c_trk), 1 / p["chi_max"], 1 / p["chi_min"]))
    mode = p["instrumental"]

    def predict(tag, surface, yaw):
        """s, d (wheel surface speed, geometric yaw rate) -> s, d, v, omega, phi_lat."""
        sp_, d = let(f"s_{tag}", surface), let(f"d_{tag}", yaw)
        v = let(f"v_{tag}", sp_ * (1 - i_p))
        w = let(f"w_{tag}", (1 - i_p) * kap * d)
        phi = [let(f"phil_{tag}_{j}", e) for j, e in enumerate(lateral_regressor(gx0, gy0, v, w, p["creep_v0"]))]
        return sp_, d, v, w, phi

    wheel_sd = lambda wl, wr: (R_c * (wl + wr) / 2, R_c * (wr - wl) / b_w)
    s_a, d_a, v_a, w_a, phil_a = predict("a", *wheel_sd(*used))
    s_1, d_1, _, _, phil_1 = predict("z", *wheel_sd(s["wz_left"], s["wz_right"]))
    # instrument 2: the wheels that would give the reference's motion under the current model
    s_2, d_2, _, _, phil_2 = predict("r", s["vd_prev"] / (1 - i_p), s["wd_prev"] / ((1 - i_p) * kap))
    vy_a = let("vy_a", dot(phil_a, c_lat))

    def instrument(name, plain, one, two):
        return let(name, sp.Piecewise((one, sp.And(mode > 0.5, mode < 1.5)), (two, mode > 1.5), (plain, True)))

    phil_z = [instrument(f"philz_{j}", phil_a[j], phil_1[j], phil_2[j]) for j in range(NL)]
    s_z, d_z = instrument("s_iv", s_a, s_1, s_2), instrument("d_iv", d_a, d_1, d_2)
    phi_i = longitudinal_regressor(gx0)

    dpx, dpy = rotated_increment(S, T, mu, v_a, vy_a)
    dpx, dpy = dpx.subs({sp.cos(mu): cmu, sp.sin(mu): smu}), dpy.subs({sp.cos(mu): cmu, sp.sin(mu): smu})
    inc = {"px_win": dpx, "py_win": dpy, "ph_win": w_a * T, "t_win": T, "dist_win": sp.Abs(s_a) * T,
           "vref_win": sp.Abs(s["vd_prev"]) * T}
    for j in range(NL):
        inc[f"jc_lat_{j}"], inc[f"js_lat_{j}"] = S * T * phil_a[j] * cmu, S * T * phil_a[j] * smu
        inc[f"zc_lat_{j}"], inc[f"zs_lat_{j}"] = S * T * phil_z[j] * cmu, S * T * phil_z[j] * smu
    for j in range(NK):
        inc[f"j_trk_{j}"] = (1 - i_p) * phi_k[j] * d_a * T
        inc[f"z_trk_{j}"] = (1 - i_p) * phi_k[j] * d_z * T
    for j in range(NI):
        inc[f"jc_lon_{j}"], inc[f"js_lon_{j}"] = -S * T * s_a * phi_i[j] * cmu, -S * T * s_a * phi_i[j] * smu
        inc[f"zc_lon_{j}"], inc[f"zs_lon_{j}"] = -S * T * s_z * phi_i[j] * cmu, -S * T * s_z * phi_i[j] * smu
    acc = {k: let(f"{k}_1", s[k] + e) for k, e in inc.items()}
    n1 = let("n_1", s["n_win"] + 1)
    turn1 = let("turn_1", s["turn_win"] + dth)
    end = let("window_end", pw(sp.And(record, n1 > p["window"] - 0.5), 1, 0)) > 0.5

    # 3. the window's end: residuals, Jacobians, NIS, monitor, reversion, IV update
    r_lat, r_fwd, r_head = (let(n, e) for n, e in zip(("r_lat", "r_fwd", "r_head"), window_residuals(
        X_1 - s["x_start"], Y_1 - s["y_start"], s["theta_start"], turn1, acc["px_win"], acc["py_win"],
        acc["ph_win"])))
    cm, sm = let("cos_m", sp.cos(turn1 / 2)), let("sin_m", sp.sin(turn1 / 2))
    J = {"lat": [let(f"J_lat_{j}", acc[f"jc_lat_{j}"] * cm + acc[f"js_lat_{j}"] * sm) for j in range(NL)],
         "trk": [acc[f"j_trk_{j}"] for j in range(NK)],
         "lon": [let(f"J_lon_{j}", acc[f"jc_lon_{j}"] * cm + acc[f"js_lon_{j}"] * sm) for j in range(NI)]}
    Z = {"lat": [let(f"Z_lat_{j}", acc[f"zc_lat_{j}"] * cm + acc[f"zs_lat_{j}"] * sm) for j in range(NL)],
         "trk": [acc[f"z_trk_{j}"] for j in range(NK)],
         "lon": [let(f"Z_lon_{j}", acc[f"zc_lon_{j}"] * cm + acc[f"zs_lon_{j}"] * sm) for j in range(NI)]}
    noise = {"lat": 2 * p["pos_std"] ** 2 + p["lat_floor"] ** 2, "trk": 2 * p["head_std"] ** 2 + p["head_floor"] ** 2,
             "lon": 2 * p["pos_std"] ** 2 + p["fwd_floor"] ** 2}
    resid = {"lat": r_lat, "trk": r_head, "lon": r_fwd}
    sizes = {"lat": NL, "trk": NK, "lon": NI}
    blocks = {"lat": LATERAL, "trk": TRACK, "lon": LONGITUDINAL}
    nis = {}
    for b, n in sizes.items():
        P = _sym_matrix(f"P_{b}", n, s)
        PJ = [let(f"PJ_{b}_{i}", dot(P[i], J[b])) for i in range(n)]
        nis[b] = let(f"nis_{b}", resid[b] ** 2 / (dot(J[b], PJ) + noise[b]))
    slow = sp.Or(s["time"] < p["start_hold"], acc["vref_win"] < p["v_min"] * acc["t_win"],
                 acc["dist_win"] < p["v_min"] * acc["t_win"])
    frozen = let("frozen", pw(sp.And(end, slow), 1, 0)) > 0.5
    active = let("active", pw(sp.And(end, sp.Not(slow)), 1, 0)) > 0.5
    spin_raw = sp.Abs(r_fwd) > p["spin_gate"] * sp.Max(acc["dist_win"], DIST_MIN)
    spin = let("wheelspin", pw(sp.And(active, spin_raw), 1, 0))
    ok = let("ok", pw(sp.And(*(nis[b] < p["nis_gate"] for b in sizes), sp.Not(spin_raw)), 1, 0))
    accepted = let("accepted", pw(active, ok, 0))
    let("rejected", pw(active, 1 - ok, 0))
    rej = [let("rej_0_new", pw(active, 1 - ok, s["rej_0"]))]
    rej += [let(f"rej_{j}_new", pw(active, s[f"rej_{j - 1}"], s[f"rej_{j}"])) for j in range(1, HISTORY)]
    count = let("rejections", sp.Add(*(pw(p["unfit_memory"] > j + 0.5, rej[j], 0) for j in range(HISTORY))))
    unfit_cond = sp.Or(count > p["unfit_windows"] - 0.5, spin > 0.5)
    flag1 = let("flag_1", pw(unfit_cond, 1, s["flag"]))
    run2 = let("run_2", pw(unfit_cond, 0, s["run_ok"]) + ok)
    flag2 = pw(sp.And(ok > 0.5, is_unfit(flag1), run2 > p["refit_windows"] - 0.5), 0,
               pw(sp.And(ok > 0.5, flag1 > 1.5), 0, flag1))
    flag = let("flag_new", pw(active, flag2, pw(frozen, pw(is_unfit(s["flag"]), 1, 2), s["flag"])))
    let("run_ok_new", pw(active, run2, s["run_ok"]))
    rho2 = let("rho2", sp.exp(-2 * acc["t_win"] / p["tau_revert"]))
    update = sp.And(active, accepted > 0.5, sp.Not(is_unfit(flag)))
    for b, n in sizes.items():
        names_b = [str(c) for c in blocks[b]]
        std = [p["std_" + k] for k in names_b]
        Pr = [[let(f"Pr_{b}_{i}{j}", rho2 * s[f"P_{b}_{i}{j}"] + (1 - rho2) * (std[i] ** 2 if i == j else 0))
               if j >= i else None for j in range(n)] for i in range(n)]
        Pr = [[Pr[min(i, j)][max(i, j)] for j in range(n)] for i in range(n)]
        PZ = [let(f"PZ_{b}_{i}", dot(Pr[i], Z[b])) for i in range(n)]
        JP = [let(f"JP_{b}_{j}", dot(J[b], [Pr[i][j] for i in range(n)])) for j in range(n)]
        jpz = let(f"JPZ_{b}", dot(J[b], PZ))
        den = let(f"den_{b}", jpz + noise[b])
        den_j = let(f"denJ_{b}", dot(J[b], JP) + noise[b])
        upd = sp.And(update, jpz > 0)  # the instrument correlates with the regressor: den > R > 0
        K = [let(f"K_{b}_{i}", PZ[i] / den) for i in range(n)]
        for i, k in enumerate(names_b):
            lo, hi = p["prior_" + k] - p["bound_std"] * std[i], p["prior_" + k] + p["bound_std"] * std[i]
            let(f"c_{k}_new", pw(upd, clamp(s["c_" + k] + K[i] * resid[b], lo, hi), s["c_" + k]))
        for i in range(n):
            for j in range(i, n):
                step = pw(mode > 1.5, JP[i] * JP[j] / den_j, (K[i] * JP[j] + K[j] * JP[i]) / 2)
                let(f"P_{b}_{i}{j}_new", pw(upd, Pr[i][j] - step, pw(active, Pr[i][j], s[f"P_{b}_{i}{j}"])))

    # window reset, previous-period values, time
    reset = sp.Or(first, end)
    for k in SUM_FIELDS:
        let(f"{k}_new", pw(reset, 0, acc[k]))
    let("n_win_new", pw(reset, 0, n1))
    let("turn_win_new", pw(reset, 0, turn1))
    for k, x in (("x_start", X_1), ("y_start", Y_1), ("theta_start", theta_1)):
        let(f"{k}_new", pw(reset, x, s[k]))
    for side, w1, u in zip(("left", "right"), filt, used):
        let(f"wf_{side}_new", w1)
        let(f"wz_{side}_new", pw(first, s[f"wz_{side}"], u))
    for k, x in (("x_prev", X_1), ("y_prev", Y_1), ("theta_prev", theta_1), ("gx_prev", g_x), ("gy_prev", g_y),
                 ("vd_prev", v_d), ("wd_prev", omega_d), ("has_prev", sp.Integer(1)), ("ready", s["ready"])):
        let(f"{k}_new", x)
    let("time_new", s["time"] + T)

    # 4. blend and output
    rate = pw(is_unfit(flag), T / p["tau_fallback"], T / p["tau_return"])
    blend = let("blend_new", s["blend"] + sp.Min(rate, 1) * (pw(is_unfit(flag), 0, 1) - s["blend"]))
    co = [let(f"co_{k}", p["prior_" + k] + blend * (sp.Symbol(f"c_{k}_new", real=True) - p["prior_" + k]))
          for k in COEFFICIENT_NAMES]
    bounds = (p["sigma_max"], p["chi_min"], p["chi_max"], p["i_max"])
    sig, i_out, chi_out, xe = evaluate(g_x, g_y, v_d, omega_d, co, bounds, p["creep_v0"], p["v_floor"])
    for k, e in (("out_sigma", sig), ("out_i_left", i_out), ("out_i_right", i_out), ("out_chi", chi_out),
                 ("out_x_eff", xe)):
        let(f"{k}_new", e)
    let("unfit", pw(is_unfit(flag), 1, 0))
    new = [sp.Symbol(f"{k}_new", real=True) for k in STATE_NAMES]
    out = new[STATE_NAMES.index("out_sigma"):STATE_NAMES.index("out_sigma") + 5]
    flags = [sp.Symbol(k, real=True) for k in FLAG_NAMES]
    return stages, new + out + flags
