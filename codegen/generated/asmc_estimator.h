/*
 * asmc_estimator.h: online slip estimator API (hand-written template codegen/api/). Estimator
 *     expressions sha256: b6c01f2d5d3677d5054061bacd840590ff38e57bc5813ba33aa3d87d7f51de0e
 *     (derivations/slip_estimator.py); the IMU estimator: derivations/slope_estimator.py
 *
 * Generated from derivations/ by `python -m codegen` (codegen/generate.py): do not edit.
 * Law: exact -- robot slips (Eq. 11), reference does not (Eq. 13); surface shifted by
 *     atan(sigma).
 * Reaching law: tanh -- paper Eqs. 19/26 (soft switching): -xi |s|^alpha tanh(s) - k s
 *     |s|^beta.
 * Surfaces: s1 = X_e, s2 = Y_e*c + theta_e + atan(sigma); omega divides by X_e*c + 1.
 * Law expressions sha256: 66aaeb482319bf28a33b6a989d2199e8336df3a615d56b95dbfb4976297a9a38
 * Recovery expressions sha256:
 *     0c687b445b6d464f60d4afc4cbbc91e0d24befc3315a3888df5f43fa5ed8a54f
 * Gains sha256: 45d0ad75005f8290cbc7a677d8f5056b038430314be4a520013e086d55178833 from
 *     tuning/gains.json
 */
#ifndef ASMC_ESTIMATOR_H
#define ASMC_ESTIMATOR_H
/* Online slip estimators (derivations/slip_estimator.py; with an IMU derivations/slope_estimator.py):
 * sigma, i_left, i_right (and the track scale) from the measured pose and the wheel speeds applied,
 * once per control period, before asmc_control; and the look-ahead schedule and the start-up aid
 * rule of the field loop.
 *
 * Same conventions as the law: C99, no dynamic memory, no mutable globals, the state is
 * caller-allocated; double, or float with -DASMC_SINGLE. Method: cascaded recursive least
 * squares with forgetting on the exact discretisation of Eqs. 8 and 11 over one period
 * (ZOH wheel speeds); outlier gate, freeze when unobservable, covariance bound, clamps.
 */
#include "antislip_smc.h"

