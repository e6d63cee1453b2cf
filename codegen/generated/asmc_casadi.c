/*
 * asmc_casadi.c: CasADi-generated law, wheel-speed and command-limit functions
 *     (casadi.CodeGenerator, version pinned in pyproject.toml), routed through asmc_internal.h
 *     so -DASMC_SINGLE is single precision.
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
#include "asmc_casadi.h"
#ifdef __cplusplus
extern "C" {
#endif

/* How to prefix internal symbols */
#ifdef CASADI_CODEGEN_PREFIX
  #define CASADI_NAMESPACE_CONCAT(NS, ID) _CASADI_NAMESPACE_CONCAT(NS, ID)
  #define _CASADI_NAMESPACE_CONCAT(NS, ID) NS ## ID
  #define CASADI_PREFIX(ID) CASADI_NAMESPACE_CONCAT(CODEGEN_PREFIX, ID)
#else
  #define CASADI_PREFIX(ID) asmc_cg__ ## ID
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
#define casadi_f1 CASADI_PREFIX(f1)
#define casadi_f2 CASADI_PREFIX(f2)
#define casadi_f3 CASADI_PREFIX(f3)
#define casadi_f4 CASADI_PREFIX(f4)
#define casadi_f5 CASADI_PREFIX(f5)
#define casadi_f6 CASADI_PREFIX(f6)
#define casadi_fabs CASADI_PREFIX(fabs)
#define casadi_fmax CASADI_PREFIX(fmax)
#define casadi_fmin CASADI_PREFIX(fmin)
#define casadi_s0 CASADI_PREFIX(s0)
#define casadi_s1 CASADI_PREFIX(s1)
#define casadi_s2 CASADI_PREFIX(s2)
#define casadi_s3 CASADI_PREFIX(s3)
#define casadi_s4 CASADI_PREFIX(s4)
#define casadi_s5 CASADI_PREFIX(s5)
#define casadi_s6 CASADI_PREFIX(s6)
#define casadi_s7 CASADI_PREFIX(s7)
#define casadi_sq CASADI_PREFIX(sq)

static casadi_real casadi_fabs(casadi_real x) {
/* Pre-c99 compatibility */
#if __STDC_VERSION__ < 199901L
  return x>0 ? x : -x;
#else
  return ASMC_FABS(x);
#endif
}

static casadi_real casadi_sq(casadi_real x) { return x*x;}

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
void asmc_cg__casadi_version(int* major, int* minor, int* patch) {
  *major = 3;
  *minor = 8;
  *patch = 2;
}
int asmc_cg__casadi_int_size(void) { return (int) sizeof(casadi_int); }
int asmc_cg__casadi_real_size(void) { return (int) sizeof(casadi_real); }

static const casadi_int casadi_s0[3] = {3, 1, 1};
static const casadi_int casadi_s1[3] = {5, 1, 1};
static const casadi_int casadi_s2[3] = {1, 1, 1};
static const casadi_int casadi_s3[3] = {7, 1, 1};
static const casadi_int casadi_s4[3] = {6, 1, 1};
static const casadi_int casadi_s5[3] = {2, 1, 1};
static const casadi_int casadi_s6[3] = {9, 1, 1};
static const casadi_int casadi_s7[3] = {4, 1, 1};

