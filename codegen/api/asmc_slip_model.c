/* Hand-written wrapper around the generated slip-model evaluation (asmc_slip_model_casadi.c):
 * argument checks and error codes. No arithmetic of the model lives here. */
#include <stddef.h>

#include "asmc_slip_model.h"
#include "asmc_slip_model_casadi.h"
#include "asmc_internal.h"

#define ASMC_SLIP_ATLEAST1(n) ((n) > 0 ? (n) : 1)
#define ASMC_SLIP_IN (4 + ASMC_SLIP_MODEL_COEFFICIENTS)

int asmc_slip_model_evaluate(const asmc_slip_model *model, const asmc_real gravity_body[3], asmc_real v,
                             asmc_real omega, asmc_slip_estimate *out)
{
    asmc_real in[ASMC_SLIP_IN], res_out[4], norm;
    const asmc_real *arg[ASMC_SLIP_ATLEAST1(asmc_slip_eval_SZ_ARG)];
    asmc_real *res[ASMC_SLIP_ATLEAST1(asmc_slip_eval_SZ_RES)];
    int iw[ASMC_SLIP_ATLEAST1(asmc_slip_eval_SZ_IW)];
    asmc_real w[ASMC_SLIP_ATLEAST1(asmc_slip_eval_SZ_W)];
    int i;

    if (model == NULL || gravity_body == NULL || out == NULL) {
        return ASMC_ERR_ARGUMENT;
    }
    /* Argument order of codegen.slip_model.EVALUATE_INPUTS: g_x, g_y, v, omega, coefficients. */
    in[0] = gravity_body[0]; in[1] = gravity_body[1]; in[2] = v; in[3] = omega;
    for (i = 0; i < ASMC_SLIP_MODEL_COEFFICIENTS; ++i) {
        in[4 + i] = model->coefficients[i];
    }
    for (i = 0; i < ASMC_SLIP_IN; ++i) {
        if (!isfinite(in[i])) {
            return ASMC_ERR_NONFINITE;
        }
    }
    if (!isfinite(gravity_body[2])) {
        return ASMC_ERR_NONFINITE;
    }
    norm = ASMC_SQRT(in[0] * in[0] + in[1] * in[1] + gravity_body[2] * gravity_body[2]);
    if (!(ASMC_FABS(norm - ASMC_R(1.0)) <= (asmc_real)ASMC_GRAVITY_TOLERANCE)) {
        return ASMC_ERR_GRAVITY;
    }
    arg[0] = in;
    res[0] = res_out;
    (void)asmc_slip_eval(arg, res, iw, w, 0);
    for (i = 0; i < 4; ++i) {
        if (!isfinite(res_out[i])) {
            return ASMC_ERR_NONFINITE;
        }
    }
    out->sigma = res_out[0];
    out->i_left = res_out[1];
    out->i_right = res_out[1];
    out->track_scale = res_out[2];
    out->x_eff = res_out[3];
    return ASMC_OK;
}
