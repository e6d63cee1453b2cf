/*
 * asmc_estimator.c: online slip estimator wrapper (hand-written template codegen/api/).
 *     Estimator expressions sha256:
 *     b6c01f2d5d3677d5054061bacd840590ff38e57bc5813ba33aa3d87d7f51de0e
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
/* Hand-written wrapper around the generated estimator period (asmc_estimator_casadi.c):
 * argument checks, state handling and error codes. No arithmetic of the estimator lives here. */
#include <stddef.h>

#include "asmc_estimator.h"
#include "asmc_estimator_casadi.h"
#include "asmc_internal.h"

#define ASMC_EST_ATLEAST1(n) ((n) > 0 ? (n) : 1)

static int est_all_finite(const asmc_real *x, int n)
{
    int i;
    for (i = 0; i < n; ++i) {
        if (!isfinite(x[i])) {
            return 0;
        }
    }
    return 1;
}

/* The checks of EstimatorParams.problems (derivations/estimator_numeric.py). */
static int params_valid(const asmc_estimator_params *q)
{
    const asmc_real *v = &q->lambda_sigma;
    if (!est_all_finite(v, (int)(sizeof(*q) / sizeof(asmc_real)))) {
        return 0;
    }
    if (!(q->lambda_sigma > 0) || !(q->lambda_sigma <= 1) || !(q->lambda_p > 0) || !(q->lambda_p <= 1)) {
        return 0;
    }
    if (!(q->v_min > 0) || !(q->gate_position > 0) || !(q->gate_heading > 0) || !(q->cov_max > 0)
        || !(q->sigma_max > 0) || !(q->P0_sigma > 0) || !(q->P0_p > 0)) {
        return 0;
    }
    if (!(q->i_min < q->i_max) || !(q->i_max < 1)) {
        return 0;
    }
    if (!(q->P0_sigma <= q->cov_max) || !(q->P0_p <= q->cov_max) || !(ASMC_FABS(q->sigma0) <= q->sigma_max)) {
        return 0;
    }
    return q->i_left0 >= q->i_min && q->i_left0 <= q->i_max && q->i_right0 >= q->i_min && q->i_right0 <= q->i_max;
}

static void write_estimate(const asmc_estimator *est, asmc_slip_estimate *out)
{
    if (est == NULL || !est->ready) {
        out->sigma = ASMC_R(0.0);
        out->i_left = ASMC_R(0.0);
        out->i_right = ASMC_R(0.0);
        out->track_scale = ASMC_R(1.0);
        out->x_eff = ASMC_R(0.0);
        return;
    }
    out->sigma = est->sigma;
    out->i_left = ASMC_R(1.0) - est->p_left;
    out->i_right = ASMC_R(1.0) - est->p_right;
    out->track_scale = ASMC_R(1.0);
    out->x_eff = ASMC_R(0.0);
}

int asmc_estimator_init(asmc_estimator *est, const asmc_estimator_params *params,
                        const asmc_vehicle *vehicle)
{
    if (est == NULL) {
        return ASMC_ERR_ARGUMENT;
    }
    est->ready = 0;
    est->has_prev = 0;
    if (params == NULL || vehicle == NULL || !params_valid(params) || !isfinite(vehicle->wheel_radius)
        || !isfinite(vehicle->track_width) || !(vehicle->wheel_radius > 0) || !(vehicle->track_width > 0)) {
        return ASMC_ERR_ARGUMENT;
    }
    est->params = *params;
    est->wheel_radius = vehicle->wheel_radius;
    est->track_width = vehicle->track_width;
    est->sigma = params->sigma0;
    est->P_sigma = params->P0_sigma;
    est->p_left = ASMC_R(1.0) - params->i_left0;
    est->p_right = ASMC_R(1.0) - params->i_right0;
    est->P_11 = params->P0_p;
    est->P_12 = ASMC_R(0.0);
    est->P_22 = params->P0_p;
    est->x_prev = ASMC_R(0.0);
    est->y_prev = ASMC_R(0.0);
    est->theta_prev = ASMC_R(0.0);
    est->ready = 1;
    return ASMC_OK;
}

