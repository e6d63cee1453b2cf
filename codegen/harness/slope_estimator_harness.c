/* SIL harness of the IMU estimator (asmc_estimator_init_imu, _set_reference, _update_imu): flat
 * double arrays in and out, so ctypes calls the double and the float (-DASMC_SINGLE) builds alike.
 * Row layouts: codegen/binding.py (SLOPE_IN, SLOPE_OUT, SLOPE_SEQUENCE_IN). */
#include <stddef.h>

#include "antislip_smc_gains.h"
#include "asmc_estimator.h"

#define NS ASMC_SLOPE_STATE_LEN
#define SEQ_IN 11             /* x, y, theta, g_x, g_y, g_z, left, right, dt, v_d, omega_d */
#define IN_ROW (NS + SEQ_IN)  /* state, then a sequence row */
#define OUT_ROW (6 + NS)      /* code, sigma, i_left, i_right, track_scale, x_eff, new state */

static int init(asmc_estimator *e, const double *params, const double *vehicle)
{
    asmc_slope_estimator_params p;
    asmc_real *f = (asmc_real *)(void *)&p;
    asmc_vehicle v;
    int i;
    for (i = 0; i < ASMC_SLOPE_PARAMS_LEN; ++i) {
        f[i] = (asmc_real)params[i];
    }
    v.wheel_radius = (asmc_real)vehicle[0]; v.track_width = (asmc_real)vehicle[1];
    v.wheel_speed_limit = (asmc_real)1;
    return asmc_estimator_init_imu(e, &p, &v);
}

static void put_state(const asmc_estimator *e, double *o)
{
    int i;
    for (i = 0; i < NS; ++i) {
        o[i] = (double)e->slope.args[i];
    }
}

/* One period: set_reference, then (if it succeeded) update_imu; the row's code is the first error. */
static void one(asmc_estimator *e, const double *r, double *o)
{
    asmc_pose pose;
    asmc_real g[3];
    asmc_wheel_command wheels;
    asmc_slip_estimate est;
    asmc_real x_eff;
    int code;
    pose.x = (asmc_real)r[0]; pose.y = (asmc_real)r[1]; pose.theta = (asmc_real)r[2];
    g[0] = (asmc_real)r[3]; g[1] = (asmc_real)r[4]; g[2] = (asmc_real)r[5];
    wheels.left = (asmc_real)r[6]; wheels.right = (asmc_real)r[7]; wheels.scale = (asmc_real)1;
    code = asmc_estimator_set_reference(e, (asmc_real)r[9], (asmc_real)r[10]);
    if (code == ASMC_OK) {
        code = asmc_estimator_update_imu(e, &pose, g, &wheels, (asmc_real)r[8], &est);
    } else {
        asmc_real no_gravity[3] = {0, 0, 0};
        (void)asmc_estimator_update_imu(e, &pose, no_gravity, &wheels, (asmc_real)r[8], &est); /* last good */
    }
    (void)asmc_estimator_yaw_share(e, &x_eff);
    o[0] = (double)code; o[1] = (double)est.sigma; o[2] = (double)est.i_left; o[3] = (double)est.i_right;
    o[4] = (double)est.track_scale; o[5] = (double)x_eff;
    put_state(e, o + 6);
}

/* The state asmc_estimator_init_imu leaves (NS doubles). Returns the init code. */
int asmc_slope_sil_init(const double *params, const double *vehicle, double *state)
{
    asmc_estimator e;
    int code = init(&e, params, vehicle);
    put_state(&e, state);
    return code;
}

/* Independent rows: each sets the state, makes one period, reports. Returns the init code. */
int asmc_slope_sil_rows(const double *params, const double *vehicle, int n, const double *in, double *out)
{
    asmc_estimator e;
    int k, i, code = init(&e, params, vehicle);
    for (k = 0; k < n; ++k) {
        const double *r = in + (size_t)k * IN_ROW;
        for (i = 0; i < NS; ++i) {
            e.slope.args[i] = (asmc_real)r[i];
        }
        one(&e, r + NS, out + (size_t)k * OUT_ROW);
    }
    return code;
}

