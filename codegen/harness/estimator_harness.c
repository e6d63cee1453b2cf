/* SIL harness of the online slip estimator: flat double arrays in and out, so ctypes calls
 * the double and the float (-DASMC_SINGLE) builds alike. Conversions are explicit casts. */
#include <stddef.h>

#include "asmc_estimator.h"

#define IN_ROW 17  /* state[7], x_prev, y_prev, theta_prev, has_prev, x, y, theta, left, right, dt */
#define OUT_ROW 15 /* code, sigma, i_left, i_right, state[7], x_prev, y_prev, theta_prev, has_prev */
#define SEQ_IN 6   /* x, y, theta, left, right, dt */

static void params_of(const double *q, asmc_estimator_params *p)
{
    asmc_real *f = &p->lambda_sigma;
    int i;
    for (i = 0; i < 14; ++i) {
        f[i] = (asmc_real)q[i];
    }
}

static void put_state(const asmc_estimator *e, double *o)
{
    o[0] = (double)e->sigma; o[1] = (double)e->P_sigma; o[2] = (double)e->p_left; o[3] = (double)e->p_right;
    o[4] = (double)e->P_11; o[5] = (double)e->P_12; o[6] = (double)e->P_22;
    o[7] = (double)e->x_prev; o[8] = (double)e->y_prev; o[9] = (double)e->theta_prev; o[10] = (double)e->has_prev;
}

static int one(asmc_estimator *e, const double *pose_wheels_dt, double *o)
{
    asmc_pose pose;
    asmc_wheel_command wheels;
    asmc_slip_estimate est;
    int code;
    pose.x = (asmc_real)pose_wheels_dt[0]; pose.y = (asmc_real)pose_wheels_dt[1];
    pose.theta = (asmc_real)pose_wheels_dt[2];
    wheels.left = (asmc_real)pose_wheels_dt[3]; wheels.right = (asmc_real)pose_wheels_dt[4];
    wheels.scale = (asmc_real)1;
    code = asmc_estimator_update(e, &pose, &wheels, (asmc_real)pose_wheels_dt[5], &est);
    o[0] = (double)code; o[1] = (double)est.sigma; o[2] = (double)est.i_left; o[3] = (double)est.i_right;
    put_state(e, o + 4);
    return code;
}

/* asmc_estimator_init from the params row and (wheel radius, track width); its code. The params are copied
 * into the estimator, so the locals may go. */
static int init_from(const double *params, const double *vehicle, asmc_estimator *e)
{
    asmc_estimator_params p;
    asmc_vehicle v;
    params_of(params, &p);
    v.wheel_radius = (asmc_real)vehicle[0]; v.track_width = (asmc_real)vehicle[1];
    v.wheel_speed_limit = (asmc_real)1;
    return asmc_estimator_init(e, &p, &v);
}

/* The state asmc_estimator_init leaves (put_state layout, 11 doubles): the start of a stepwise
 * run through asmc_est_sil_rows, one row per period. Returns the init code. */
int asmc_est_sil_init(const double *params, const double *vehicle, double *state)
{
    asmc_estimator e;
    int code = init_from(params, vehicle, &e);
    put_state(&e, state);
    return code;
}

/* Independent rows: each sets the state, makes one update, reports. Returns the init code. */
int asmc_est_sil_rows(const double *params, const double *vehicle, int n, const double *in, double *out)
{
    asmc_estimator e;
    int k, code = init_from(params, vehicle, &e);
    for (k = 0; k < n; ++k) {
        const double *r = in + (size_t)k * IN_ROW;
        asmc_real *s = &e.sigma;
        int i;
        for (i = 0; i < 7; ++i) {
            s[i] = (asmc_real)r[i];
        }
        e.x_prev = (asmc_real)r[7]; e.y_prev = (asmc_real)r[8]; e.theta_prev = (asmc_real)r[9];
        e.has_prev = r[10] != 0.0;
        (void)one(&e, r + 11, out + (size_t)k * OUT_ROW);
    }
    return code;
}

/* A sequence from init: row k is the pose measured at step k and the wheels held before it. */
int asmc_est_sil_sequence(const double *params, const double *vehicle, int n, const double *in, double *out)
{
    asmc_estimator e;
    int k, code = init_from(params, vehicle, &e);
    for (k = 0; k < n; ++k) {
        (void)one(&e, in + (size_t)k * SEQ_IN, out + (size_t)k * OUT_ROW);
    }
    return code;
}

/* NULL arguments: each call must return ASMC_ERR_ARGUMENT and write zero slip where it can. */
int asmc_est_sil_null_checks(void)
{
    asmc_estimator e;
    asmc_estimator_params p = {0.95, 0.998, 0.05, 0.05, 0.2, 100, 0.5, -0.5, 0.899, 0, 0, 0, 10, 10};
    asmc_vehicle v = {0.3, 1.0, 2.5};
    asmc_pose pose = {0, 0, 0};
    asmc_wheel_command w = {1, 1, 1};
    asmc_slip_estimate out = {1, 1, 1, 1, 0};
    int bad = 0;
    bad += asmc_estimator_init(NULL, &p, &v) != ASMC_ERR_ARGUMENT;
    bad += asmc_estimator_init(&e, NULL, &v) != ASMC_ERR_ARGUMENT;
    bad += asmc_estimator_update(&e, &pose, &w, (asmc_real)0.01, &out) != ASMC_ERR_ARGUMENT; /* not ready */
    bad += out.sigma != 0 || out.i_left != 0 || out.i_right != 0;
    bad += asmc_estimator_init(&e, &p, NULL) != ASMC_ERR_ARGUMENT;
    bad += asmc_estimator_init(&e, &p, &v) != ASMC_OK;
    bad += asmc_estimator_update(NULL, &pose, &w, (asmc_real)0.01, &out) != ASMC_ERR_ARGUMENT;
    bad += asmc_estimator_update(&e, NULL, &w, (asmc_real)0.01, &out) != ASMC_ERR_ARGUMENT;
    bad += asmc_estimator_update(&e, &pose, NULL, (asmc_real)0.01, &out) != ASMC_ERR_ARGUMENT;
    bad += asmc_estimator_update(&e, &pose, &w, (asmc_real)0.01, NULL) != ASMC_ERR_ARGUMENT;
    return bad;
}
