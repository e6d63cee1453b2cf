"""What the C of the IMU estimator needs besides the period itself: its start state and its array layout.

The period (`derivations.to_casadi.slope_estimator_casadi`) takes one flat array in
`derivations.slope_estimator.UPDATE_ARGS` order; the C keeps that array in the estimator struct,
so `layout_macros` names where each part starts (written into the public and internal headers)
and `slope_start_casadi` gives the state ``asmc_estimator_init_imu`` starts from, as
`derivations.slope_estimator_numeric.estimator_init` does. `check_params_struct` checks that the
hand-written parameter struct of ``codegen/api/asmc_estimator.h`` has the derivation's fields.

Examples
--------
>>> f = slope_start_casadi()
>>> f.size1_in(0), f.size1_out(0)   # parameters -> state
(52, 139)
"""
import re

import casadi as ca

from derivations import field_loop, pose_filter
from derivations import slope_estimator as se
from derivations.slope_model import COEFFICIENT_NAMES, evaluate
from derivations.to_casadi import lambdify_casadi

MEASUREMENT_ORDER = ("X_1", "Y_1", "theta_1", "g_x", "g_y", "g_z", "omega_L", "omega_R", "dt", "v_d", "omega_d")
"""The measurement part of the period's input as the C wrapper fills it (checked against the derivation)."""
READ_FIELDS = ("out_sigma", "out_i_left", "out_i_right", "out_chi", "out_x_eff", "ready")
"""State fields the wrapper reads (the last good estimate, and whether an init succeeded)."""


def slope_start_casadi(name="asmc_slope_estimator_start"):
    """``casadi.Function`` params[52] -> state[139]: the prior, P0 = diag(std^2), blend 1, ready 1, and the
    output of the prior model at rest on level ground (the start of `estimator_init`)."""
    p = dict(zip(se.PARAM_NAMES, se.PARAMS))
    prior = [p["prior_" + k] for k in COEFFICIENT_NAMES]
    bounds = (p["sigma_max"], p["chi_min"], p["chi_max"], p["i_max"])
    sigma, i, chi, x_eff = evaluate(0, 0, 0, 0, prior, bounds, p["creep_v0"], p["v_floor"])
    values = dict.fromkeys(se.STATE_NAMES, 0)
    values.update({"c_" + k: x for k, x in zip(COEFFICIENT_NAMES, prior)})
    for b, names in (("lat", se.LATERAL), ("trk", se.TRACK), ("lon", se.LONGITUDINAL)):
        for j, c in enumerate(names):
            values[f"P_{b}_{j}{j}"] = p["std_" + str(c)] ** 2
    values.update(blend=1, ready=1, out_sigma=sigma, out_i_left=i, out_i_right=i, out_chi=chi, out_x_eff=x_eff)
    x = ca.SX.sym("params", len(se.PARAMS))
    out = lambdify_casadi(se.PARAMS, [values[k] for k in se.STATE_NAMES])(*ca.vertsplit(x))
    return ca.Function(name, [x], [ca.vertcat(*out)], ["params"], ["state"])


def layout_macros():
    """``#define`` lines of the period's input array: lengths, offsets, the state fields the wrapper reads."""
    measured = tuple(str(s) for s in se.MEASUREMENT)
    if measured != MEASUREMENT_ORDER or se.UPDATE_ARGS != se.STATE + se.MEASUREMENT + se.VEHICLE + se.PARAMS:
        raise AssertionError(f"the slope estimator's argument order changed ({measured}); update the C wrapper")
    ns, nm, nv = len(se.STATE), len(se.MEASUREMENT), len(se.VEHICLE)
    lines = [("ASMC_SLOPE_STATE_LEN", ns, "state fields (derivations.slope_estimator.STATE_NAMES)"),
             ("ASMC_SLOPE_PARAMS_LEN", len(se.PARAMS), "parameters (PARAM_NAMES)"),
             ("ASMC_SLOPE_COEFFICIENTS", len(COEFFICIENT_NAMES), "model coefficients (prior, prior_std)"),
             ("ASMC_SLOPE_HISTORY", se.HISTORY, "largest unfit_memory"),
             ("ASMC_SLOPE_MEASUREMENT", ns, "offset: pose, gravity, wheels, dt, v_d, omega_d"),
             ("ASMC_SLOPE_VEHICLE", ns + nm, "offset: wheel radius, track width"),
             ("ASMC_SLOPE_PARAMS", ns + nm + nv, "offset: parameters"),
             ("ASMC_SLOPE_ARGS_LEN", len(se.UPDATE_ARGS), "the period's input (UPDATE_ARGS)"),
             ("ASMC_SLOPE_OUT_LEN", ns + len(se.OUTPUT_NAMES) + len(se.FLAG_NAMES), "output: state, estimate, flags"),
             ("ASMC_SLOPE_GRAVITY_TOLERANCE", se.UPDATE_ARGS.index(se.P_["gravity_tolerance"]), "args index")]
    lines += [(f"ASMC_SLOPE_{k.upper()}", se.STATE_NAMES.index(k), "state index") for k in READ_FIELDS]
    return "".join(f"#define {n} {v} /* {what} */\n" for n, v, what in lines)