/* asmc_law:(pose[3],reference[5],sigma,gains[7])->(v,omega,omega_denominator) */
static int casadi_f0(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem) {
  (void)iw; (void)w; (void)mem;
  casadi_real a00, a01, a02, a03, a04, a05, a06, a07, a08, a09, a10, a11;
  casadi_real a12, a13, a14, a15;
  a00=arg[1]? arg[1][0] : 0;
  a01=arg[0]? arg[0][0] : 0;
  a00=(a00-a01);
  a01=arg[2]? arg[2][0] : 0;
  a02=arg[0]? arg[0][2] : 0;
  a03=ASMC_COS(a02);
  a04=(a01*a03);
  a05=ASMC_SIN(a02);
  a04=(a04-a05);
  a06=(a00*a04);
  a05=(a01*a05);
  a05=(a05+a03);
  a03=arg[1]? arg[1][1] : 0;
  a07=arg[0]? arg[0][1] : 0;
  a03=(a03-a07);
  a07=(a05*a03);
  a06=(a06+a07);
  a07=arg[3]? arg[3][6] : 0;
  a08=arg[1]? arg[1][3] : 0;
  a09=(a07*a08);
  a10=arg[1]? arg[1][2] : 0;
  a10=(a10-a02);
  a02=ASMC_COS(a10);
  a11=(a01*a02);
  a10=ASMC_SIN(a10);
  a11=(a11+a10);
  a09=(a09*a11);
  a11=arg[3]? arg[3][3] : 0;
  a12=(a07*a06);
  a13=ASMC_ATAN(a01);
  a12=(a12+a13);
  a13=ASMC_ATAN2(a10,a02);
  a12=(a12+a13);
  a11=(a11*a12);
  a13=casadi_fabs(a12);
  a14=arg[3]? arg[3][5] : 0;
  a15=ASMC_POW(a13,a14);
  a11=(a11*a15);
  a09=(a09+a11);
  a11=arg[1]? arg[1][4] : 0;
  a09=(a09+a11);
  a11=arg[3]? arg[3][4] : 0;
  a13=ASMC_POW(a13,a11);
  a15=arg[3]? arg[3][1] : 0;
  a13=(a13*a15);
  a12=ASMC_TANH(a12);
  a13=(a13*a12);
  a09=(a09+a13);
  a06=(a06*a09);
  a00=(a00*a05);
  a03=(a03*a04);
  a00=(a00-a03);
  a07=(a07*a00);
  a03=ASMC_R(1.);
  a07=(a07+a03);
  a04=arg[3]? arg[3][2] : 0;
  a05=casadi_fabs(a00);
  a14=ASMC_POW(a05,a14);
  a04=(a04*a14);
  a04=(a04*a00);
  a14=(a01*a08);
  a14=(a14*a10);
  a04=(a04-a14);
  a08=(a08*a02);
  a04=(a04+a08);
  a05=ASMC_POW(a05,a11);
  a11=arg[3]? arg[3][0] : 0;
  a05=(a05*a11);
  a00=ASMC_TANH(a00);
  a05=(a05*a00);
  a04=(a04+a05);
  a04=(a07*a04);
  a06=(a06+a04);
  a06=(a06/a07);
  a01=casadi_sq(a01);
  a01=(a01+a03);
  a06=(a06/a01);
  if (res[0]!=0) res[0][0]=a06;
  a09=(a09/a07);
  if (res[1]!=0) res[1][0]=a09;
  if (res[2]!=0) res[2][0]=a07;
  return 0;
}

int asmc_law(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem){
  return casadi_f0(arg, res, iw, w, mem);
}

int asmc_law_checkout(void) {
  return 0;
}

void asmc_law_release(int mem) {
  (void)mem;
}

void asmc_law_incref(void) {
}

void asmc_law_decref(void) {
}

casadi_int asmc_law_n_in(void) { return 4;}

casadi_int asmc_law_n_out(void) { return 3;}

casadi_real asmc_law_default_in(casadi_int i) {
  switch (i) {
    default: return 0;
  }
}

const char* asmc_law_name_in(casadi_int i) {
  switch (i) {
    case 0: return "pose";
    case 1: return "reference";
    case 2: return "sigma";
    case 3: return "gains";
    default: return 0;
  }
}

const char* asmc_law_name_out(casadi_int i) {
  switch (i) {
    case 0: return "v";
    case 1: return "omega";
    case 2: return "omega_denominator";
    default: return 0;
  }
}

const casadi_int* asmc_law_sparsity_in(casadi_int i) {
  switch (i) {
    case 0: return casadi_s0;
    case 1: return casadi_s1;
    case 2: return casadi_s2;
    case 3: return casadi_s3;
    default: return 0;
  }
}

const casadi_int* asmc_law_sparsity_out(casadi_int i) {
  switch (i) {
    case 0: return casadi_s2;
    case 1: return casadi_s2;
    case 2: return casadi_s2;
    default: return 0;
  }
}

int asmc_law_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w) {
  if (sz_arg) *sz_arg = 4;
  if (sz_res) *sz_res = 3;
  if (sz_iw) *sz_iw = 0;
  if (sz_w) *sz_w = 0;
  return 0;
}

