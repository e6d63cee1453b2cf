/*
 * asmc_slip_model_casadi.c: CasADi-generated evaluation of the slip model with inputs
 *     (derivations.slope_model.evaluate, codegen/slip_model.py), routed through
 *     asmc_internal.h so -DASMC_SINGLE is single precision.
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
/* CasADi runtime content: not copyrighted; CasADi template code: MIT-0. */
#include "asmc_slip_model_casadi.h"
#ifdef __cplusplus
extern "C" {
#endif

/* How to prefix internal symbols */
#ifdef CASADI_CODEGEN_PREFIX
  #define CASADI_NAMESPACE_CONCAT(NS, ID) _CASADI_NAMESPACE_CONCAT(NS, ID)
  #define _CASADI_NAMESPACE_CONCAT(NS, ID) NS ## ID
  #define CASADI_PREFIX(ID) CASADI_NAMESPACE_CONCAT(CODEGEN_PREFIX, ID)
#else
  #define CASADI_PREFIX(ID) asmc_slip_cg__ ## ID
#endif

#include <math.h>

#ifndef casadi_real
#define casadi_real asmc_real
#endif

#ifndef casadi_int
#define casadi_int int
#endif

/* Add prefix to internal symbols */
#define casadi_f0 CASADI_PREFIX(f0)
#define casadi_fabs CASADI_PREFIX(fabs)
#define casadi_fmax CASADI_PREFIX(fmax)
#define casadi_fmin CASADI_PREFIX(fmin)
#define casadi_s0 CASADI_PREFIX(s0)
#define casadi_s1 CASADI_PREFIX(s1)
#define casadi_sq CASADI_PREFIX(sq)

static casadi_real casadi_sq(casadi_real x) { return x*x;}

static casadi_real casadi_fabs(casadi_real x) {
/* Pre-c99 compatibility */
#if __STDC_VERSION__ < 199901L
  return x>0 ? x : -x;
#else
  return ASMC_FABS(x);
#endif
}

static casadi_real casadi_fmax(casadi_real x, casadi_real y) {
/* Pre-c99 compatibility */
#if __STDC_VERSION__ < 199901L
  return x>y ? x : y;
#else
  return ASMC_FMAX(x, y);
#endif
}

static casadi_real casadi_fmin(casadi_real x, casadi_real y) {
/* Pre-c99 compatibility */
#if __STDC_VERSION__ < 199901L
  return x<y ? x : y;
#else
  return ASMC_FMIN(x, y);
#endif
}

/* Configuration this file was compiled with */
void asmc_slip_cg__casadi_version(int* major, int* minor, int* patch) {
  *major = 3;
  *minor = 8;
  *patch = 2;
}
int asmc_slip_cg__casadi_int_size(void) { return (int) sizeof(casadi_int); }
int asmc_slip_cg__casadi_real_size(void) { return (int) sizeof(casadi_real); }

static const casadi_int casadi_s0[3] = {17, 1, 1};
static const casadi_int casadi_s1[3] = {4, 1, 1};

/* asmc_slip_eval:(in[17])->(out[4]) */
static int casadi_f0(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem) {
  (void)iw; (void)w; (void)mem;
  casadi_real a00, a01, a02, a03, a04, a05, a06, a07, a08, a09, a10, a11;
  casadi_real a12;
  a00=ASMC_R(5.7735026918962595e-01);
  a01=-ASMC_R(5.7735026918962595e-01);
  a02=arg[0]? arg[0][4] : 0;
  a03=arg[0]? arg[0][5] : 0;
  a04=arg[0]? arg[0][1] : 0;
  a03=(a03*a04);
  a02=(a02-a03);
  a03=arg[0]? arg[0][6] : 0;
  a03=(a03*a04);
  a05=arg[0]? arg[0][2] : 0;
  a06=casadi_sq(a05);
  a03=(a03*a06);
  a07=ASMC_R(2.5000000000000001e-03);
  a06=(a06+a07);
  a03=(a03/a06);
  a06=arg[0]? arg[0][3] : 0;
  a07=arg[0]? arg[0][7] : 0;
  a07=(a07*a05);
  a08=arg[0]? arg[0][10] : 0;
  a08=(a08*a05);
  a09=casadi_fabs(a06);
  a08=(a08*a09);
  a07=(a07+a08);
  a08=arg[0]? arg[0][9] : 0;
  a08=(a08*a04);
  a08=(a08*a06);
  a07=(a07+a08);
  a08=arg[0]? arg[0][8] : 0;
  a10=arg[0]? arg[0][0] : 0;
  a08=(a08*a10);
  a07=(a07+a08);
  a06=(a06*a07);
  a03=(a03+a06);
  a06=ASMC_R(0.);
  a06=(a06<=a05);
  a08=ASMC_R(2.0000000000000001e-01);
  a11=casadi_fmax(a08,a05);
  a11=(ASMC_R(1.)/a11);
  a11=(a06?a11:0);
  a06=(!a06);
  a12=-ASMC_R(2.0000000000000001e-01);
  a12=casadi_fmin(a12,a05);
  a12=(ASMC_R(1.)/a12);
  a06=(a06?a12:0);
  a11=(a11+a06);
  a03=(a03*a11);
  a02=(a02-a03);
  a01=casadi_fmax(a01,a02);
  a00=casadi_fmin(a00,a01);
  if (res[0]!=0) res[0][0]=a00;
  a00=ASMC_R(5.0000000000000000e-01);
  a01=-ASMC_R(5.0000000000000000e-01);
  a02=arg[0]? arg[0][16] : 0;
  a10=(a10*a02);
  a02=arg[0]? arg[0][15] : 0;
  a10=(a10+a02);
  a01=casadi_fmax(a01,a10);
  a00=casadi_fmin(a00,a01);
  if (res[0]!=0) res[0][1]=a00;
  a00=ASMC_R(2.);
  a01=arg[0]? arg[0][11] : 0;
  a10=arg[0]? arg[0][13] : 0;
  a10=(a10*a09);
  a01=(a01+a10);
  a10=arg[0]? arg[0][12] : 0;
  a04=casadi_fabs(a04);
  a10=(a10*a04);
  a01=(a01+a10);
  a10=arg[0]? arg[0][14] : 0;
  a10=(a10*a09);
  a10=(a10*a04);
  a01=(a01+a10);
  a08=casadi_fmax(a08,a01);
  a00=casadi_fmin(a00,a08);
  a00=(ASMC_R(1.)/a00);
  if (res[0]!=0) res[0][2]=a00;
  if (res[0]!=0) res[0][3]=a07;
  return 0;
}

int asmc_slip_eval(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem){
  return casadi_f0(arg, res, iw, w, mem);
}

int asmc_slip_eval_checkout(void) {
  return 0;
}

void asmc_slip_eval_release(int mem) {
  (void)mem;
}

void asmc_slip_eval_incref(void) {
}

void asmc_slip_eval_decref(void) {
}

casadi_int asmc_slip_eval_n_in(void) { return 1;}

casadi_int asmc_slip_eval_n_out(void) { return 1;}

casadi_real asmc_slip_eval_default_in(casadi_int i) {
  switch (i) {
    default: return 0;
  }
}

const char* asmc_slip_eval_name_in(casadi_int i) {
  switch (i) {
    case 0: return "in";
    default: return 0;
  }
}

const char* asmc_slip_eval_name_out(casadi_int i) {
  switch (i) {
    case 0: return "out";
    default: return 0;
  }
}

const casadi_int* asmc_slip_eval_sparsity_in(casadi_int i) {
  switch (i) {
    case 0: return casadi_s0;
    default: return 0;
  }
}

const casadi_int* asmc_slip_eval_sparsity_out(casadi_int i) {
  switch (i) {
    case 0: return casadi_s1;
    default: return 0;
  }
}

int asmc_slip_eval_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w) {
  if (sz_arg) *sz_arg = 1;
  if (sz_res) *sz_res = 1;
  if (sz_iw) *sz_iw = 0;
  if (sz_w) *sz_w = 0;
  return 0;
}

int asmc_slip_eval_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w) {
  if (sz_arg) *sz_arg = 1*sizeof(const casadi_real*);
  if (sz_res) *sz_res = 1*sizeof(casadi_real*);
  if (sz_iw) *sz_iw = 0*sizeof(casadi_int);
  if (sz_w) *sz_w = 0*sizeof(casadi_real);
  return 0;
}


#ifdef __cplusplus
} /* extern "C" */
#endif
