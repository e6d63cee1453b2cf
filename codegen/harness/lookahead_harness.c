/* SIL harness of the look-ahead schedule (asmc_lookahead_gain): flat double arrays in and out, so
 * ctypes calls the double and the float (-DASMC_SINGLE) builds alike. A row is
 * derivations.field_loop.LOOKAHEAD_ARGS (c0, x_eff); out = c, which holds 42 (what it held before the
 * call) where the call returned an error. */
#include <stddef.h>

#include "asmc_estimator.h"

#define IN_ROW 2
#define UNTOUCHED ((asmc_real)42)

void asmc_lookahead_sil_rows(int n, const double *in, double *out, int *codes)
{
    int k;
    for (k = 0; k < n; ++k) {
        const double *r = in + (size_t)k * IN_ROW;
        asmc_real c = UNTOUCHED;
        codes[k] = asmc_lookahead_gain((asmc_real)r[0], (asmc_real)r[1], &c);
        out[k] = (double)c;
    }
}

/* A NULL output must return ASMC_ERR_ARGUMENT (before any other check); 0 when it does. */
int asmc_lookahead_sil_null_checks(void)
{
    asmc_real c = UNTOUCHED;
    int bad = 0;
    bad += asmc_lookahead_gain((asmc_real)5, (asmc_real)-0.2, NULL) != ASMC_ERR_ARGUMENT;
    bad += asmc_lookahead_gain((asmc_real)-1, (asmc_real)-0.2, NULL) != ASMC_ERR_ARGUMENT;
    bad += asmc_lookahead_gain((asmc_real)5, (asmc_real)-0.2, &c) != ASMC_OK;
    bad += c < (asmc_real)2.4999 || c > (asmc_real)2.5001; /* 1 / (1/5 + 0.2) */
    return bad;
}