int asmc_law_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w) {
  if (sz_arg) *sz_arg = 4*sizeof(const casadi_real*);
  if (sz_res) *sz_res = 3*sizeof(casadi_real*);
  if (sz_iw) *sz_iw = 0*sizeof(casadi_int);
  if (sz_w) *sz_w = 0*sizeof(casadi_real);
  return 0;
}

/* asmc_wheels:(in[6])->(wheels[2]) */
static int casadi_f1(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem) {
  (void)iw; (void)w; (void)mem;
  casadi_real a0, a1, a2, a3, a4, a5;
  a0=ASMC_R(5.0000000000000000e-01);
  a1=arg[0]? arg[0][5] : 0;
  a0=(a0*a1);
  a1=arg[0]? arg[0][1] : 0;
  a0=(a0*a1);
  a1=arg[0]? arg[0][0] : 0;
  a2=(a0-a1);
  a3=arg[0]? arg[0][4] : 0;
  a2=(a2/a3);
  a4=arg[0]? arg[0][2] : 0;
  a5=ASMC_R(1.);
  a4=(a4-a5);
  a2=(a2/a4);
  if (res[0]!=0) res[0][0]=a2;
  a1=(a1+a0);
  a1=(a1/a3);
  a3=arg[0]? arg[0][3] : 0;
  a3=(a3-a5);
  a1=(a1/a3);
  a1=(-a1);
  if (res[0]!=0) res[0][1]=a1;
  return 0;
}

int asmc_wheels(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem){
  return casadi_f1(arg, res, iw, w, mem);
}

int asmc_wheels_checkout(void) {
  return 0;
}

void asmc_wheels_release(int mem) {
  (void)mem;
}

void asmc_wheels_incref(void) {
}

void asmc_wheels_decref(void) {
}

casadi_int asmc_wheels_n_in(void) { return 1;}

casadi_int asmc_wheels_n_out(void) { return 1;}

casadi_real asmc_wheels_default_in(casadi_int i) {
  switch (i) {
    default: return 0;
  }
}

const char* asmc_wheels_name_in(casadi_int i) {
  switch (i) {
    case 0: return "in";
    default: return 0;
  }
}

const char* asmc_wheels_name_out(casadi_int i) {
  switch (i) {
    case 0: return "wheels";
    default: return 0;
  }
}

const casadi_int* asmc_wheels_sparsity_in(casadi_int i) {
  switch (i) {
    case 0: return casadi_s4;
    default: return 0;
  }
}

const casadi_int* asmc_wheels_sparsity_out(casadi_int i) {
  switch (i) {
    case 0: return casadi_s5;
    default: return 0;
  }
}

int asmc_wheels_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w) {
  if (sz_arg) *sz_arg = 1;
  if (sz_res) *sz_res = 1;
  if (sz_iw) *sz_iw = 0;
  if (sz_w) *sz_w = 0;
  return 0;
}

int asmc_wheels_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w) {
  if (sz_arg) *sz_arg = 1*sizeof(const casadi_real*);
  if (sz_res) *sz_res = 1*sizeof(casadi_real*);
  if (sz_iw) *sz_iw = 0*sizeof(casadi_int);
  if (sz_w) *sz_w = 0*sizeof(casadi_real);
  return 0;
}