int asmc_estimator_update(asmc_estimator *est, const asmc_pose *measured,
                          const asmc_wheel_command *applied, asmc_real dt, asmc_slip_estimate *out)
{
    asmc_real state[7], meas[9], veh[2], par[9], res_out[10];
    const asmc_real *arg[ASMC_EST_ATLEAST1(asmc_estimator_step_SZ_ARG)];
    asmc_real *res[ASMC_EST_ATLEAST1(asmc_estimator_step_SZ_RES)];
    int iw[ASMC_EST_ATLEAST1(asmc_estimator_step_SZ_IW)];
    asmc_real w[ASMC_EST_ATLEAST1(asmc_estimator_step_SZ_W)];

    if (out == NULL) {
        return ASMC_ERR_ARGUMENT;
    }
    write_estimate(est, out); /* the last good estimate, whatever happens below */
    if (est == NULL || measured == NULL || applied == NULL) {
        return ASMC_ERR_ARGUMENT;
    }
    meas[0] = est->x_prev; meas[1] = est->y_prev; meas[2] = est->theta_prev;
    meas[3] = measured->x; meas[4] = measured->y; meas[5] = measured->theta;
    meas[6] = applied->left; meas[7] = applied->right; meas[8] = dt;
    if (!est_all_finite(meas + 3, 6)) {
        return ASMC_ERR_NONFINITE;
    }
    if (!est->ready || !(dt > 0)) {
        return ASMC_ERR_ARGUMENT;
    }
    if (!est->has_prev) {
        est->x_prev = measured->x;
        est->y_prev = measured->y;
        est->theta_prev = measured->theta;
        est->has_prev = 1;
        return ASMC_OK;
    }
    /* Argument order of derivations.to_casadi.estimator_casadi. */
    state[0] = est->sigma; state[1] = est->P_sigma; state[2] = est->p_left; state[3] = est->p_right;
    state[4] = est->P_11; state[5] = est->P_12; state[6] = est->P_22;
    veh[0] = est->wheel_radius; veh[1] = est->track_width;
    par[0] = est->params.lambda_sigma; par[1] = est->params.lambda_p; par[2] = est->params.v_min;
    par[3] = est->params.gate_position; par[4] = est->params.gate_heading; par[5] = est->params.cov_max;
    par[6] = est->params.sigma_max; par[7] = est->params.i_min; par[8] = est->params.i_max;
    arg[0] = state; arg[1] = meas; arg[2] = veh; arg[3] = par;
    res[0] = res_out;
    (void)asmc_estimator_step(arg, res, iw, w, 0);
    if (!est_all_finite(res_out, 7)) {
        return ASMC_ERR_NONFINITE;
    }
    est->sigma = res_out[0]; est->P_sigma = res_out[1]; est->p_left = res_out[2]; est->p_right = res_out[3];
    est->P_11 = res_out[4]; est->P_12 = res_out[5]; est->P_22 = res_out[6];
    est->x_prev = measured->x;
    est->y_prev = measured->y;
    est->theta_prev = measured->theta;
    write_estimate(est, out);
    return ASMC_OK;
}

/* ---- The IMU estimator ------------------------------------------------------------------ */

#ifdef ASMC_SINGLE
#define ASMC_EST_FLOOR(x) floorf(x)
#else
#define ASMC_EST_FLOOR(x) floor(x)
#endif

/* The parameter struct is copied as one array: no padding (a compile-time check). */
typedef char asmc_slope_params_are_one_array[
    sizeof(asmc_slope_estimator_params) == ASMC_SLOPE_PARAMS_LEN * sizeof(asmc_real) ? 1 : -1];

static int is_integer_in(asmc_real v, asmc_real low, asmc_real high)
{
    return v >= low && v <= high && ASMC_EST_FLOOR(v) == v;
}

