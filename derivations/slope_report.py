"""The derivation report's sections on the slip model with inputs, its estimator, the look-ahead
schedule and the aid rule (`report_lines`), and their checks.json entry (`report_entries`)."""
from functools import cache

import sympy as sp

from . import field_loop, pose_filter, slope_estimator_checks, slope_excitation, slope_model_checks
from . import slope_estimator as se
from . import slope_model as m
from .slope_estimator_numeric import (
    DEFAULT_PARAMS,
    NAIVE_PRIOR,
    NAIVE_PRIOR_STD,
    PHYSICS_PRIOR,
    PHYSICS_PRIOR_STD,
    SlopeEstimatorParams,
)

UNITS = {"sigma_0": ("-", "constant slip angle (tan): the paper's sigma"),
         "a_s": ("-", "cornering stiffness: slip angle -a_s g_y (real tyres)"),
         "a_g": ("m/s", "creep down the slope (soft contact), stopped at rest by c(v)"),
         "a_c": ("s", "ICR ahead of the pose point in a turn"),
         "a_x": ("m s/rad", "fore-aft load transfer shifts the ICR"),
         "a_w": ("m s²/rad²", "tight turns on a side slope"),
         "a_cc": ("s²/rad²", "tight turns (tyres sliding)"),
         "k_0": ("-", "1/chi on level ground, straight"), "k_y": ("-", "side load transfer"),
         "k_w": ("s/rad", "turn rate"), "k_yw": ("s/rad", "both"),
         "i_0": ("-", "longitudinal slip"), "i_x": ("-", "fore-aft gravity share")}


def _tex(e):
    return sp.latex(e)


@cache
def _checks():
    return slope_model_checks.check_all(), slope_estimator_checks.estimator_checks(), field_loop.check_lookahead()


def model_lines(model_checks):
    L = ["## Slip model with inputs (`derivations/slope_model.py`)\n",
         "The slip of a skid-steer on a slope is driven by measured inputs, the body-frame unit gravity "
         "$(g_x, g_y)$ from the IMU (x forward, **y left**, z up; $(0, 0, -1)$ level, $g_y < 0$ when the left side "
         "is uphill, $g_x > 0$ nose downhill), the speed $v$ and the turn rate $\\omega$, with constant coefficients. "
         "$v_y$ is the pose point's lateral velocity (positive to the left):\n",
         f"$$\nv_y = {_tex(m.lateral_velocity())}\n$$\n",
         f"$$\nx_{{eff}} = {_tex(m.yaw_share())}, \\qquad \\kappa = \\frac{{1}}{{\\chi}} = {_tex(m.track_gain())}, "
         f"\\qquad i = {_tex(m.longitudinal_slip())}\n$$\n",
         "Wheels to body (Eq. 8 with $i_L = i_R = i$ and the effective track $\\chi b_w$): $v = s(1 - i)$, "
         "$\\omega = (1 - i)\\kappa d$, $s = R_c(\\omega_L + \\omega_R)/2$, $d = R_c(\\omega_R - \\omega_L)/b_w$; the "
         "plant solves $\\kappa$'s dependence on $|\\omega|$ in closed form, $\\kappa = (k_0 + k_y|g_y|)/(1 - (1 - i)"
         "|d|(k_w + k_{yw}|g_y|))$. For the law, $\\sigma$ in the project's sign (**positive drifts right**, the "
         "body y of Eqs. 9-10), the velocity terms divided by the floored speed "
         "$\\operatorname{sign}(v)\\max(|v|, v_f)$:\n",
         f"$$\n\\sigma = {_tex(m.lateral_slip(floor=None))} \\quad (|v| \\ge v_f)\n$$\n",
         f"$c(v) = v^2/(v^2 + v_0^2)$, $v_0 = 0.05$ m/s, $v_f = {m.V_FLOOR}$ m/s. Outputs $\\sigma$, $i_L = i_R = i$, "
         "$\\chi$, $x_{eff}$, clamped to $|\\sigma| \\le \\tan 30°$, $0.5 \\le \\chi \\le 5$, $|i| \\le 0.5$.\n",
         "| coefficient | unit | what | physics robot prior (std) | naive prior (std) |", "|---|---|---|---|---|"]
    for k in m.COEFFICIENT_NAMES:
        unit, what = UNITS[k]
        L.append(f"| ${_tex(sp.Symbol(k))}$ | {unit} | {what} | {PHYSICS_PRIOR[k]:+.4g} ({PHYSICS_PRIOR_STD[k]:g}) | "
                 f"{NAIVE_PRIOR[k]:+.4g} ({NAIVE_PRIOR_STD[k]:g}) |")
    L += ["", "The physics robot's prior is fitted on its open-loop calibration drives only; its "
          "soft contact creeps at a speed ($a_g$) and shows no cornering stiffness or built-in drift, so $\\sigma_0$ "
          "and $a_s$ are held at 0 there (std 0). The naive prior is what a user knows without a log: no slip, a "
          "track of $1.5 b_w$; it lets $a_s$ adapt but holds $\\sigma_0$, which on a circle is one direction with "
          "the yaw share's $a_c v\\omega$: free, it moves $x_{eff}$ and with it the look-ahead schedule (physics "
          "plant, 10° circle: 69 mm a lap with $\\sigma_0$ free, 6 mm held).\n",
          "**The heading model of `derivations/slip_model.py`** ($\\sigma_0 + \\sigma_c\\cos\\theta + "
          "\\sigma_s\\sin\\theta$ + creep terms) is this model's $g_y$ terms on a known plane: $(\\sigma_c, \\sigma_s) "
          "= a_s\\sin\\phi(-\\sin\\psi, \\cos\\psi)$, $(u_c, u_s) = a_g\\sin\\phi(-\\sin\\psi, \\cos\\psi)$ "
          "(`heading_coefficients`).\n",
          "**Plane to gravity.** A plane of slope $\\phi$ falling towards azimuth $\\psi$ has gravity "
          "$(\\sin\\phi\\cos\\psi, \\sin\\phi\\sin\\psi, -\\cos\\phi)$ (the physics plant's); at heading $\\theta$ "
          "the body sees "
          f"$g = ({', '.join(_tex(e) for e in m.plane_gravity())})$, so the kinematic plant can take `[ground] "
          "slope_deg, downhill_deg` (`plant_rates_plane`).\n",
          "**One period** with $(v, v_y, \\omega)$ held: $(\\Delta X, \\Delta Y) = T S R(\\theta_m)(v, v_y)$, "
          "$\\theta_m = \\theta_0 + \\omega T/2$, $S = \\operatorname{sinc}(\\omega T/2)$: the paper model's exact "
          "discretisation with $\\sigma = -v_y/v$.\n",
          "| check | holds | residual | note |", "|---|---|---|---|"]
    for c in model_checks:
        res = "0" if c.holds else f"${_tex(c.residual.T)}$"
        L.append(f"| {c.title} | {'yes' if c.holds else '**no**'} | {res} | {c.note} |")
    L.append("")
    return L


