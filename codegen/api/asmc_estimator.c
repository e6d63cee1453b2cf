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