/* The checks of SlopeEstimatorParams.problems (derivations/slope_estimator_numeric.py). */
static int slope_params_valid(const asmc_slope_estimator_params *q)
{
    int i;
    if (!est_all_finite((const asmc_real *)(const void *)q, ASMC_SLOPE_PARAMS_LEN)) {
        return 0;
    }
    for (i = 0; i < ASMC_SLOPE_COEFFICIENTS; ++i) {
        if (q->prior_std[i] < 0) {
            return 0;
        }
    }
    if (!(q->tau_revert > 0) || !(q->nis_gate > 0) || !(q->spin_gate > 0) || !(q->tau_fallback > 0)
        || !(q->tau_return > 0) || !(q->v_min > 0) || !(q->lat_floor > 0) || !(q->fwd_floor > 0)
        || !(q->head_floor > 0) || !(q->bound_std > 0) || !(q->sigma_max > 0) || !(q->chi_min > 0)
        || !(q->i_max > 0) || !(q->v_floor > 0) || !(q->creep_v0 > 0) || !(q->gravity_tolerance > 0)) {
        return 0;
    }
    if (q->tau_body < 0 || q->start_hold < 0 || q->pos_std < 0 || q->head_std < 0) {
        return 0;
    }
    if (!is_integer_in(q->window, ASMC_R(2.0), q->window) || !is_integer_in(q->unfit_windows, ASMC_R(1.0), q->unfit_windows)
        || !is_integer_in(q->unfit_memory, ASMC_R(1.0), (asmc_real)ASMC_SLOPE_HISTORY)
        || !is_integer_in(q->refit_windows, ASMC_R(1.0), q->refit_windows)
        || !is_integer_in(q->instrumental, ASMC_R(0.0), ASMC_R(2.0))) {
        return 0;
    }
    return q->chi_min < q->chi_max && q->i_max < 1 && q->unfit_windows <= q->unfit_memory;
}

static int slope_ready(const asmc_estimator *est)
{
    return est != NULL && est->slope.args[ASMC_SLOPE_READY] > ASMC_R(0.5);
}

static void slope_write_estimate(const asmc_estimator *est, asmc_slip_estimate *out)
{
    if (!slope_ready(est)) {
        out->sigma = ASMC_R(0.0);
        out->i_left = ASMC_R(0.0);
        out->i_right = ASMC_R(0.0);
        out->track_scale = ASMC_R(1.0);
        out->x_eff = ASMC_R(0.0);
        return;
    }
    out->sigma = est->slope.args[ASMC_SLOPE_OUT_SIGMA];
    out->i_left = est->slope.args[ASMC_SLOPE_OUT_I_LEFT];
    out->i_right = est->slope.args[ASMC_SLOPE_OUT_I_RIGHT];
    out->track_scale = est->slope.args[ASMC_SLOPE_OUT_CHI];
    out->x_eff = est->slope.args[ASMC_SLOPE_OUT_X_EFF]; /* the look-ahead schedule's input */
}

int asmc_estimator_init_imu(asmc_estimator *est, const asmc_slope_estimator_params *params,
                            const asmc_vehicle *vehicle)
{
    asmc_real *a;
    const asmc_real *q;
    const asmc_real *arg[ASMC_EST_ATLEAST1(asmc_slope_estimator_start_SZ_ARG)];
    asmc_real *res[ASMC_EST_ATLEAST1(asmc_slope_estimator_start_SZ_RES)];
    int iw[ASMC_EST_ATLEAST1(asmc_slope_estimator_start_SZ_IW)];
    asmc_real w[ASMC_EST_ATLEAST1(asmc_slope_estimator_start_SZ_W)];
    int i;

    if (est == NULL) {
        return ASMC_ERR_ARGUMENT;
    }
    a = est->slope.args;
    for (i = 0; i < ASMC_SLOPE_ARGS_LEN; ++i) {
        a[i] = ASMC_R(0.0); /* ready = 0 */
    }
    est->slope.has_reference = 0;
    if (params == NULL || vehicle == NULL || !slope_params_valid(params) || !isfinite(vehicle->wheel_radius)
        || !isfinite(vehicle->track_width) || !(vehicle->wheel_radius > 0) || !(vehicle->track_width > 0)) {
        return ASMC_ERR_ARGUMENT;
    }
    q = (const asmc_real *)(const void *)params; /* one array in PARAM_NAMES order (checked at generation) */
    for (i = 0; i < ASMC_SLOPE_PARAMS_LEN; ++i) {
        a[ASMC_SLOPE_PARAMS + i] = q[i];
    }
    a[ASMC_SLOPE_VEHICLE] = vehicle->wheel_radius;
    a[ASMC_SLOPE_VEHICLE + 1] = vehicle->track_width;
    arg[0] = a + ASMC_SLOPE_PARAMS;
    res[0] = a; /* the state: the start of args */
    (void)asmc_slope_estimator_start(arg, res, iw, w, 0);
    if (!est_all_finite(a, ASMC_SLOPE_STATE_LEN)) {
        a[ASMC_SLOPE_READY] = ASMC_R(0.0);
        return ASMC_ERR_NONFINITE;
    }
    return ASMC_OK;
}