/* asmc_recover:(pose[3],reference[5],sigma,gains[7],recovery[9])->(v,omega,omega_denominator,blend) */
static int casadi_f2(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem) {
  (void)iw; (void)w; (void)mem;
  casadi_real a00, a01, a02, a03, a04, a05, a06, a07, a08, a09, a10, a11;
  casadi_real a12, a13, a14, a15, a16, a17, a18, a19, a20, a21, a22, a23;
  a00=ASMC_R(1.);
  a01=ASMC_R(0.);
  a02=arg[3]? arg[3][6] : 0;
  a03=arg[2]? arg[2][0] : 0;
  a04=arg[0]? arg[0][2] : 0;
  a05=ASMC_SIN(a04);
  a06=(a03*a05);
  a07=ASMC_COS(a04);
  a06=(a06+a07);
  a08=arg[1]? arg[1][0] : 0;
  a09=arg[0]? arg[0][0] : 0;
  a08=(a08-a09);
  a09=(a06*a08);
  a10=(a03*a07);
  a10=(a10-a05);
  a11=arg[1]? arg[1][1] : 0;
  a12=arg[0]? arg[0][1] : 0;
  a11=(a11-a12);
  a12=(a10*a11);
  a09=(a09-a12);
  a12=(a02*a09);
  a12=(a12+a00);
  a13=arg[4]? arg[4][3] : 0;
  a14=(a12-a13);
  a15=arg[4]? arg[4][4] : 0;
  a15=(a15-a13);
  a14=(a14/a15);
  a14=casadi_fmax(a01,a14);
  a14=casadi_fmin(a00,a14);
  a15=casadi_sq(a14);
  a16=arg[1]? arg[1][2] : 0;
  a16=(a16-a04);
  a04=ASMC_COS(a16);
  a17=arg[4]? arg[4][8] : 0;
  a17=ASMC_COS(a17);
  a18=(a04-a17);
  a19=arg[4]? arg[4][7] : 0;
  a19=ASMC_COS(a19);
  a19=(a19-a17);
  a18=(a18/a19);
  a18=casadi_fmax(a01,a18);
  a18=casadi_fmin(a00,a18);
  a19=casadi_sq(a18);
  a15=(a15*a19);
  a19=arg[4]? arg[4][6] : 0;
  a17=casadi_sq(a08);
  a20=casadi_sq(a11);
  a17=(a17+a20);
  a17=ASMC_SQRT(a17);
  a17=(a19-a17);
  a20=arg[4]? arg[4][5] : 0;
  a19=(a19-a20);
  a17=(a17/a19);
  a01=casadi_fmax(a01,a17);
  a01=casadi_fmin(a00,a01);
  a17=casadi_sq(a01);
  a15=(a15*a17);
  a17=ASMC_R(3.);
  a14=(ASMC_R(2.)*a14);
  a14=(a17-a14);
  a15=(a15*a14);
  a18=(ASMC_R(2.)*a18);
  a18=(a17-a18);
  a15=(a15*a18);
  a01=(ASMC_R(2.)*a01);
  a17=(a17-a01);
  a15=(a15*a17);
  a17=(a00-a15);
  a01=arg[4]? arg[4][0] : 0;
  a18=(a07*a08);
  a14=(a05*a11);
  a18=(a18+a14);
  a01=(a01*a18);
  a18=arg[1]? arg[1][3] : 0;
  a14=(a18*a04);
  a01=(a01+a14);
  a01=(a17*a01);
  a13=casadi_fmax(a13,a12);
  a19=(a15/a13);
  a20=arg[3]? arg[3][2] : 0;
  a20=(a20*a09);
  a21=casadi_fabs(a09);
  a22=arg[3]? arg[3][5] : 0;
  a23=ASMC_POW(a21,a22);
  a20=(a20*a23);
  a23=(a03*a18);
  a16=ASMC_SIN(a16);
  a23=(a23*a16);
  a20=(a20-a23);
  a20=(a20+a14);
  a14=arg[3]? arg[3][4] : 0;
  a21=ASMC_POW(a21,a14);
  a23=arg[3]? arg[3][0] : 0;
  a21=(a21*a23);
  a09=ASMC_TANH(a09);
  a21=(a21*a09);
  a20=(a20+a21);
  a13=(a13*a20);
  a06=(a06*a11);
  a10=(a10*a08);
  a06=(a06+a10);
  a10=(a02*a18);
  a20=(a03*a04);
  a20=(a20+a16);
  a10=(a10*a20);
  a20=arg[3]? arg[3][3] : 0;
  a02=(a02*a06);
  a21=ASMC_ATAN(a03);
  a02=(a02+a21);
  a04=ASMC_ATAN2(a16,a04);
  a02=(a02+a04);
  a20=(a20*a02);
  a04=casadi_fabs(a02);
  a22=ASMC_POW(a04,a22);
  a20=(a20*a22);
  a10=(a10+a20);
  a20=arg[1]? arg[1][4] : 0;
  a10=(a10+a20);
  a04=ASMC_POW(a04,a14);
  a14=arg[3]? arg[3][1] : 0;
  a04=(a04*a14);
  a02=ASMC_TANH(a02);
  a04=(a04*a02);
  a10=(a10+a04);
  a06=(a06*a10);
  a13=(a13+a06);
  a13=(a19*a13);
  a03=casadi_sq(a03);
  a03=(a03+a00);
  a13=(a13/a03);
  a01=(a01+a13);
  if (res[0]!=0) res[0][0]=a01;
  a01=arg[4]? arg[4][2] : 0;
  a01=(a01*a16);
  a16=arg[4]? arg[4][1] : 0;
  a07=(a07*a11);
  a08=(a08*a05);
  a07=(a07-a08);
  a16=(a16*a07);
  a01=(a01+a16);
  a18=(a18*a01);
  a20=(a20+a18);
  a17=(a17*a20);
  a10=(a10*a19);
  a17=(a17+a10);
  if (res[1]!=0) res[1][0]=a17;
  if (res[2]!=0) res[2][0]=a12;
  if (res[3]!=0) res[3][0]=a15;
  return 0;
}