#ifdef __cplusplus
extern "C" {
#endif

/* asmc_slip_estimate (antislip_smc.h): sigma for asmc_control; i_left, i_right, longitudinal slip
 * ratios for asmc_wheel_speeds (signed: a skid-steer inner wheel may slip backwards); track_scale the
 * effective-track factor chi, so asmc_wheel_speeds gets track_width * track_scale; x_eff [m] the yaw
 * share. asmc_estimator_update (no IMU) leaves track_scale at 1 and x_eff at 0. */

/* Tuning (derivations.estimator_numeric.EstimatorParams, same names and order):
 * forgetting factors in (0, 1]; freeze below v_min [m/s]; a period is an outlier above
 * gate_position [m] or gate_heading [rad]; covariances <= cov_max; clamps |sigma| <= sigma_max,
 * i_min <= i <= i_max (< 1); initial estimates and variances (<= cov_max). */
typedef struct {
    asmc_real lambda_sigma, lambda_p, v_min, gate_position, gate_heading, cov_max,
        sigma_max, i_min, i_max, sigma0, i_left0, i_right0, P0_sigma, P0_p;
} asmc_estimator_params;

/* ---- The IMU estimator (derivations/slope_estimator.py) ------------------------------------
 * The slip model of derivations/slope_model.py: sigma, i = i_left = i_right, chi and the yaw
 * share x_eff as functions of the body-frame gravity (an IMU's roll and pitch), v and omega,
 * with 13 constant coefficients estimated online: three Kalman blocks in instrumental-variable
 * form, updated once per window of periods, with a consistency monitor that blends the output
 * back to the prior while the model does not fit (wheelspin, sliding, a start on a slope). */
#define ASMC_SLOPE_STATE_LEN 139 /* state fields (derivations.slope_estimator.STATE_NAMES) */
#define ASMC_SLOPE_PARAMS_LEN 52 /* parameters (PARAM_NAMES) */
#define ASMC_SLOPE_COEFFICIENTS 13 /* model coefficients (prior, prior_std) */
#define ASMC_SLOPE_HISTORY 8 /* largest unfit_memory */
#define ASMC_SLOPE_MEASUREMENT 139 /* offset: pose, gravity, wheels, dt, v_d, omega_d */
#define ASMC_SLOPE_VEHICLE 150 /* offset: wheel radius, track width */
#define ASMC_SLOPE_PARAMS 152 /* offset: parameters */
#define ASMC_SLOPE_ARGS_LEN 204 /* the period's input (UPDATE_ARGS) */
#define ASMC_SLOPE_OUT_LEN 156 /* output: state, estimate, flags */
#define ASMC_SLOPE_GRAVITY_TOLERANCE 203 /* args index */
#define ASMC_SLOPE_OUT_SIGMA 133 /* state index */
#define ASMC_SLOPE_OUT_I_LEFT 134 /* state index */
#define ASMC_SLOPE_OUT_I_RIGHT 135 /* state index */
#define ASMC_SLOPE_OUT_CHI 136 /* state index */
#define ASMC_SLOPE_OUT_X_EFF 137 /* state index */
#define ASMC_SLOPE_READY 138 /* state index */
/* Parameters (derivations.slope_estimator_numeric.SlopeEstimatorParams, same names and order).
 * prior, prior_std: means and std of the coefficients in the order sigma_0, a_s, a_g, a_c, a_x,
 * a_w, a_cc (lateral), k_0, k_y, k_w, k_yw (track), i_0, i_x (longitudinal); std 0 holds one.
 * Then: body lag tau_body [s]; window [periods, integer >= 2]; covariance reversion tau_revert
 * [s]; rejection above nis_gate, wheelspin above spin_gate x the wheels' distance; unfit after
 * unfit_windows rejections among the last unfit_memory windows, fit again after refit_windows
 * accepted; blend time constants tau_fallback, tau_return [s]; no update below v_min [m/s] or
 * in the first start_hold [s]; pose noise pos_std [m], head_std [rad]; model-error allowances
 * lat_floor, fwd_floor [m], head_floor [rad]; coefficients within bound_std prior std of the
 * prior; output clamps sigma_max, chi_min, chi_max, i_max; speed floor v_floor and creep speed
 * creep_v0 [m/s]; instruments (0 none, 1 previous wheels, 2 reference: the default); an error
 * when | |gravity| - 1 | > gravity_tolerance. ASMC_TUNED_SLOPE_ESTIMATOR_PARAMS
 * (antislip_smc_gains.h) holds the defaults with the project robot's calibrated prior,
 * ASMC_NAIVE_SLOPE_ESTIMATOR_PARAMS those with the prior of a robot without a log. */
typedef struct {
    asmc_real prior[ASMC_SLOPE_COEFFICIENTS], prior_std[ASMC_SLOPE_COEFFICIENTS];
    asmc_real tau_body, window, tau_revert, nis_gate, spin_gate, unfit_windows, unfit_memory,
        refit_windows, tau_fallback, tau_return, v_min, start_hold, pos_std, head_std, lat_floor,
        fwd_floor, head_floor, bound_std, sigma_max, chi_min, chi_max, i_max, v_floor, creep_v0,
        instrumental, gravity_tolerance;
} asmc_slope_estimator_params;

/* Part of asmc_estimator; touch it only through the calls. args is the generated period's input:
 * the state (ASMC_SLOPE_STATE_LEN), this period's inputs, the vehicle and the parameters. */
typedef struct {
    asmc_real args[ASMC_SLOPE_ARGS_LEN];
    int has_reference;
} asmc_slope_estimator;

/* Caller-allocated state; touch it only through the calls. */
typedef struct {
    asmc_real sigma, P_sigma, p_left, p_right, P_11, P_12, P_22; /* p = 1 - i */
    asmc_real x_prev, y_prev, theta_prev;
    int has_prev, ready;
    asmc_estimator_params params;
    asmc_real wheel_radius, track_width;
    asmc_slope_estimator slope; /* the state of asmc_estimator_update_imu */
} asmc_estimator;

/* Validates params and vehicle (radius, track > 0) and starts from the initial estimates.
 * ASMC_ERR_ARGUMENT for NULL or invalid values: the state then gives zero slip and every
 * update returns ASMC_ERR_ARGUMENT until a successful init. */
int asmc_estimator_init(asmc_estimator *est, const asmc_estimator_params *params,
                        const asmc_vehicle *vehicle);

/* One period: measured = pose now, applied = wheel angular speeds [rad/s] held during the
 * period that just ended (.scale ignored), dt = its length [s]. The first call stores the pose.
 * Writes the estimate to *out; on any error (ASMC_ERR_NONFINITE for NaN/Inf inputs or an
 * overflowed result, ASMC_ERR_ARGUMENT for NULL, dt <= 0 or an uninitialised state) the state
 * is unchanged and *out is the last good estimate (zero slip before any). */
int asmc_estimator_update(asmc_estimator *est, const asmc_pose *measured,
                          const asmc_wheel_command *applied, asmc_real dt, asmc_slip_estimate *out);

/* Validates params and vehicle (radius, track > 0) and starts the IMU estimator from the prior
 * (its output: the prior model at rest on level ground). Independent of asmc_estimator_init:
 * either or both may be used on one asmc_estimator. ASMC_ERR_ARGUMENT for NULL or invalid
 * values (the checks of SlopeEstimatorParams.problems): every update_imu then returns
 * ASMC_ERR_ARGUMENT until a successful init. */
int asmc_estimator_init_imu(asmc_estimator *est, const asmc_slope_estimator_params *params,
                            const asmc_vehicle *vehicle);

/* This period's reference speeds v_d [m/s], omega_d [rad/s] (asmc_reference.v, .omega): the
 * model is evaluated at them for the law, and the next window uses them as instruments. Call
 * order each period: asmc_estimator_set_reference, then asmc_estimator_update_imu, then the law
 * with the estimate. The last reference set is kept. ASMC_ERR_ARGUMENT for NULL,
 * ASMC_ERR_NONFINITE for NaN/Inf (the reference kept is then the previous one). */
int asmc_estimator_set_reference(asmc_estimator *est, asmc_real v_d, asmc_real omega_d);

/* One period of the IMU estimator: measured = pose now, gravity_body = unit gravity in the body
 * frame now (x forward, y left, z up: (0, 0, -1) on level ground, y < 0 when the left side is
 * uphill), applied = wheel angular speeds [rad/s] held during the period that just ended (.scale
 * ignored), dt its length [s]. *out: sigma, i_left, i_right of the model at this period's gravity
 * and reference, track_scale = chi. On any error the state is unchanged and *out is the last good
 * estimate (the prior's before any; zero slip, track_scale 1 before a successful init):
 * ASMC_ERR_ARGUMENT for NULL, no reference set since init, dt <= 0 or an uninitialised state;
 * ASMC_ERR_NONFINITE for NaN/Inf inputs or an overflowed result; ASMC_ERR_GRAVITY when
 * | |gravity_body| - 1 | > params.gravity_tolerance. */
int asmc_estimator_update_imu(asmc_estimator *est, const asmc_pose *measured,
                              const asmc_real gravity_body[3], const asmc_wheel_command *applied,
                              asmc_real dt, asmc_slip_estimate *out);

/* The model's yaw share x_eff [m] of the last good estimate (asmc_lookahead_gain uses it, as does
 * asmc_slip_estimate.x_eff); 0 before a successful init_imu. ASMC_ERR_ARGUMENT for NULL. */
int asmc_estimator_yaw_share(const asmc_estimator *est, asmc_real *x_eff);

/* ---- The look-ahead schedule (derivations/field_loop.py) ------------------------------------
 * This period's surface gain *c = 1 / max(1/c0 - x_eff, 1/c0) from the tuned c0 (asmc_gains.c) and
 * the estimate's yaw share x_eff [m]: where x_eff < 0 (the ICR ahead of the pose point) c is lowered
 * so the point the law steers stays 1/c0 ahead of the one a yaw correction first moves; elsewhere
 * *c = c0. Always 0 < *c <= c0 (up to rounding). Pass *c as asmc_gains.c to the law. On an error
 * *c is unchanged: ASMC_ERR_ARGUMENT for NULL; ASMC_ERR_NONFINITE for a NaN/Inf c0 or x_eff, or an
 * overflowed result (c0 so small that 1/c0 overflows); ASMC_ERR_GAINS for c0 <= 0. */
int asmc_lookahead_gain(asmc_real c0, asmc_real x_eff, asmc_real *c);

/* ---- The start-up aid rule (derivations/field_loop.py) --------------------------------------
 * Decides each period whether the start-up aids (asmc_turn_limit, asmc_ramp) are engaged: on a
 * first call with both wheel surface speeds below v_rest (a standing start); released once the
 * position error stayed below e_track for t_hold with neither aid clipping the command; never
 * engaged again (start-up aids only). While engaged, the turn limit is (turn_rate,
 * turn_per_speed) and the ramp's limit max(accel, ref_margin x the reference's own wheel-surface
 * acceleration), so the ramp never out-runs a reference that itself starts from rest.
 * Parameters: derivations.field_loop.AidRuleParams (same names and order); ASMC_DEFAULT_AID_RULE
 * (antislip_smc_gains.h) holds its defaults. */
typedef struct {
    asmc_real turn_rate, turn_per_speed, accel, ref_margin, v_rest, e_track, t_hold;
} asmc_aid_params;
/* Caller-allocated; zero it (or asmc_aid_rule_init) before the first call. */
typedef struct { asmc_real started, engaged, held, vd_prev, wd_prev; } asmc_aid_state;
/* engaged: 1 = apply asmc_turn_limit(turn_rate, turn_per_speed) and asmc_ramp(accel_limit). */
typedef struct { int engaged; asmc_real turn_rate, turn_per_speed, accel_limit; } asmc_aid_output;

/* Not started (the next update is the first call). ASMC_ERR_ARGUMENT for NULL. */
int asmc_aid_rule_init(asmc_aid_state *state);

/* One period: measured pose now, this period's reference, the wheel speeds applied over the period
 * that just ended, the wheel radius, the effective track track_width * track_scale [m], binding = 1
 * when asmc_turn_limit or asmc_ramp limited the command last period, dt [s]. On an error the state
 * is unchanged and *out is the last decision with the parameters' limits (engaged 0 and zero
 * limits for a NULL state or params): ASMC_ERR_ARGUMENT for NULL, dt <= 0, wheel_radius <= 0 or
 * invalid params (AidRuleParams.problems); ASMC_ERR_NONFINITE for NaN/Inf inputs. */
int asmc_aid_rule_update(asmc_aid_state *state, const asmc_aid_params *params, const asmc_pose *measured,
                         const asmc_reference *ref, const asmc_wheel_command *applied, asmc_real wheel_radius,
                         asmc_real track_eff, int binding, asmc_real dt, asmc_aid_output *out);

/* ---- The pose filter (derivations/pose_filter.py) ---------------------------------------------
 * The pose to hand the law under pose noise: the last filtered pose moved by one period of odometry on
 * this period's slip estimate (Eq. 8 on the effective track track_width * track_scale, Eq. 11 integrated
 * with v, omega, sigma held), then corrected by position_gain / heading_gain of the measured pose's
 * error. Gains in (0, 1]; 1 hands the law the measured pose (ASMC_DEFAULT_POSE_FILTER). With white pose
 * noise and an exact model a gain L keeps sqrt(L / (2 - L)) of the noise's standard deviation. Feed the
 * estimator the measured pose, the law (and the aid rule) the filtered one. */
typedef struct { asmc_real position_gain, heading_gain; } asmc_pose_filter_params;
/* Caller-allocated; zero it (or asmc_pose_filter_init) before the first call. */
typedef struct { asmc_real x, y, theta, ready; } asmc_pose_filter_state;

/* Not ready (the next update returns the measured pose). ASMC_ERR_ARGUMENT for NULL. */
int asmc_pose_filter_init(asmc_pose_filter_state *state);

/* One period: the pose measured now, the wheel speeds applied over the period that just ended, this
 * period's slip estimate (sigma, i_left, i_right, track_scale), the wheel radius and the geometric track
 * width [m], dt [s] -> *filtered (which may be measured). On an error the state is unchanged and
 * *filtered is the state's last filtered pose (untouched for a NULL state or output):
 * ASMC_ERR_ARGUMENT for NULL, dt <= 0, wheel_radius <= 0, an effective track <= 0 or gains outside
 * (0, 1]; ASMC_ERR_NONFINITE for NaN/Inf inputs. */
int asmc_pose_filter_update(asmc_pose_filter_state *state, const asmc_pose_filter_params *params,
                            const asmc_pose *measured, const asmc_wheel_command *applied,
                            const asmc_slip_estimate *slip, asmc_real wheel_radius, asmc_real track_width,
                            asmc_real dt, asmc_pose *filtered);

#ifdef __cplusplus
}
#endif

#endif /* ASMC_ESTIMATOR_H */