int asmc_estimator_set_reference(asmc_estimator *est, asmc_real v_d, asmc_real omega_d)
{
    if (est == NULL) {
        return ASMC_ERR_ARGUMENT;
    }
    if (!isfinite(v_d) || !isfinite(omega_d)) {
        return ASMC_ERR_NONFINITE;
    }
    est->slope.args[ASMC_SLOPE_MEASUREMENT + 9] = v_d;
    est->slope.args[ASMC_SLOPE_MEASUREMENT + 10] = omega_d;
    est->slope.has_reference = 1;
    return ASMC_OK;
}

int asmc_estimator_update_imu(asmc_estimator *est, const asmc_pose *measured,
                              const asmc_real gravity_body[3], const asmc_wheel_command *applied,
                              asmc_real dt, asmc_slip_estimate *out)
{
    asmc_real m[9], norm, res_out[ASMC_SLOPE_OUT_LEN];
    const asmc_real *arg[ASMC_EST_ATLEAST1(asmc_slope_estimator_step_SZ_ARG)];
    asmc_real *res[ASMC_EST_ATLEAST1(asmc_slope_estimator_step_SZ_RES)];
    int iw[ASMC_EST_ATLEAST1(asmc_slope_estimator_step_SZ_IW)];
    asmc_real w[ASMC_EST_ATLEAST1(asmc_slope_estimator_step_SZ_W)];
    asmc_real *a;
    int i;

    if (out == NULL) {
        return ASMC_ERR_ARGUMENT;
    }
    slope_write_estimate(est, out); /* the last good estimate, whatever happens below */
    if (est == NULL || measured == NULL || gravity_body == NULL || applied == NULL || !est->slope.has_reference) {
        return ASMC_ERR_ARGUMENT;
    }
    a = est->slope.args;
    /* The measurement part of derivations.slope_estimator.MEASUREMENT (v_d, omega_d follow: set_reference). */
    m[0] = measured->x; m[1] = measured->y; m[2] = measured->theta;
    m[3] = gravity_body[0]; m[4] = gravity_body[1]; m[5] = gravity_body[2];
    m[6] = applied->left; m[7] = applied->right; m[8] = dt;
    if (!est_all_finite(m, 9)) {
        return ASMC_ERR_NONFINITE;
    }
    if (!slope_ready(est) || !(dt > 0)) {
        return ASMC_ERR_ARGUMENT;
    }
    norm = ASMC_SQRT(m[3] * m[3] + m[4] * m[4] + m[5] * m[5]);
    if (!(ASMC_FABS(norm - ASMC_R(1.0)) <= a[ASMC_SLOPE_GRAVITY_TOLERANCE])) {
        return ASMC_ERR_GRAVITY;
    }
    for (i = 0; i < 9; ++i) {
        a[ASMC_SLOPE_MEASUREMENT + i] = m[i]; /* an input slot, not state */
    }
    arg[0] = a;
    res[0] = res_out;
    (void)asmc_slope_estimator_step(arg, res, iw, w, 0);
    if (!est_all_finite(res_out, ASMC_SLOPE_OUT_LEN)) {
        return ASMC_ERR_NONFINITE;
    }
    for (i = 0; i < ASMC_SLOPE_STATE_LEN; ++i) {
        a[i] = res_out[i]; /* the new state comes first in the output */
    }
    slope_write_estimate(est, out);
    return ASMC_OK;
}

int asmc_estimator_yaw_share(const asmc_estimator *est, asmc_real *x_eff)
{
    if (est == NULL || x_eff == NULL) {
        return ASMC_ERR_ARGUMENT;
    }
    *x_eff = slope_ready(est) ? est->slope.args[ASMC_SLOPE_OUT_X_EFF] : ASMC_R(0.0);
    return ASMC_OK;
}

/* ---- The look-ahead schedule ---------------------------------------------------------------- */

int asmc_lookahead_gain(asmc_real c0, asmc_real x_eff, asmc_real *c)
{
    asmc_real in[2], gain;
    const asmc_real *arg[ASMC_EST_ATLEAST1(asmc_lookahead_step_SZ_ARG)];
    asmc_real *res[ASMC_EST_ATLEAST1(asmc_lookahead_step_SZ_RES)];
    int iw[ASMC_EST_ATLEAST1(asmc_lookahead_step_SZ_IW)];
    asmc_real w[ASMC_EST_ATLEAST1(asmc_lookahead_step_SZ_W)];

    if (c == NULL) {
        return ASMC_ERR_ARGUMENT;
    }
    /* Argument order of derivations.field_loop.LOOKAHEAD_ARGS. */
    in[0] = c0;
    in[1] = x_eff;
    if (!est_all_finite(in, 2)) {
        return ASMC_ERR_NONFINITE;
    }
    if (!(c0 > 0)) {
        return ASMC_ERR_GAINS;
    }
    arg[0] = in;
    res[0] = &gain;
    (void)asmc_lookahead_step(arg, res, iw, w, 0);
    if (!est_all_finite(&gain, 1) || !(gain > 0)) { /* 1/c0 overflowed: the gain came out 0 or NaN */
        return ASMC_ERR_NONFINITE;
    }
    *c = gain;
    return ASMC_OK;
}