int asmc_recover(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem){
  return casadi_f2(arg, res, iw, w, mem);
}

int asmc_recover_checkout(void) {
  return 0;
}

void asmc_recover_release(int mem) {
  (void)mem;
}

void asmc_recover_incref(void) {
}

void asmc_recover_decref(void) {
}

casadi_int asmc_recover_n_in(void) { return 5;}

casadi_int asmc_recover_n_out(void) { return 4;}

casadi_real asmc_recover_default_in(casadi_int i) {
  switch (i) {
    default: return 0;
  }
}

const char* asmc_recover_name_in(casadi_int i) {
  switch (i) {
    case 0: return "pose";
    case 1: return "reference";
    case 2: return "sigma";
    case 3: return "gains";
    case 4: return "recovery";
    default: return 0;
  }
}

const char* asmc_recover_name_out(casadi_int i) {
  switch (i) {
    case 0: return "v";
    case 1: return "omega";
    case 2: return "omega_denominator";
    case 3: return "blend";
    default: return 0;
  }
}

const casadi_int* asmc_recover_sparsity_in(casadi_int i) {
  switch (i) {
    case 0: return casadi_s0;
    case 1: return casadi_s1;
    case 2: return casadi_s2;
    case 3: return casadi_s3;
    case 4: return casadi_s6;
    default: return 0;
  }
}

const casadi_int* asmc_recover_sparsity_out(casadi_int i) {
  switch (i) {
    case 0: return casadi_s2;
    case 1: return casadi_s2;
    case 2: return casadi_s2;
    case 3: return casadi_s2;
    default: return 0;
  }
}

int asmc_recover_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w) {
  if (sz_arg) *sz_arg = 5;
  if (sz_res) *sz_res = 4;
  if (sz_iw) *sz_iw = 0;
  if (sz_w) *sz_w = 0;
  return 0;
}

int asmc_recover_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w) {
  if (sz_arg) *sz_arg = 5*sizeof(const casadi_real*);
  if (sz_res) *sz_res = 4*sizeof(casadi_real*);
  if (sz_iw) *sz_iw = 0*sizeof(casadi_int);
  if (sz_w) *sz_w = 0*sizeof(casadi_real);
  return 0;
}

/* asmc_limit_saturation:(in[4])->(out[4]) */
static int casadi_f3(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem) {
  (void)iw; (void)w; (void)mem;
  casadi_real a0, a1, a2, a3, a4, a5;
  a0=arg[0]? arg[0][3] : 0;
  a1=arg[0]? arg[0][2] : 0;
  a2=arg[0]? arg[0][0] : 0;
  a3=casadi_fabs(a2);
  a4=arg[0]? arg[0][1] : 0;
  a5=casadi_fabs(a4);
  a3=casadi_fmax(a3,a5);
  a5=(a1*a3);
  a5=(a0<a5);
  a1=(a1*a3);
  a0=(a0/a1);
  a1=(a2*a0);
  a1=(a5?a1:0);
  a3=(!a5);
  a3=(a3?a2:0);
  a1=(a1+a3);
  if (res[0]!=0) res[0][0]=a1;
  a1=(a4*a0);
  a1=(a5?a1:0);
  a3=(!a5);
  a3=(a3?a4:0);
  a1=(a1+a3);
  if (res[0]!=0) res[0][1]=a1;
  a0=(a5?a0:0);
  a1=(!a5);
  a3=ASMC_R(1.);
  a1=(a1?a3:0);
  a0=(a0+a1);
  if (res[0]!=0) res[0][2]=a0;
  a5=(a5?a3:0);
  if (res[0]!=0) res[0][3]=a5;
  return 0;
}

