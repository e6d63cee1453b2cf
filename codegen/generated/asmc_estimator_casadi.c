/*
 * asmc_estimator_casadi.c: CasADi-generated period of the online slip estimator
 *     (derivations.to_casadi.estimator_casadi), routed through asmc_internal.h so
 *     -DASMC_SINGLE is single precision. Estimator expressions sha256:
 *     b6c01f2d5d3677d5054061bacd840590ff38e57bc5813ba33aa3d87d7f51de0e
 *     (derivations/slip_estimator.py)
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
#include "asmc_estimator_casadi.h"
#ifdef __cplusplus
extern "C" {
#endif

/* How to prefix internal symbols */
#ifdef CASADI_CODEGEN_PREFIX
  #define CASADI_NAMESPACE_CONCAT(NS, ID) _CASADI_NAMESPACE_CONCAT(NS, ID)
  #define _CASADI_NAMESPACE_CONCAT(NS, ID) NS ## ID
  #define CASADI_PREFIX(ID) CASADI_NAMESPACE_CONCAT(CODEGEN_PREFIX, ID)
#else
  #define CASADI_PREFIX(ID) asmc_est_cg__ ## ID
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
#define casadi_s2 CASADI_PREFIX(s2)
#define casadi_s3 CASADI_PREFIX(s3)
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
void asmc_est_cg__casadi_version(int* major, int* minor, int* patch) {
  *major = 3;
  *minor = 8;
  *patch = 2;
}
int asmc_est_cg__casadi_int_size(void) { return (int) sizeof(casadi_int); }
int asmc_est_cg__casadi_real_size(void) { return (int) sizeof(casadi_real); }

static const casadi_int casadi_s0[3] = {7, 1, 1};
static const casadi_int casadi_s1[3] = {9, 1, 1};
static const casadi_int casadi_s2[3] = {2, 1, 1};
static const casadi_int casadi_s3[3] = {10, 1, 1};

