/* SIL harness of the pose filter (asmc_pose_filter_update): flat double arrays in and out, so ctypes
 * calls the double and the float (-DASMC_SINGLE) builds alike. A row is
 * derivations.pose_filter.POSE_FILTER_ARGS (state 4, X_m, Y_m, theta_m, omega_L, omega_R, sigma, i_L, i_R,
 * R_c, b_eff, dt, gains 2), b_eff passed as the track width with track_scale 1;
 * out = filtered x, y, theta, new state 4. */
#include <stddef.h>

#include "antislip_smc_gains.h"
#include "asmc_estimator.h"

#define IN_ROW 17
#define OUT_ROW 7

void asmc_pose_filter_sil_rows(int n, const double *in, double *out, int *codes)
{
    int k;
    for (k = 0; k < n; ++k) {
        const double *r = in + (size_t)k * IN_ROW;
        double *o = out + (size_t)k * OUT_ROW;
        asmc_pose_filter_state s;
        asmc_pose_filter_params p;
        asmc_pose measured, filtered;
        asmc_wheel_command wheels;
        asmc_slip_estimate slip;
        s.x = (asmc_real)r[0]; s.y = (asmc_real)r[1]; s.theta = (asmc_real)r[2]; s.ready = (asmc_real)r[3];
        measured.x = (asmc_real)r[4]; measured.y = (asmc_real)r[5]; measured.theta = (asmc_real)r[6];
        wheels.left = (asmc_real)r[7]; wheels.right = (asmc_real)r[8]; wheels.scale = (asmc_real)1;
        slip.sigma = (asmc_real)r[9]; slip.i_left = (asmc_real)r[10]; slip.i_right = (asmc_real)r[11];
        slip.track_scale = (asmc_real)1; slip.x_eff = (asmc_real)0;
        p.position_gain = (asmc_real)r[15]; p.heading_gain = (asmc_real)r[16];
        codes[k] = asmc_pose_filter_update(&s, &p, &measured, &wheels, &slip, (asmc_real)r[12], (asmc_real)r[13],
                                           (asmc_real)r[14], &filtered);
        o[0] = (double)filtered.x; o[1] = (double)filtered.y; o[2] = (double)filtered.theta;
        o[3] = (double)s.x; o[4] = (double)s.y; o[5] = (double)s.theta; o[6] = (double)s.ready;
    }
}

/* ASMC_DEFAULT_POSE_FILTER (2 doubles). */
void asmc_pose_filter_sil_default_params(double *out)
{
    static const asmc_pose_filter_params p = ASMC_DEFAULT_POSE_FILTER;
    out[0] = (double)p.position_gain;
    out[1] = (double)p.heading_gain;
}

/* NULL arguments: each call must return ASMC_ERR_ARGUMENT and leave the state alone; 0 when all do. */
int asmc_pose_filter_sil_null_checks(void)
{
    asmc_pose_filter_state s;
    asmc_pose_filter_params p = ASMC_DEFAULT_POSE_FILTER;
    asmc_pose m = {1, 2, 0.5}, f = {0, 0, 0};
    asmc_wheel_command w = {0, 0, 1};
    asmc_slip_estimate e = {0, 0, 0, 1, 0};
    asmc_real r = (asmc_real)0.3, b = (asmc_real)1.0, dt = (asmc_real)0.01;
    int bad = 0;
    bad += asmc_pose_filter_init(NULL) != ASMC_ERR_ARGUMENT;
    bad += asmc_pose_filter_init(&s) != ASMC_OK;
    bad += asmc_pose_filter_update(NULL, &p, &m, &w, &e, r, b, dt, &f) != ASMC_ERR_ARGUMENT;
    bad += asmc_pose_filter_update(&s, NULL, &m, &w, &e, r, b, dt, &f) != ASMC_ERR_ARGUMENT;
    bad += asmc_pose_filter_update(&s, &p, NULL, &w, &e, r, b, dt, &f) != ASMC_ERR_ARGUMENT;
    bad += asmc_pose_filter_update(&s, &p, &m, NULL, &e, r, b, dt, &f) != ASMC_ERR_ARGUMENT;
    bad += asmc_pose_filter_update(&s, &p, &m, &w, NULL, r, b, dt, &f) != ASMC_ERR_ARGUMENT;
    bad += asmc_pose_filter_update(&s, &p, &m, &w, &e, r, b, dt, NULL) != ASMC_ERR_ARGUMENT;
    bad += s.ready != 0; /* every refused call left the state alone */
    bad += asmc_pose_filter_update(&s, &p, &m, &w, &e, r, b, dt, &f) != ASMC_OK;
    bad += s.ready != 1 || f.x != m.x || f.y != m.y || f.theta != m.theta; /* the first call: the measured pose */
    {   /* filtered may be measured: the same result as into a separate pose */
        asmc_pose_filter_state s2 = s;
        asmc_pose moved = {1.01, 2.02, 0.52}, same = {1.01, 2.02, 0.52}, apart;
        w.left = 3; w.right = 4;
        p.position_gain = (asmc_real)0.5; p.heading_gain = (asmc_real)0.5;
        bad += asmc_pose_filter_update(&s, &p, &moved, &w, &e, r, b, dt, &apart) != ASMC_OK;
        bad += asmc_pose_filter_update(&s2, &p, &same, &w, &e, r, b, dt, &same) != ASMC_OK;
        bad += apart.x != same.x || apart.y != same.y || apart.theta != same.theta || apart.x == moved.x;
    }
    return bad;
}