int asmc_limit_saturation(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem){
  return casadi_f3(arg, res, iw, w, mem);
}

int asmc_limit_saturation_checkout(void) {
  return 0;
}

void asmc_limit_saturation_release(int mem) {
  (void)mem;
}

void asmc_limit_saturation_incref(void) {
}

void asmc_limit_saturation_decref(void) {
}

casadi_int asmc_limit_saturation_n_in(void) { return 1;}

casadi_int asmc_limit_saturation_n_out(void) { return 1;}

casadi_real asmc_limit_saturation_default_in(casadi_int i) {
  switch (i) {
    default: return 0;
  }
}

const char* asmc_limit_saturation_name_in(casadi_int i) {
  switch (i) {
    case 0: return "in";
    default: return 0;
  }
}

const char* asmc_limit_saturation_name_out(casadi_int i) {
  switch (i) {
    case 0: return "out";
    default: return 0;
  }
}

const casadi_int* asmc_limit_saturation_sparsity_in(casadi_int i) {
  switch (i) {
    case 0: return casadi_s7;
    default: return 0;
  }
}

const casadi_int* asmc_limit_saturation_sparsity_out(casadi_int i) {
  switch (i) {
    case 0: return casadi_s7;
    default: return 0;
  }
}

int asmc_limit_saturation_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w) {
  if (sz_arg) *sz_arg = 1;
  if (sz_res) *sz_res = 1;
  if (sz_iw) *sz_iw = 0;
  if (sz_w) *sz_w = 0;
  return 0;
}

int asmc_limit_saturation_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w) {
  if (sz_arg) *sz_arg = 1*sizeof(const casadi_real*);
  if (sz_res) *sz_res = 1*sizeof(casadi_real*);
  if (sz_iw) *sz_iw = 0*sizeof(casadi_int);
  if (sz_w) *sz_w = 0*sizeof(casadi_real);
  return 0;
}

/* asmc_limit_ramp:(in[7])->(out[3]) */
static int casadi_f4(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem) {
  (void)iw; (void)w; (void)mem;
  casadi_real a0, a1, a2, a3, a4, a5, a6, a7, a8, a9;
  a0=arg[0]? arg[0][5] : 0;
  a1=arg[0]? arg[0][6] : 0;
  a0=(a0*a1);
  a1=arg[0]? arg[0][4] : 0;
  a2=arg[0]? arg[0][2] : 0;
  a3=arg[0]? arg[0][0] : 0;
  a4=(a2-a3);
  a5=casadi_fabs(a4);
  a6=arg[0]? arg[0][3] : 0;
  a7=arg[0]? arg[0][1] : 0;
  a8=(a6-a7);
  a9=casadi_fabs(a8);
  a5=casadi_fmax(a5,a9);
  a9=(a1*a5);
  a9=(a0<a9);
  a1=(a1*a5);
  a0=(a0/a1);
  a4=(a4*a0);
  a2=(a2-a4);
  a2=(a9?a2:0);
  a4=(!a9);
  a4=(a4?a3:0);
  a2=(a2+a4);
  if (res[0]!=0) res[0][0]=a2;
  a8=(a8*a0);
  a6=(a6-a8);
  a6=(a9?a6:0);
  a8=(!a9);
  a8=(a8?a7:0);
  a6=(a6+a8);
  if (res[0]!=0) res[0][1]=a6;
  a6=ASMC_R(1.);
  a9=(a9?a6:0);
  if (res[0]!=0) res[0][2]=a9;
  return 0;
}

int asmc_limit_ramp(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem){
  return casadi_f4(arg, res, iw, w, mem);
}

int asmc_limit_ramp_checkout(void) {
  return 0;
}

void asmc_limit_ramp_release(int mem) {
  (void)mem;
}

void asmc_limit_ramp_incref(void) {
}

void asmc_limit_ramp_decref(void) {
}

casadi_int asmc_limit_ramp_n_in(void) { return 1;}

casadi_int asmc_limit_ramp_n_out(void) { return 1;}

casadi_real asmc_limit_ramp_default_in(casadi_int i) {
  switch (i) {
    default: return 0;
  }
}

const char* asmc_limit_ramp_name_in(casadi_int i) {
  switch (i) {
    case 0: return "in";
    default: return 0;
  }
}

const char* asmc_limit_ramp_name_out(casadi_int i) {
  switch (i) {
    case 0: return "out";
    default: return 0;
  }
}