AID_ORDER = ("started", "engaged", "held", "vd_prev", "wd_prev", "X_p", "Y_p", "X_d", "Y_d", "v_d", "omega_d",
             "omega_L", "omega_R", "R_c", "b_eff", "binding", "dt") + field_loop.AID_PARAM_NAMES
"""The aid rule's input as ``asmc_aid_rule_update`` fills it (checked against the derivation)."""
POSE_FILTER_ORDER = ("x_hat", "y_hat", "theta_hat", "ready_hat", "X_m", "Y_m", "theta_m", "omega_L", "omega_R",
                     "sigma", "i_L", "i_R", "R_c", "b_eff", "dt", "position_gain", "heading_gain")
"""The pose filter's input as ``asmc_pose_filter_update`` fills it (checked against the derivation)."""
LOOKAHEAD_ORDER = ("c_0", "x_eff")
"""The look-ahead schedule's input as ``asmc_lookahead_gain`` fills it (checked against the derivation)."""


def _struct_fields(header_text, name):
    body = re.search(r"typedef struct \{([^{}]*)\} " + name + ";", header_text)
    if body is None:
        raise AssertionError(f"{name} not found in asmc_estimator.h")
    code = re.sub(r"/\*.*?\*/", "", body.group(1), flags=re.S)
    return re.findall(r"(\w+)\s*(?:\[[^]]*\])?\s*[,;]", re.sub(r"\b(asmc_real|int)\b", "", code))


def check_params_struct(header_text):
    """Raise ``AssertionError`` unless the C structs the wrapper copies as one array have the derivation's
    fields in order: ``asmc_slope_estimator_params`` (prior, prior_std, then
    `derivations.slope_estimator.SCALAR_PARAMS`), ``asmc_aid_params`` and ``asmc_aid_state``
    (`derivations.field_loop.AID_PARAM_NAMES`, ``AID_STATE_NAMES``), ``asmc_pose_filter_params`` and
    ``asmc_pose_filter_state`` (`derivations.pose_filter`); and the aid rule's, the pose filter's and the
    look-ahead schedule's argument orders."""
    for name, expected in (("asmc_slope_estimator_params", ["prior", "prior_std", *se.SCALAR_PARAMS]),
                           ("asmc_aid_params", list(field_loop.AID_PARAM_NAMES)),
                           ("asmc_aid_state", list(field_loop.AID_STATE_NAMES)),
                           ("asmc_pose_filter_params", list(pose_filter.POSE_FILTER_PARAM_NAMES)),
                           ("asmc_pose_filter_state", list(pose_filter.POSE_FILTER_STATE_NAMES))):
        names = _struct_fields(header_text, name)
        if names != expected:
            raise AssertionError(f"{name} fields {names} differ from {expected}")
    if tuple(str(a) for a in field_loop.AID_ARGS) != AID_ORDER:
        raise AssertionError("the aid rule's argument order changed; update asmc_aid_rule_update")
    if tuple(str(a) for a in pose_filter.POSE_FILTER_ARGS) != POSE_FILTER_ORDER:
        raise AssertionError("the pose filter's argument order changed; update asmc_pose_filter_update")
    if tuple(str(a) for a in field_loop.LOOKAHEAD_ARGS) != LOOKAHEAD_ORDER:
        raise AssertionError("the look-ahead schedule's argument order changed; update asmc_lookahead_gain")