def excitation_lines():
    L = ["### Which paths excite which coefficients (`derivations/slope_excitation.py`)\n",
         "Posterior std / prior std of each coefficient after 35 s at the reference (100 Hz; per-period noise "
         "5 mm/s lateral, 5 mrad/s yaw, 10 mm/s forward); **bold** below 0.1. The last column counts the directions "
         "(eigenvectors, prior-scaled) whose std fell below a tenth of the prior's: collinear terms share one. "
         "Physics robot prior ($\\sigma_0$, $a_s$ held):\n"]
    L += slope_excitation.excitation_table(DEFAULT_PARAMS.prior, DEFAULT_PARAMS.prior_std)
    L += ["", "All 13 free (the naive prior's std, and 0.01 for $\\sigma_0$):\n"]
    L += slope_excitation.excitation_table(DEFAULT_PARAMS.prior, SlopeEstimatorParams().with_prior(
        prior_std=NAIVE_PRIOR_STD | {"sigma_0": 0.01}).prior_std)
    L += ["", "A contour line sees one constant lateral velocity ($-\\sigma_0 v + a_s g_y v + a_g g_y c(v)$ at one "
          "speed and $g_y$) and $i_0$; a circle at one $|\\omega|$ cannot separate $k_0$ from $k_w$, nor $k_y$ from "
          "$k_{yw}$; a sloped circle separates $a_x$ ($g_x\\omega$ changes sign each lap) and $i_x$; the figure-eight "
          "excites almost everything. $a_s$ and $a_g$ separate only through speed changes.\n"]
    return L


