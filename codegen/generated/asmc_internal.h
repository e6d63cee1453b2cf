/*
 * asmc_internal.h: precision macros (hand-written template codegen/api/asmc_internal.h).
 *
 * Generated from derivations/ by `python -m codegen` (codegen/generate.py): do not edit.
 * Law: exact -- robot slips (Eq. 11), reference does not (Eq. 13); surface shifted by
 *     atan(sigma).
 * Reaching law: tanh -- paper Eqs. 19/26 (soft switching): -xi |s|^alpha tanh(s) - k s
 *     |s|^beta.
 * Surfaces: s1 = X_e, s2 = Y_e*c + theta_e + atan(sigma); omega divides by X_e*c + 1.
 * Law expressions sha256: 66aaeb482319bf28a33b6a989d2199e8336df3a615d56b95dbfb4976297a9a38
 * Recovery expressions sha256:
 *     0c687b445b6d464f60d4afc4cbbc91e0d24befc3315a3888df5f43fa5ed8a54f
 * Gains sha256: 45d0ad75005f8290cbc7a677d8f5056b038430314be4a520013e086d55178833 from
 *     tuning/gains.json
 */
#ifndef ASMC_INTERNAL_H
#define ASMC_INTERNAL_H
/* Precision macros for the generated code: with -DASMC_SINGLE every literal and libm call
 * is single precision (a Cortex-M4F has a single-precision FPU only; a double there is
 * software-emulated). Internal: firmware includes antislip_smc.h only. */
#include <math.h>
#include "antislip_smc.h"

/* Literals of CasADi's code: always floating (they have a '.' or an exponent), so the f
 * suffix rounds them once, straight from decimal to float. */
#ifdef ASMC_SINGLE
#define ASMC_R(x) x##f
#else
#define ASMC_R(x) x
#endif
#ifdef ASMC_SINGLE
#define ASMC_SIN(x) sinf(x)
#define ASMC_COS(x) cosf(x)
#define ASMC_TAN(x) tanf(x)
#define ASMC_ATAN(x) atanf(x)
#define ASMC_ATAN2(y, x) atan2f(y, x)
#define ASMC_TANH(x) tanhf(x)
#define ASMC_POW(x, y) powf(x, y)
#define ASMC_EXP(x) expf(x)
#define ASMC_LOG(x) logf(x)
#define ASMC_SQRT(x) sqrtf(x)
#define ASMC_FABS(x) fabsf(x)
#define ASMC_FMIN(x, y) fminf(x, y)
#define ASMC_FMAX(x, y) fmaxf(x, y)
#else
#define ASMC_SIN(x) sin(x)
#define ASMC_COS(x) cos(x)
#define ASMC_TAN(x) tan(x)
#define ASMC_ATAN(x) atan(x)
#define ASMC_ATAN2(y, x) atan2(y, x)
#define ASMC_TANH(x) tanh(x)
#define ASMC_POW(x, y) pow(x, y)
#define ASMC_EXP(x) exp(x)
#define ASMC_LOG(x) log(x)
#define ASMC_SQRT(x) sqrt(x)
#define ASMC_FABS(x) fabs(x)
#define ASMC_FMIN(x, y) fmin(x, y)
#define ASMC_FMAX(x, y) fmax(x, y)
#endif

#endif /* ASMC_INTERNAL_H */