/* ---- The start-up aid rule ------------------------------------------------------------------ */

/* The checks of AidRuleParams.problems (derivations/field_loop.py). */
static int aid_params_valid(const asmc_aid_params *q)
{
    if (!est_all_finite((const asmc_real *)(const void *)q, (int)(sizeof(*q) / sizeof(asmc_real)))) {
        return 0;
    }
    if (q->turn_rate < 0 || q->turn_per_speed < 0 || q->t_hold < 0) {
        return 0;
    }
    return q->accel > 0 && q->ref_margin > 0 && q->v_rest > 0 && q->e_track > 0;
}

int asmc_aid_rule_init(asmc_aid_state *state)
{
    if (state == NULL) {
        return ASMC_ERR_ARGUMENT;
    }
    state->started = ASMC_R(0.0);
    state->engaged = ASMC_R(0.0);
    state->held = ASMC_R(0.0);
    state->vd_prev = ASMC_R(0.0);
    state->wd_prev = ASMC_R(0.0);
    return ASMC_OK;
}

int asmc_aid_rule_update(asmc_aid_state *state, const asmc_aid_params *params, const asmc_pose *measured,
                         const asmc_reference *ref, const asmc_wheel_command *applied, asmc_real wheel_radius,
                         asmc_real track_eff, int binding, asmc_real dt, asmc_aid_output *out)
{
    /* 5 state fields, 12 inputs, then the parameters (their count from the struct). */
    enum { AID_PARAM_COUNT = (int)(sizeof(asmc_aid_params) / sizeof(asmc_real)) };
    asmc_real in[17 + AID_PARAM_COUNT], res_out[9];
    const asmc_real *arg[ASMC_EST_ATLEAST1(asmc_aid_rule_step_SZ_ARG)];
    asmc_real *res[ASMC_EST_ATLEAST1(asmc_aid_rule_step_SZ_RES)];
    int iw[ASMC_EST_ATLEAST1(asmc_aid_rule_step_SZ_IW)];
    asmc_real w[ASMC_EST_ATLEAST1(asmc_aid_rule_step_SZ_W)];
    const asmc_real *q;
    int i;

    if (out == NULL) {
        return ASMC_ERR_ARGUMENT;
    }
    out->engaged = 0;
    out->turn_rate = ASMC_R(0.0);
    out->turn_per_speed = ASMC_R(0.0);
    out->accel_limit = ASMC_R(0.0);
    if (state == NULL || params == NULL) {
        return ASMC_ERR_ARGUMENT;
    }
    out->engaged = state->engaged > ASMC_R(0.5); /* the last decision, whatever happens below */
    out->turn_rate = params->turn_rate;
    out->turn_per_speed = params->turn_per_speed;
    out->accel_limit = params->accel;
    if (measured == NULL || ref == NULL || applied == NULL) {
        return ASMC_ERR_ARGUMENT;
    }
    /* Argument order of derivations.field_loop.AID_ARGS: state, inputs, parameters. */
    in[0] = state->started; in[1] = state->engaged; in[2] = state->held; in[3] = state->vd_prev;
    in[4] = state->wd_prev;
    in[5] = measured->x; in[6] = measured->y; in[7] = ref->x; in[8] = ref->y; in[9] = ref->v; in[10] = ref->omega;
    in[11] = applied->left; in[12] = applied->right; in[13] = wheel_radius; in[14] = track_eff;
    in[15] = binding ? ASMC_R(1.0) : ASMC_R(0.0); in[16] = dt;
    q = (const asmc_real *)(const void *)params;
    for (i = 0; i < AID_PARAM_COUNT; ++i) {
        in[17 + i] = q[i];
    }
    if (!est_all_finite(in + 5, 12)) {
        return ASMC_ERR_NONFINITE;
    }
    if (!(dt > 0) || !(wheel_radius > 0) || !aid_params_valid(params)) {
        return ASMC_ERR_ARGUMENT;
    }
    arg[0] = in;
    res[0] = res_out;
    (void)asmc_aid_rule_step(arg, res, iw, w, 0);
    if (!est_all_finite(res_out, 9)) {
        return ASMC_ERR_NONFINITE;
    }
    state->started = res_out[0]; state->engaged = res_out[1]; state->held = res_out[2];
    state->vd_prev = res_out[3]; state->wd_prev = res_out[4];
    out->engaged = res_out[5] > ASMC_R(0.5);
    out->turn_rate = res_out[6];
    out->turn_per_speed = res_out[7];
    out->accel_limit = res_out[8];
    return ASMC_OK;
}

