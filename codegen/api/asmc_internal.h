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
