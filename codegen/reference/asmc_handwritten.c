/* HAND-WRITTEN REFERENCE COPY of the shipped law -- the project's one allowed independent
 * copy, for the benchmark (verify/bench/c_speed.py) and as a cross-check in tests. Firmware uses
 * the generated code, never this file.
 *
 * exact variant, tanh reaching law, typed from the derivation (derivations/control_law.py):
 *   X_e = dX (cos th + sigma sin th) + dY (sin th - sigma cos th)          (Eq. 20)
 *   Y_e = dX (sigma cos th - sin th) + dY (sigma sin th + cos th)
 *   e   = wrap(th_d - th) to (-pi, pi]
 *   s1 = X_e, s2 = e + c Y_e + atan(sigma)
 *   omega = (c v_d (sigma cos e + sin e) + omega_d + k2 s2 |s2|^beta + xi2 tanh(s2) |s2|^alpha)
 *           / (1 + c X_e)
 *   v = (Y_e omega + v_d (cos e - sigma sin e) + k1 s1 |s1|^beta + xi1 tanh(s1) |s1|^alpha)
 *       / (1 + sigma^2)
 * Same checks and error codes as antislip_smc.c, straight-line, in asmc_real. */
#include <math.h>

#include "antislip_smc.h"
#include "asmc_internal.h"

int asmc_handwritten(const asmc_gains *g, const asmc_pose *p, const asmc_reference *r,
                     asmc_real sigma, asmc_command *cmd);

int asmc_handwritten(const asmc_gains *g, const asmc_pose *p, const asmc_reference *r,
                     asmc_real sigma, asmc_command *cmd)
{
    asmc_real cth, sth, dx, dy, xe, ye, de, ce, se, e, s1, s2, a1, a2, den, omega, v;
    if (!(isfinite(p->x) && isfinite(p->y) && isfinite(p->theta) && isfinite(r->x) && isfinite(r->y)
          && isfinite(r->theta) && isfinite(r->v) && isfinite(r->omega) && isfinite(sigma)
          && isfinite(g->xi1) && isfinite(g->xi2) && isfinite(g->k1) && isfinite(g->k2)
          && isfinite(g->alpha) && isfinite(g->beta) && isfinite(g->c))) {
        cmd->v = 0; cmd->omega = 0;
        return ASMC_ERR_NONFINITE;
    }
    if (g->xi1 < 0 || g->xi2 < 0 || g->k1 < 0 || g->k2 < 0 || !(g->c > 0) || !(g->alpha > 0) || g->beta < 0) {
        cmd->v = 0; cmd->omega = 0;
        return ASMC_ERR_GAINS;
    }
    cth = ASMC_COS(p->theta);
    sth = ASMC_SIN(p->theta);
    dx = r->x - p->x;
    dy = r->y - p->y;
    xe = dx * (cth + sigma * sth) + dy * (sth - sigma * cth);
    ye = dx * (sigma * cth - sth) + dy * (sigma * sth + cth);
    de = r->theta - p->theta;
    ce = ASMC_COS(de);
    se = ASMC_SIN(de);
    e = ASMC_ATAN2(se, ce);
    den = 1 + g->c * xe;
    if (!(den >= ASMC_SINGULAR_EPS)) {  /* signed: beyond the singular set too */
        cmd->v = 0; cmd->omega = 0;
        return ASMC_ERR_SINGULAR;
    }
    s1 = xe;
    s2 = e + g->c * ye + ASMC_ATAN(sigma);
    a1 = ASMC_FABS(s1);
    a2 = ASMC_FABS(s2);
    omega = (g->c * r->v * (sigma * ce + se) + r->omega + g->k2 * s2 * ASMC_POW(a2, g->beta)
             + g->xi2 * ASMC_TANH(s2) * ASMC_POW(a2, g->alpha)) / den;
    v = (ye * omega + r->v * (ce - sigma * se) + g->k1 * s1 * ASMC_POW(a1, g->beta)
         + g->xi1 * ASMC_TANH(s1) * ASMC_POW(a1, g->alpha)) / (1 + sigma * sigma);
    if (!isfinite(v) || !isfinite(omega)) {
        cmd->v = 0; cmd->omega = 0;
        return ASMC_ERR_NONFINITE;
    }
    cmd->v = v;
    cmd->omega = omega;
    return ASMC_OK;
}