/* asmc_estimator_step:(state[7],measurement[9],vehicle[2],params[9])->(out[10]) */
static int casadi_f0(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem) {
  (void)iw; (void)w; (void)mem;
  casadi_real a00, a01, a02, a03, a04, a05, a06, a07, a08, a09, a10, a11;
  casadi_real a12, a13, a14, a15, a16, a17, a18, a19, a20, a21, a22, a23;
  casadi_real a24, a25, a26, a27, a28, a29, a30, a31, a32, a33, a34, a35;
  casadi_real a36, a37, a38, a39;
  a00=ASMC_R(1.5707963267948966e+00);
  a01=arg[1]? arg[1][2] : 0;
  a02=arg[1]? arg[1][5] : 0;
  a02=(a01-a02);
  a03=ASMC_SIN(a02);
  a03=(-a03);
  a02=ASMC_COS(a02);
  a03=ASMC_ATAN2(a03,a02);
  a02=casadi_fabs(a03);
  a00=(a00<a02);
  a02=arg[3]? arg[3][3] : 0;
  a04=arg[1]? arg[1][8] : 0;
  a05=casadi_fabs(a03);
  a06=ASMC_R(2.0000000000000000e-02);
  a05=(a05<a06);
  a06=ASMC_R(5.2083333333333333e-04);
  a07=casadi_sq(a03);
  a07=casadi_sq(a07);
  a06=(a06*a07);
  a07=ASMC_R(4.1666666666666664e-02);
  a08=casadi_sq(a03);
  a07=(a07*a08);
  a06=(a06-a07);
  a07=ASMC_R(1.);
  a06=(a06+a07);
  a06=(a05?a06:0);
  a05=(!a05);
  a08=ASMC_R(5.0000000000000000e-01);
  a09=(a08*a03);
  a09=ASMC_SIN(a09);
  a09=(ASMC_R(2.)*a09);
  a09=(a09/a03);
  a05=(a05?a09:0);
  a06=(a06+a05);
  a05=arg[1]? arg[1][6] : 0;
  a09=arg[0]? arg[0][2] : 0;
  a10=(a05*a09);
  a11=arg[2]? arg[2][0] : 0;
  a12=(a08*a11);
  a13=(a10*a12);
  a14=(a06*a13);
  a15=arg[1]? arg[1][7] : 0;
  a16=arg[0]? arg[0][3] : 0;
  a17=(a15*a16);
  a18=(a17*a12);
  a19=(a06*a18);
  a14=(a14+a19);
  a19=arg[1]? arg[1][3] : 0;
  a20=arg[1]? arg[1][0] : 0;
  a21=(a19-a20);
  a22=(a08*a03);
  a22=(a22+a01);
  a23=ASMC_COS(a22);
  a21=(a21*a23);
  a23=arg[1]? arg[1][4] : 0;
  a24=arg[1]? arg[1][1] : 0;
  a25=(a23-a24);
  a22=ASMC_SIN(a22);
  a25=(a25*a22);
  a21=(a21+a25);
  a25=(a21/a04);
  a14=(a14-a25);
  a14=casadi_fabs(a14);
  a14=(a04*a14);
  a14=(a02<a14);
  a00=(a00||a14);
  a14=arg[0]? arg[0][0] : 0;
  a25=(a06*a14);
  a25=(a25*a12);
  a10=(a10+a17);
  a25=(a25*a10);
  a19=(a19-a20);
  a20=(a08*a03);
  a20=(a20+a01);
  a01=ASMC_SIN(a20);
  a19=(a19*a01);
  a23=(a23-a24);
  a20=ASMC_COS(a20);
  a23=(a23*a20);
  a19=(a19-a23);
  a23=(a19/a04);
  a25=(a25-a23);
  a25=casadi_fabs(a25);
  a25=(a04*a25);
  a02=(a02<a25);
  a00=(a00||a02);
  a02=arg[3]? arg[3][4] : 0;
  a25=(ASMC_R(2.)*a04);
  a23=arg[2]? arg[2][1] : 0;
  a20=(a08*a23);
  a20=(a20*a03);
  a20=(a20/a04);
  a20=(a20+a13);
  a20=(a20-a18);
  a20=casadi_fabs(a20);
  a25=(a25*a20);
  a25=(a25/a23);
  a02=(a02<a25);
  a00=(a00||a02);
  a00=(a00?a07:0);
  a02=ASMC_R(0.);
  a25=(a00==a02);
  a20=arg[3]? arg[3][2] : 0;
  a18=(a08*a11);
  a18=(a18*a06);
  a02=(a00==a02);
  a13=(a08*a11);
  a24=(a05+a15);
  a24=casadi_fabs(a24);
  a13=(a13*a24);
  a13=(a20<=a13);
  a02=(a02&&a13);
  a02=(a02?a07:0);
  a13=(a02==a07);
  a24=arg[3]? arg[3][7] : 0;
  a01=(a07-a24);
  a10=arg[3]? arg[3][8] : 0;
  a17=(a07-a10);
  a12=arg[0]? arg[0][4] : 0;
  a22=(a08*a11);
  a22=(a22*a06);
  a26=(a05*a22);
  a27=(a12*a26);
  a28=arg[0]? arg[0][5] : 0;
  a22=(a15*a22);
  a29=(a28*a22);
  a27=(a27+a29);
  a29=(a21/a04);
  a30=(a09*a26);
  a31=(a16*a22);
  a30=(a30+a31);
  a29=(a29-a30);
  a29=(a27*a29);
  a30=arg[3]? arg[3][1] : 0;
  a27=(a26*a27);
  a27=(a30+a27);
  a26=(a28*a26);
  a31=arg[0]? arg[0][6] : 0;
  a32=(a31*a22);
  a26=(a26+a32);
  a22=(a22*a26);
  a27=(a27+a22);
  a29=(a29/a27);
  a29=(a09+a29);
  a27=(a08*a11);
  a27=(a27*a06);
  a22=(a05*a27);
  a26=(a12*a22);
  a27=(a15*a27);
  a32=(a28*a27);
  a26=(a26+a32);
  a32=(a28*a22);
  a33=(a31*a27);
  a32=(a32+a33);
  a33=(a26*a32);
  a22=(a22*a26);
  a22=(a30+a22);
  a27=(a27*a32);
  a22=(a22+a27);
  a33=(a33/a22);
  a33=(a28-a33);
  a33=(a33/a30);
  a22=(a08*a33);
  a22=(a22*a11);
  a22=(a22*a15);
  a27=(a08*a11);
  a27=(a27*a06);
  a32=(a05*a27);
  a26=(a12*a32);
  a27=(a15*a27);
  a34=(a28*a27);
  a26=(a26+a34);
  a34=casadi_sq(a26);
  a26=(a32*a26);
  a26=(a30+a26);
  a32=(a28*a32);
  a35=(a31*a27);
  a32=(a32+a35);
  a27=(a27*a32);
  a26=(a26+a27);
  a34=(a34/a26);
  a34=(a12-a34);
  a34=(a34/a30);
  a26=(a08*a11);
  a27=(a05*a26);
  a32=(a34*a27);
  a22=(a22-a32);
  a32=(a29*a27);
  a35=(a08*a11);
  a35=(a35*a06);
  a36=(a05*a35);
  a37=(a28*a36);
  a35=(a15*a35);
  a38=(a31*a35);
  a37=(a37+a38);
  a21=(a21/a04);
  a38=(a09*a36);
  a39=(a16*a35);
  a38=(a38+a39);
  a21=(a21-a38);
  a21=(a37*a21);
  a38=(a12*a36);
  a39=(a28*a35);
  a38=(a38+a39);
  a36=(a36*a38);
  a36=(a30+a36);
  a35=(a35*a37);
  a36=(a36+a35);
  a21=(a21/a36);
  a21=(a16+a21);
  a26=(a15*a26);
  a36=(a21*a26);
  a32=(a32-a36);
  a36=(a08*a23);
  a36=(a36*a03);
  a36=(a36/a04);
  a32=(a32+a36);
  a32=(a22*a32);
  a36=(a08*a11);
  a36=(a36*a06);
  a06=(a05*a36);
  a35=(a28*a06);
  a36=(a15*a36);
  a37=(a31*a36);
  a35=(a35+a37);
  a37=casadi_sq(a35);
  a38=(a12*a06);
  a39=(a28*a36);
  a38=(a38+a39);
  a06=(a06*a38);
  a06=(a30+a06);
  a36=(a36*a35);
  a06=(a06+a36);
  a37=(a37/a06);
  a37=(a31-a37);
  a37=(a37/a30);
  a30=(a08*a37);
  a30=(a30*a11);
  a30=(a30*a15);
  a06=(a33*a27);
  a30=(a30-a06);
  a26=(a26*a30);
  a27=(a27*a22);
  a26=(a26-a27);
  a26=(a26+a07);
  a32=(a32/a26);
  a32=(a29+a32);
  a17=casadi_fmax(a17,a32);
  a01=casadi_fmin(a01,a17);
  a01=(a13?a01:0);
  a13=(!a13);
  a13=(a13?a09:0);
  a01=(a01+a13);
  a13=(a01*a05);
  a09=(a02==a07);
  a24=(a07-a24);
  a10=(a07-a10);
  a17=(a08*a37);
  a17=(a17*a11);
  a17=(a17*a15);
  a32=(a08*a11);
  a26=(a05*a32);
  a27=(a33*a26);
  a17=(a17-a27);
  a29=(a29*a26);
  a32=(a15*a32);
  a27=(a21*a32);
  a29=(a29-a27);
  a23=(a08*a23);
  a23=(a23*a03);
  a23=(a23/a04);
  a29=(a29+a23);
  a29=(a17*a29);
  a17=(a17*a32);
  a32=(a08*a33);
  a32=(a32*a11);
  a32=(a32*a15);
  a23=(a34*a26);
  a32=(a32-a23);
  a26=(a26*a32);
  a17=(a17-a26);
  a17=(a17+a07);
  a29=(a29/a17);
  a21=(a21+a29);
  a10=casadi_fmax(a10,a21);
  a24=casadi_fmin(a24,a10);
  a24=(a09?a24:0);
  a09=(!a09);
  a09=(a09?a16:0);
  a24=(a24+a09);
  a09=(a24*a15);
  a13=(a13+a09);
  a18=(a18*a13);
  a13=casadi_fabs(a18);
  a20=(a20<=a13);
  a25=(a25&&a20);
  a25=(a25?a07:0);
  a20=(a25==a07);
  a13=arg[3]? arg[3][6] : 0;
  a09=(-a13);
  a16=arg[0]? arg[0][1] : 0;
  a10=(a16*a18);
  a19=(a19/a04);
  a04=(a18*a14);
  a19=(a19-a04);
  a10=(a10*a19);
  a18=casadi_sq(a18);
  a18=(a16*a18);
  a19=arg[3]? arg[3][0] : 0;
  a18=(a18+a19);
  a10=(a10/a18);
  a10=(a10+a14);
  a09=casadi_fmax(a09,a10);
  a13=casadi_fmin(a13,a09);
  a13=(a20?a13:0);
  a20=(!a20);
  a20=(a20?a14:0);
  a13=(a13+a20);
  if (res[0]!=0) res[0][0]=a13;
  a13=(a25==a07);
  a20=arg[3]? arg[3][5] : 0;
  a18=(a16/a18);
  a18=casadi_fmin(a20,a18);
  a18=(a13?a18:0);
  a13=(!a13);
  a13=(a13?a16:0);
  a18=(a18+a13);
  if (res[0]!=0) res[0][1]=a18;
  if (res[0]!=0) res[0][2]=a01;
  if (res[0]!=0) res[0][3]=a24;
  a24=(a02==a07);
  a01=(a34+a37);
  a18=(a08*a33);
  a18=(a18*a11);
  a18=(a18*a15);
  a13=(a08*a11);
  a16=(a05*a13);
  a14=(a34*a16);
  a18=(a18-a14);
  a14=casadi_sq(a18);
  a13=(a15*a13);
  a09=(a08*a37);
  a09=(a09*a11);
  a09=(a09*a15);
  a10=(a33*a16);
  a09=(a09-a10);
  a13=(a13*a09);
  a16=(a16*a18);
  a13=(a13-a16);
  a13=(a13+a07);
  a14=(a14/a13);
  a01=(a01-a14);
  a09=casadi_sq(a09);
  a09=(a09/a13);
  a01=(a01-a09);
  a09=(a20<a01);
  a20=(a20/a01);
  a20=(a09?a20:0);
  a09=(!a09);
  a09=(a09?a07:0);
  a20=(a20+a09);
  a09=(a08*a33);
  a09=(a09*a11);
  a09=(a09*a15);
  a01=(a08*a11);
  a13=(a05*a01);
  a14=(a34*a13);
  a09=(a09-a14);
  a14=casadi_sq(a09);
  a01=(a15*a01);
  a16=(a08*a37);
  a16=(a16*a11);
  a16=(a16*a15);
  a18=(a33*a13);
  a16=(a16-a18);
  a01=(a01*a16);
  a13=(a13*a09);
  a01=(a01-a13);
  a01=(a01+a07);
  a14=(a14/a01);
  a14=(a34-a14);
  a14=(a20*a14);
  a14=(a24?a14:0);
  a24=(!a24);
  a24=(a24?a12:0);
  a14=(a14+a24);
  if (res[0]!=0) res[0][4]=a14;
  a14=(a02==a07);
  a24=(a08*a33);
  a24=(a24*a11);
  a24=(a24*a15);
  a12=(a08*a11);
  a01=(a05*a12);
  a13=(a34*a01);
  a24=(a24-a13);
  a13=(a08*a37);
  a13=(a13*a11);
  a13=(a13*a15);
  a09=(a33*a01);
  a13=(a13-a09);
  a09=(a24*a13);
  a12=(a15*a12);
  a12=(a12*a13);
  a01=(a01*a24);
  a12=(a12-a01);
  a12=(a12+a07);
  a09=(a09/a12);
  a09=(a33-a09);
  a09=(a20*a09);
  a09=(a14?a09:0);
  a14=(!a14);
  a14=(a14?a28:0);
  a09=(a09+a14);
  if (res[0]!=0) res[0][5]=a09;
  a09=(a02==a07);
  a14=(a08*a37);
  a14=(a14*a11);
  a14=(a14*a15);
  a28=(a08*a11);
  a05=(a05*a28);
  a12=(a33*a05);
  a14=(a14-a12);
  a12=casadi_sq(a14);
  a28=(a15*a28);
  a28=(a28*a14);
  a08=(a08*a33);
  a08=(a08*a11);
  a08=(a08*a15);
  a34=(a34*a05);
  a08=(a08-a34);
  a05=(a05*a08);
  a28=(a28-a05);
  a28=(a28+a07);
  a12=(a12/a28);
  a37=(a37-a12);
  a20=(a20*a37);
  a20=(a09?a20:0);
  a09=(!a09);
  a09=(a09?a31:0);
  a20=(a20+a09);
  if (res[0]!=0) res[0][6]=a20;
  if (res[0]!=0) res[0][7]=a02;
  if (res[0]!=0) res[0][8]=a25;
  if (res[0]!=0) res[0][9]=a00;
  return 0;
}