def estimator_lines(checks):
    p = DEFAULT_PARAMS
    L = ["## Online estimation of the model's coefficients (`derivations/slope_estimator.py`)\n",
         "Three independent Kalman blocks in instrumental-variable form (lateral 7, track 4, longitudinal 2 "
         f"coefficients), updated once per window of {p.window:g} periods; {len(se.STATE_NAMES)} state fields "
         "(`STATE_NAMES`, the future C struct), no ring buffer. Each period (stages of `estimator_update`, every "
         "branch a Piecewise; NumPy reference `derivations/slope_estimator_numeric.py`):\n",
         f"1. the applied wheels low-passed by the body lag $\\tau_b$ = {p.tau_body:g} s (first order; their mean "
         "over the period drives the prediction);",
         "2. the period's prediction at its start values (gravity, reference) with the current coefficients: $i$, "
         "$\\kappa$ at $|\\omega_d|$, $v = s(1-i)$, $\\omega = (1-i)\\kappa d$, $v_y$; added to running sums in the "
         "window-start frame: $S T R(\\mu)(v, v_y)$ with $\\mu$ the measured mid heading relative to the window's "
         "start and $S$ the measured chord factor, $\\omega T$, and each regressor times $S T(\\cos\\mu, \\sin\\mu)$, "
         "for the regressors and for the instruments;",
         "3. at the window's end, in its mid-heading frame: residuals $r_{lat}, r_{fwd}$ (m), $r_{head}$ (rad); "
         "Jacobians $J$, instruments $Z$; NIS $= r^2/(J^TPJ + R)$ per block, $R = 2\\sigma_{pos}^2 + $ floor$^2$; "
         f"wheelspin when $|r_{{fwd}}| > {p.spin_gate:g}\\times$ the wheels' distance; no update (frozen) in the "
         f"first {p.start_hold:g} s or below {p.v_min:g} m/s; otherwise the consistency monitor (unfit after "
         f"{p.unfit_windows:g} rejections (NIS > {p.nis_gate:g}) among the last {p.unfit_memory:g} windows or on "
         f"wheelspin; fit again after {p.refit_windows:g} accepted), the reversion $P \\leftarrow \\rho^2P + (1 - "
         f"\\rho^2)P_0$, $\\rho = e^{{-T_w/\\tau}}$, $\\tau$ = {p.tau_revert:g} s, and on an accepted window outside "
         "the unfit state $K = PZ/(J^TPZ + R)$, $\\theta \\mathrel{+}= Kr$, "
         "$P \\mathrel{-}= PJJ^TP/(J^TPJ + R)$ (the regressor's Kalman step: positive semi-definite), "
         f"$\\theta$ within {p.bound_std:g} prior std of the prior (no update where $J^TPZ \\le 0$);",
         f"4. the output: the blend $b \\to 0$ (τ {p.tau_fallback:g} s) while unfit, $\\to 1$ (τ {p.tau_return:g} s) "
         "otherwise, the coefficients prior $+\\, b(\\theta -$ prior$)$ evaluated at this period's gravity and "
         "$(v_d, \\omega_d)$: $\\sigma$, $i_L = i_R$, $\\chi$, $x_{eff}$.\n",
         "**Instruments.** The default (`instrumental` = 2) are the regressors of the wheels that give the reference's "
         "motion under the current model: independent of the pose noise, so the closed-loop bias of a plain Kalman "
         "step (the law's wheels react to the noisy start pose of the window) goes. The previous-period "
         "instruments (1: each record rebuilt from the previous period's wheels) contain the window's start wheels "
         "again and keep the "
         "bias (and take the symmetrised IV covariance step $P \\mathrel{-}= \\operatorname{sym}(KJ^TP)$, which is not "
         "positive semi-definite when $Z$ differs from $J$); 0 is a plain Kalman step. With the instrument gain "
         "and the regressor's covariance the update's fixed point is still $E[Zr] = 0$, the IV solution.\n",
         "Errors (NumPy reference, as the no-IMU estimator): `ERR_NONFINITE` (-1) for NaN/Inf input or result, "
         "`ERR_ARGUMENT` (-4) for a missing input, $dt \\le 0$, invalid parameters or vehicle, or no successful "
         f"init, `ERR_GRAVITY` (-5) for $||g| - 1| >$ {p.gravity_tolerance:g}; on an error the state is unchanged "
         "and the last good estimate is returned.\n",
         "| check | status | claim | residual |", "|---|---|---|---|"]
    for k, v in checks.items():
        res = "" if v["status"] == "stated" else ("0" if v["status"] == "proved" else sp.sstr(v["residual"]))
        L.append(f"| `{k}` | {v['status']} | {v['claim']} | {res} |")
    L.append("")
    return L


def aid_lines():
    a = field_loop.DEFAULT_AIDS
    return ["### Start-up aid rule (`derivations/field_loop.py`)\n",
            "Two states, engaged and released, per period: at the first call engaged when both applied wheel "
            f"surface speeds are below {a.v_rest:g} m/s (a standing start); engaged, it counts the time the position "
            f"error stays below {a.e_track:g} m with neither aid clipping the command and releases after "
            f"{a.t_hold:g} s; released, it stays released (start-up aids only: engaged again on a large error, a "
            "turn limit that clips every correction keeps itself engaged). While engaged: turn limit "
            f"({a.turn_rate:g} rad/s + {a.turn_per_speed:g} rad/m) and ramp max({a.accel:g} m/s², {a.ref_margin:g} × "
            "the reference's own wheel-surface acceleration), so a reference that starts from rest is never out-run. "
            "Release waits for the aids to stop binding: a release at a lucky crossing of the path during the "
            "turn-limited approach lost the robot on the physics plant.\n"]


def report_lines():
    model_checks, est_checks, _ = _checks()
    return (model_lines(model_checks) + excitation_lines() + estimator_lines(est_checks)
            + pose_filter.report_lines() + field_loop.lookahead_lines() + aid_lines())


def report_entries():
    """checks.json entry: every check's status and residual as strings."""
    model_checks, est_checks, look = _checks()
    return {"model": {c.key: {"title": c.title, "holds": c.holds, "residual": sp.sstr(c.residual)}
                      for c in model_checks},
            "estimator": {k: {"status": v["status"], "claim": v["claim"], "residual": sp.sstr(v["residual"])}
                          for k, v in est_checks.items()},
            "lookahead": {k: sp.sstr(v) for k, v in look.items()},
            "pose_filter": {k: sp.sstr(v) for k, v in pose_filter.check_pose_filter().items()},
            "state_fields": len(se.STATE_NAMES), "parameters": list(se.PARAM_NAMES)}
