/* SIL harness for asmc_control_recover (test code, not firmware): a batch entry point for
 * ctypes. Each row: pose 3, reference 5, sigma, gains 7 (derivations.numeric.LAW_ARGS), then
 * the recovery mode and its 9 parameters (derivations.recovery.RECOVERY_PARAMS order). */
#include <stddef.h>

#include "antislip_smc.h"

#define ASMC_SIL_RECOVER_IN 26

void asmc_sil_recover_batch(int n, const double *in, double *out, int *codes)
{
    int i;
    for (i = 0; i < n; ++i) {
        const double *x = in + (size_t)i * ASMC_SIL_RECOVER_IN;
        asmc_pose pose;
        asmc_reference ref;
        asmc_gains g;
        asmc_recovery q;
        asmc_command cmd;
        pose.x = (asmc_real)x[0]; pose.y = (asmc_real)x[1]; pose.theta = (asmc_real)x[2];
        ref.x = (asmc_real)x[3]; ref.y = (asmc_real)x[4]; ref.theta = (asmc_real)x[5];
        ref.v = (asmc_real)x[6]; ref.omega = (asmc_real)x[7];
        g.xi1 = (asmc_real)x[9]; g.xi2 = (asmc_real)x[10]; g.k1 = (asmc_real)x[11];
        g.k2 = (asmc_real)x[12]; g.alpha = (asmc_real)x[13]; g.beta = (asmc_real)x[14];
        g.c = (asmc_real)x[15];
        q.mode = (int)x[16];
        q.kx = (asmc_real)x[17]; q.ky = (asmc_real)x[18]; q.ktheta = (asmc_real)x[19];
        q.band_low = (asmc_real)x[20]; q.band_high = (asmc_real)x[21];
        q.radius_low = (asmc_real)x[22]; q.radius_high = (asmc_real)x[23];
        q.heading_low = (asmc_real)x[24]; q.heading_high = (asmc_real)x[25];
        cmd.v = (asmc_real)42; cmd.omega = (asmc_real)42;  /* must be overwritten, also on error */
        codes[i] = asmc_control_recover(&g, &q, &pose, &ref, (asmc_real)x[8], &cmd);
        out[2 * (size_t)i] = (double)cmd.v;
        out[2 * (size_t)i + 1] = (double)cmd.omega;
    }
}

/* The defaults the generated header ships, for the test to compare with Python's. */
#include "antislip_smc_gains.h"
void asmc_sil_default_recovery(double *out)
{
    static const asmc_recovery q = ASMC_DEFAULT_RECOVERY;
    out[0] = (double)q.mode;
    out[1] = (double)q.kx; out[2] = (double)q.ky; out[3] = (double)q.ktheta;
    out[4] = (double)q.band_low; out[5] = (double)q.band_high;
    out[6] = (double)q.radius_low; out[7] = (double)q.radius_high;
    out[8] = (double)q.heading_low; out[9] = (double)q.heading_high;
}