int asmc_estimator_step(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem){
  return casadi_f0(arg, res, iw, w, mem);
}

int asmc_estimator_step_checkout(void) {
  return 0;
}

void asmc_estimator_step_release(int mem) {
  (void)mem;
}

void asmc_estimator_step_incref(void) {
}

void asmc_estimator_step_decref(void) {
}

casadi_int asmc_estimator_step_n_in(void) { return 4;}

casadi_int asmc_estimator_step_n_out(void) { return 1;}

casadi_real asmc_estimator_step_default_in(casadi_int i) {
  switch (i) {
    default: return 0;
  }
}

const char* asmc_estimator_step_name_in(casadi_int i) {
  switch (i) {
    case 0: return "state";
    case 1: return "measurement";
    case 2: return "vehicle";
    case 3: return "params";
    default: return 0;
  }
}

const char* asmc_estimator_step_name_out(casadi_int i) {
  switch (i) {
    case 0: return "out";
    default: return 0;
  }
}

const casadi_int* asmc_estimator_step_sparsity_in(casadi_int i) {
  switch (i) {
    case 0: return casadi_s0;
    case 1: return casadi_s1;
    case 2: return casadi_s2;
    case 3: return casadi_s1;
    default: return 0;
  }
}

const casadi_int* asmc_estimator_step_sparsity_out(casadi_int i) {
  switch (i) {
    case 0: return casadi_s3;
    default: return 0;
  }
}

int asmc_estimator_step_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w) {
  if (sz_arg) *sz_arg = 4;
  if (sz_res) *sz_res = 1;
  if (sz_iw) *sz_iw = 0;
  if (sz_w) *sz_w = 0;
  return 0;
}

int asmc_estimator_step_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w) {
  if (sz_arg) *sz_arg = 4*sizeof(const casadi_real*);
  if (sz_res) *sz_res = 1*sizeof(casadi_real*);
  if (sz_iw) *sz_iw = 0*sizeof(casadi_int);
  if (sz_w) *sz_w = 0*sizeof(casadi_real);
  return 0;
}


#ifdef __cplusplus
} /* extern "C" */
#endif