/* ---- The pose filter ------------------------------------------------------------------------ */

int asmc_pose_filter_init(asmc_pose_filter_state *state)
{
    if (state == NULL) {
        return ASMC_ERR_ARGUMENT;
    }
    state->x = ASMC_R(0.0);
    state->y = ASMC_R(0.0);
    state->theta = ASMC_R(0.0);
    state->ready = ASMC_R(0.0);
    return ASMC_OK;
}

/* The last filtered pose (the state's) into *filtered: what an error leaves there. */
static int pose_filter_last(const asmc_pose_filter_state *state, asmc_pose *filtered, int code)
{
    filtered->x = state->x;
    filtered->y = state->y;
    filtered->theta = state->theta;
    return code;
}

int asmc_pose_filter_update(asmc_pose_filter_state *state, const asmc_pose_filter_params *params,
                            const asmc_pose *measured, const asmc_wheel_command *applied,
                            const asmc_slip_estimate *slip, asmc_real wheel_radius, asmc_real track_width,
                            asmc_real dt, asmc_pose *filtered)
{
    /* Argument order of derivations.pose_filter.POSE_FILTER_ARGS: state 4, inputs 11, gains 2. Every input
     * is read before *filtered is written, so filtered may be measured. */
    asmc_real in[17], res_out[7];
    const asmc_real *arg[ASMC_EST_ATLEAST1(asmc_pose_filter_step_SZ_ARG)];
    asmc_real *res[ASMC_EST_ATLEAST1(asmc_pose_filter_step_SZ_RES)];
    int iw[ASMC_EST_ATLEAST1(asmc_pose_filter_step_SZ_IW)];
    asmc_real w[ASMC_EST_ATLEAST1(asmc_pose_filter_step_SZ_W)];

    if (state == NULL || filtered == NULL) {
        return ASMC_ERR_ARGUMENT;
    }
    if (params == NULL || measured == NULL || applied == NULL || slip == NULL) {
        return pose_filter_last(state, filtered, ASMC_ERR_ARGUMENT);
    }
    in[0] = state->x; in[1] = state->y; in[2] = state->theta; in[3] = state->ready;
    in[4] = measured->x; in[5] = measured->y; in[6] = measured->theta;
    in[7] = applied->left; in[8] = applied->right;
    in[9] = slip->sigma; in[10] = slip->i_left; in[11] = slip->i_right;
    in[12] = wheel_radius; in[13] = track_width * slip->track_scale; in[14] = dt;
    in[15] = params->position_gain; in[16] = params->heading_gain;
    if (!est_all_finite(in + 4, 11)) { /* the inputs; NaN or Inf gains fail the range check below */
        return pose_filter_last(state, filtered, ASMC_ERR_NONFINITE);
    }
    if (!(dt > 0) || !(wheel_radius > 0) || !(in[13] > 0) || !(in[15] > 0) || !(in[15] <= ASMC_R(1.0))
        || !(in[16] > 0) || !(in[16] <= ASMC_R(1.0))) {
        return pose_filter_last(state, filtered, ASMC_ERR_ARGUMENT);
    }
    arg[0] = in;
    res[0] = res_out;
    (void)asmc_pose_filter_step(arg, res, iw, w, 0);
    if (!est_all_finite(res_out, 7)) {
        return pose_filter_last(state, filtered, ASMC_ERR_NONFINITE);
    }
    state->x = res_out[0]; state->y = res_out[1]; state->theta = res_out[2]; state->ready = res_out[3];
    filtered->x = res_out[4]; filtered->y = res_out[5]; filtered->theta = res_out[6];
    return ASMC_OK;
}
