/* SIL harness of the start-up aid rule (asmc_aid_rule_update): flat double arrays in and out, so
 * ctypes calls the double and the float (-DASMC_SINGLE) builds alike. A row is
 * derivations.field_loop.AID_ARGS (state 5, X_p, Y_p, X_d, Y_d, v_d, omega_d, omega_L, omega_R, R_c,
 * b_eff, binding, dt, params N_PARAMS); out = code, engaged, turn_rate, turn_per_speed, accel_limit, new state 5. */
#include <stddef.h>

#include "antislip_smc_gains.h"
#include "asmc_estimator.h"

#define N_PARAMS ((int)(sizeof(asmc_aid_params) / sizeof(asmc_real)))
#define IN_ROW (17 + N_PARAMS)
#define OUT_ROW 10

void asmc_aid_sil_rows(int n, const double *in, double *out, int *codes)
{
    int k, i;
    for (k = 0; k < n; ++k) {
        const double *r = in + (size_t)k * IN_ROW;
        double *o = out + (size_t)k * OUT_ROW;
        asmc_aid_state s;
        asmc_aid_params p;
        asmc_real *f = (asmc_real *)(void *)&p;
        asmc_pose pose;
        asmc_reference ref;
        asmc_wheel_command wheels;
        asmc_aid_output a;
        s.started = (asmc_real)r[0]; s.engaged = (asmc_real)r[1]; s.held = (asmc_real)r[2];
        s.vd_prev = (asmc_real)r[3]; s.wd_prev = (asmc_real)r[4];
        pose.x = (asmc_real)r[5]; pose.y = (asmc_real)r[6]; pose.theta = (asmc_real)0;
        ref.x = (asmc_real)r[7]; ref.y = (asmc_real)r[8]; ref.theta = (asmc_real)0;
        ref.v = (asmc_real)r[9]; ref.omega = (asmc_real)r[10];
        wheels.left = (asmc_real)r[11]; wheels.right = (asmc_real)r[12]; wheels.scale = (asmc_real)1;
        for (i = 0; i < N_PARAMS; ++i) {
            f[i] = (asmc_real)r[17 + i];
        }
        codes[k] = asmc_aid_rule_update(&s, &p, &pose, &ref, &wheels, (asmc_real)r[13], (asmc_real)r[14],
                                        r[15] != 0.0, (asmc_real)r[16], &a);
        o[0] = (double)codes[k]; o[1] = (double)a.engaged; o[2] = (double)a.turn_rate;
        o[3] = (double)a.turn_per_speed; o[4] = (double)a.accel_limit;
        o[5] = (double)s.started; o[6] = (double)s.engaged; o[7] = (double)s.held;
        o[8] = (double)s.vd_prev; o[9] = (double)s.wd_prev;
    }
}

/* ASMC_DEFAULT_AID_RULE (N_PARAMS doubles). */
void asmc_aid_sil_default_params(double *out)
{
    static const asmc_aid_params p = ASMC_DEFAULT_AID_RULE;
    const asmc_real *f = (const asmc_real *)(const void *)&p;
    int i;
    for (i = 0; i < N_PARAMS; ++i) {
        out[i] = (double)f[i];
    }
}

/* NULL arguments: each call must return ASMC_ERR_ARGUMENT; 0 when all do. */
int asmc_aid_sil_null_checks(void)
{
    asmc_aid_state s;
    asmc_aid_params p = ASMC_DEFAULT_AID_RULE;
    asmc_pose pose = {0, 0, 0};
    asmc_reference ref = {0, 0, 0, 0, 0};
    asmc_wheel_command w = {0, 0, 1};
    asmc_aid_output a;
    asmc_real r = (asmc_real)0.3, b = (asmc_real)2.0, dt = (asmc_real)0.01;
    int bad = 0;
    bad += asmc_aid_rule_init(NULL) != ASMC_ERR_ARGUMENT;
    bad += asmc_aid_rule_init(&s) != ASMC_OK;
    bad += asmc_aid_rule_update(NULL, &p, &pose, &ref, &w, r, b, 0, dt, &a) != ASMC_ERR_ARGUMENT;
    bad += a.engaged != 0 || a.accel_limit != 0;
    bad += asmc_aid_rule_update(&s, NULL, &pose, &ref, &w, r, b, 0, dt, &a) != ASMC_ERR_ARGUMENT;
    bad += asmc_aid_rule_update(&s, &p, NULL, &ref, &w, r, b, 0, dt, &a) != ASMC_ERR_ARGUMENT;
    bad += asmc_aid_rule_update(&s, &p, &pose, NULL, &w, r, b, 0, dt, &a) != ASMC_ERR_ARGUMENT;
    bad += asmc_aid_rule_update(&s, &p, &pose, &ref, NULL, r, b, 0, dt, &a) != ASMC_ERR_ARGUMENT;
    bad += asmc_aid_rule_update(&s, &p, &pose, &ref, &w, r, b, 0, dt, NULL) != ASMC_ERR_ARGUMENT;
    bad += s.started != 0; /* every refused call left the state alone */
    bad += asmc_aid_rule_update(&s, &p, &pose, &ref, &w, r, b, 0, dt, &a) != ASMC_OK;
    bad += a.engaged != 1 || s.started != 1; /* a standing start engages the aids */
    return bad;
}