const casadi_int* asmc_limit_ramp_sparsity_in(casadi_int i) {
  switch (i) {
    case 0: return casadi_s3;
    default: return 0;
  }
}

const casadi_int* asmc_limit_ramp_sparsity_out(casadi_int i) {
  switch (i) {
    case 0: return casadi_s0;
    default: return 0;
  }
}

int asmc_limit_ramp_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w) {
  if (sz_arg) *sz_arg = 1;
  if (sz_res) *sz_res = 1;
  if (sz_iw) *sz_iw = 0;
  if (sz_w) *sz_w = 0;
  return 0;
}

int asmc_limit_ramp_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w) {
  if (sz_arg) *sz_arg = 1*sizeof(const casadi_real*);
  if (sz_res) *sz_res = 1*sizeof(casadi_real*);
  if (sz_iw) *sz_iw = 0*sizeof(casadi_int);
  if (sz_w) *sz_w = 0*sizeof(casadi_real);
  return 0;
}

/* asmc_limit_ramp_turn_first:(in[7])->(out[3]) */
static int casadi_f5(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem) {
  (void)iw; (void)w; (void)mem;
  casadi_real a00, a01, a02, a03, a04, a05, a06, a07, a08, a09, a10, a11;
  a00=arg[0]? arg[0][5] : 0;
  a01=arg[0]? arg[0][6] : 0;
  a00=(a00*a01);
  a01=arg[0]? arg[0][4] : 0;
  a02=arg[0]? arg[0][2] : 0;
  a03=arg[0]? arg[0][0] : 0;
  a04=(a02-a03);
  a04=casadi_fabs(a04);
  a05=arg[0]? arg[0][3] : 0;
  a06=arg[0]? arg[0][1] : 0;
  a07=(a05-a06);
  a07=casadi_fabs(a07);
  a04=casadi_fmax(a04,a07);
  a04=(a01*a04);
  a04=(a00<a04);
  a00=(a00/a01);
  a01=(-a00);
  a07=ASMC_R(5.0000000000000000e-01);
  a08=(a07*a06);
  a09=(a07*a05);
  a08=(a08-a09);
  a10=(a07*a02);
  a11=(a07*a03);
  a10=(a10-a11);
  a08=(a08+a10);
  a08=casadi_fmin(a00,a08);
  a01=casadi_fmax(a01,a08);
  a02=(a02-a01);
  a08=casadi_fabs(a01);
  a00=(a00-a08);
  a08=(-a00);
  a07=(a07*a06);
  a07=(a07-a09);
  a07=(a07-a10);
  a00=casadi_fmin(a00,a07);
  a08=casadi_fmax(a08,a00);
  a02=(a02+a08);
  a02=(a04?a02:0);
  a00=(!a04);
  a00=(a00?a03:0);
  a02=(a02+a00);
  if (res[0]!=0) res[0][0]=a02;
  a05=(a05+a01);
  a05=(a05+a08);
  a05=(a04?a05:0);
  a08=(!a04);
  a08=(a08?a06:0);
  a05=(a05+a08);
  if (res[0]!=0) res[0][1]=a05;
  a05=ASMC_R(1.);
  a04=(a04?a05:0);
  if (res[0]!=0) res[0][2]=a04;
  return 0;
}

int asmc_limit_ramp_turn_first(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem){
  return casadi_f5(arg, res, iw, w, mem);
}

int asmc_limit_ramp_turn_first_checkout(void) {
  return 0;
}

void asmc_limit_ramp_turn_first_release(int mem) {
  (void)mem;
}

void asmc_limit_ramp_turn_first_incref(void) {
}

void asmc_limit_ramp_turn_first_decref(void) {
}

casadi_int asmc_limit_ramp_turn_first_n_in(void) { return 1;}

casadi_int asmc_limit_ramp_turn_first_n_out(void) { return 1;}

casadi_real asmc_limit_ramp_turn_first_default_in(casadi_int i) {
  switch (i) {
    default: return 0;
  }
}

const char* asmc_limit_ramp_turn_first_name_in(casadi_int i) {
  switch (i) {
    case 0: return "in";
    default: return 0;
  }
}

const char* asmc_limit_ramp_turn_first_name_out(casadi_int i) {
  switch (i) {
    case 0: return "out";
    default: return 0;
  }
}