/* A sequence from init: row k is this period's pose, gravity, the wheels held before it, dt, reference. */
int asmc_slope_sil_sequence(const double *params, const double *vehicle, int n, const double *in, double *out)
{
    asmc_estimator e;
    int k, code = init(&e, params, vehicle);
    for (k = 0; k < n; ++k) {
        one(&e, in + (size_t)k * SEQ_IN, out + (size_t)k * OUT_ROW);
    }
    return code;
}

/* The initializers of antislip_smc_gains.h (tuned, then naive: 2 x ASMC_SLOPE_PARAMS_LEN doubles). */
void asmc_slope_sil_header_params(double *out)
{
    static const asmc_slope_estimator_params tuned = ASMC_TUNED_SLOPE_ESTIMATOR_PARAMS;
    static const asmc_slope_estimator_params naive = ASMC_NAIVE_SLOPE_ESTIMATOR_PARAMS;
    const asmc_real *a = (const asmc_real *)(const void *)&tuned, *b = (const asmc_real *)(const void *)&naive;
    int i;
    for (i = 0; i < ASMC_SLOPE_PARAMS_LEN; ++i) {
        out[i] = (double)a[i];
        out[ASMC_SLOPE_PARAMS_LEN + i] = (double)b[i];
    }
}

/* NULL arguments and call order (with ASMC_TUNED_SLOPE_ESTIMATOR_PARAMS): each call must return
 * its code; 0 when all do. */
int asmc_slope_sil_null_checks(void)
{
    asmc_estimator e;
    asmc_slope_estimator_params p = ASMC_TUNED_SLOPE_ESTIMATOR_PARAMS;
    asmc_vehicle v = {0.3, 1.0, 2.5};
    asmc_pose pose = {0, 0, 0};
    asmc_real g[3] = {0, 0, -1};
    asmc_wheel_command w = {1, 1, 1};
    asmc_slip_estimate out = {1, 1, 1, 1, 1};
    asmc_real x_eff = 1;
    int bad = 0;
    bad += asmc_estimator_init_imu(NULL, &p, &v) != ASMC_ERR_ARGUMENT;
    bad += asmc_estimator_init_imu(&e, NULL, &v) != ASMC_ERR_ARGUMENT;
    bad += asmc_estimator_set_reference(&e, 1, 0) != ASMC_OK;
    bad += asmc_estimator_update_imu(&e, &pose, g, &w, (asmc_real)0.01, &out) != ASMC_ERR_ARGUMENT; /* not ready */
    bad += out.sigma != 0 || out.i_left != 0 || out.i_right != 0 || out.track_scale != 1;
    bad += asmc_estimator_yaw_share(&e, &x_eff) != ASMC_OK || x_eff != 0;
    bad += asmc_estimator_init_imu(&e, &p, NULL) != ASMC_ERR_ARGUMENT;
    bad += asmc_estimator_init_imu(&e, &p, &v) != ASMC_OK;
    bad += asmc_estimator_update_imu(&e, &pose, g, &w, (asmc_real)0.01, &out) != ASMC_ERR_ARGUMENT; /* no reference */
    bad += asmc_estimator_set_reference(NULL, 1, 0) != ASMC_ERR_ARGUMENT;
    bad += asmc_estimator_set_reference(&e, 1, 0) != ASMC_OK;
    bad += asmc_estimator_update_imu(NULL, &pose, g, &w, (asmc_real)0.01, &out) != ASMC_ERR_ARGUMENT;
    bad += asmc_estimator_update_imu(&e, NULL, g, &w, (asmc_real)0.01, &out) != ASMC_ERR_ARGUMENT;
    bad += asmc_estimator_update_imu(&e, &pose, NULL, &w, (asmc_real)0.01, &out) != ASMC_ERR_ARGUMENT;
    bad += asmc_estimator_update_imu(&e, &pose, g, NULL, (asmc_real)0.01, &out) != ASMC_ERR_ARGUMENT;
    bad += asmc_estimator_update_imu(&e, &pose, g, &w, (asmc_real)0.01, NULL) != ASMC_ERR_ARGUMENT;
    bad += asmc_estimator_yaw_share(NULL, &x_eff) != ASMC_ERR_ARGUMENT;
    bad += asmc_estimator_yaw_share(&e, NULL) != ASMC_ERR_ARGUMENT;
    bad += asmc_estimator_update_imu(&e, &pose, g, &w, (asmc_real)0.01, &out) != ASMC_OK;
    return bad;
}
