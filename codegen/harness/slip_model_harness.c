/* SIL harness of the fixed slip model (test code, not firmware): flat double rows in and out, so
 * ctypes calls the double and the float (-DASMC_SINGLE) builds alike. Conversions are explicit. */
#include <stddef.h>

#include "antislip_smc.h"

#define ASMC_SIL_SLIP_IN (5 + ASMC_SLIP_MODEL_COEFFICIENTS) /* gravity[3], v, omega, coefficients */
#define ASMC_SIL_SLIP_OUT 5                                 /* sigma, i_left, i_right, track_scale, x_eff */
#define ASMC_SIL_UNTOUCHED 42.0                             /* *out before the call: kept on error */

static void fill(asmc_slip_estimate *e)
{
    e->sigma = (asmc_real)ASMC_SIL_UNTOUCHED; e->i_left = (asmc_real)ASMC_SIL_UNTOUCHED;
    e->i_right = (asmc_real)ASMC_SIL_UNTOUCHED; e->track_scale = (asmc_real)ASMC_SIL_UNTOUCHED;
    e->x_eff = (asmc_real)ASMC_SIL_UNTOUCHED;
}

void asmc_slip_sil_evaluate_batch(int n, const double *in, double *out, int *codes)
{
    int i, j;
    for (i = 0; i < n; ++i) {
        const double *x = in + (size_t)i * ASMC_SIL_SLIP_IN;
        double *o = out + (size_t)i * ASMC_SIL_SLIP_OUT;
        asmc_real g[3];
        asmc_slip_model m;
        asmc_slip_estimate e;
        g[0] = (asmc_real)x[0]; g[1] = (asmc_real)x[1]; g[2] = (asmc_real)x[2];
        for (j = 0; j < ASMC_SLIP_MODEL_COEFFICIENTS; ++j) {
            m.coefficients[j] = (asmc_real)x[5 + j];
        }
        fill(&e);
        codes[i] = asmc_slip_model_evaluate(&m, g, (asmc_real)x[3], (asmc_real)x[4], &e);
        o[0] = (double)e.sigma; o[1] = (double)e.i_left; o[2] = (double)e.i_right;
        o[3] = (double)e.track_scale; o[4] = (double)e.x_eff;
    }
}

/* 0 when each NULL argument gives ASMC_ERR_ARGUMENT and leaves *out untouched; else the failing case (1-3). */
int asmc_slip_sil_null_checks(void)
{
    asmc_slip_model m;
    asmc_real g[3];
    asmc_slip_estimate e;
    int j;
    for (j = 0; j < ASMC_SLIP_MODEL_COEFFICIENTS; ++j) {
        m.coefficients[j] = (asmc_real)0;
    }
    m.coefficients[ASMC_SLIP_K_0] = (asmc_real)1;
    g[0] = (asmc_real)0; g[1] = (asmc_real)0; g[2] = (asmc_real)-1;
    fill(&e);
    if (asmc_slip_model_evaluate(NULL, g, (asmc_real)1, (asmc_real)0, &e) != ASMC_ERR_ARGUMENT
        || e.sigma != (asmc_real)ASMC_SIL_UNTOUCHED) {
        return 1;
    }
    if (asmc_slip_model_evaluate(&m, NULL, (asmc_real)1, (asmc_real)0, &e) != ASMC_ERR_ARGUMENT
        || e.track_scale != (asmc_real)ASMC_SIL_UNTOUCHED) {
        return 2;
    }
    if (asmc_slip_model_evaluate(&m, g, (asmc_real)1, (asmc_real)0, NULL) != ASMC_ERR_ARGUMENT) {
        return 3;
    }
    return 0;
}