const casadi_int* asmc_limit_ramp_turn_first_sparsity_in(casadi_int i) {
  switch (i) {
    case 0: return casadi_s3;
    default: return 0;
  }
}

const casadi_int* asmc_limit_ramp_turn_first_sparsity_out(casadi_int i) {
  switch (i) {
    case 0: return casadi_s0;
    default: return 0;
  }
}

int asmc_limit_ramp_turn_first_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w) {
  if (sz_arg) *sz_arg = 1;
  if (sz_res) *sz_res = 1;
  if (sz_iw) *sz_iw = 0;
  if (sz_w) *sz_w = 0;
  return 0;
}

int asmc_limit_ramp_turn_first_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w) {
  if (sz_arg) *sz_arg = 1*sizeof(const casadi_real*);
  if (sz_res) *sz_res = 1*sizeof(casadi_real*);
  if (sz_iw) *sz_iw = 0*sizeof(casadi_int);
  if (sz_w) *sz_w = 0*sizeof(casadi_real);
  return 0;
}

/* asmc_limit_turn_limit:(in[5])->(out[2]) */
static int casadi_f6(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem) {
  (void)iw; (void)w; (void)mem;
  casadi_real a0, a1, a2, a3, a4, a5, a6;
  a0=arg[0]? arg[0][0] : 0;
  a1=arg[0]? arg[0][1] : 0;
  a2=arg[0]? arg[0][4] : 0;
  a3=arg[0]? arg[0][2] : 0;
  a3=casadi_fabs(a3);
  a2=(a2*a3);
  a3=arg[0]? arg[0][3] : 0;
  a2=(a2+a3);
  a3=(a1-a2);
  a4=(a0<a3);
  a3=(a4?a3:0);
  a5=(!a4);
  a1=(a1+a2);
  a2=(a1<a0);
  a1=(a2?a1:0);
  a6=(!a2);
  a6=(a6?a0:0);
  a1=(a1+a6);
  a5=(a5?a1:0);
  a3=(a3+a5);
  if (res[0]!=0) res[0][0]=a3;
  a4=(a4||a2);
  a2=ASMC_R(1.);
  a4=(a4?a2:0);
  if (res[0]!=0) res[0][1]=a4;
  return 0;
}

int asmc_limit_turn_limit(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem){
  return casadi_f6(arg, res, iw, w, mem);
}

int asmc_limit_turn_limit_checkout(void) {
  return 0;
}

void asmc_limit_turn_limit_release(int mem) {
  (void)mem;
}

void asmc_limit_turn_limit_incref(void) {
}

void asmc_limit_turn_limit_decref(void) {
}

casadi_int asmc_limit_turn_limit_n_in(void) { return 1;}

casadi_int asmc_limit_turn_limit_n_out(void) { return 1;}

casadi_real asmc_limit_turn_limit_default_in(casadi_int i) {
  switch (i) {
    default: return 0;
  }
}

const char* asmc_limit_turn_limit_name_in(casadi_int i) {
  switch (i) {
    case 0: return "in";
    default: return 0;
  }
}

const char* asmc_limit_turn_limit_name_out(casadi_int i) {
  switch (i) {
    case 0: return "out";
    default: return 0;
  }
}

const casadi_int* asmc_limit_turn_limit_sparsity_in(casadi_int i) {
  switch (i) {
    case 0: return casadi_s1;
    default: return 0;
  }
}

const casadi_int* asmc_limit_turn_limit_sparsity_out(casadi_int i) {
  switch (i) {
    case 0: return casadi_s5;
    default: return 0;
  }
}

int asmc_limit_turn_limit_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w) {
  if (sz_arg) *sz_arg = 1;
  if (sz_res) *sz_res = 1;
  if (sz_iw) *sz_iw = 0;
  if (sz_w) *sz_w = 0;
  return 0;
}

int asmc_limit_turn_limit_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w) {
  if (sz_arg) *sz_arg = 1*sizeof(const casadi_real*);
  if (sz_res) *sz_res = 1*sizeof(casadi_real*);
  if (sz_iw) *sz_iw = 0*sizeof(casadi_int);
  if (sz_w) *sz_w = 0*sizeof(casadi_real);
  return 0;
}


#ifdef __cplusplus
} /* extern "C" */
#endif
