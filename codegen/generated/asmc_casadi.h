/*
 * asmc_casadi.h: CasADi-generated law, wheel-speed and command-limit functions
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
#ifndef ASMC_CASADI_H
#define ASMC_CASADI_H
#include "asmc_internal.h"
#ifdef __cplusplus
extern "C" {
#endif

#ifndef casadi_real
#define casadi_real asmc_real
#endif

#ifndef casadi_int
#define casadi_int int
#endif

int asmc_law(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int asmc_law_checkout(void);
void asmc_law_release(int mem);
void asmc_law_incref(void);
void asmc_law_decref(void);
casadi_int asmc_law_n_in(void);
casadi_int asmc_law_n_out(void);
casadi_real asmc_law_default_in(casadi_int i);
const char* asmc_law_name_in(casadi_int i);
const char* asmc_law_name_out(casadi_int i);
const casadi_int* asmc_law_sparsity_in(casadi_int i);
const casadi_int* asmc_law_sparsity_out(casadi_int i);
int asmc_law_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int asmc_law_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define asmc_law_SZ_ARG 4
#define asmc_law_SZ_RES 3
#define asmc_law_SZ_IW 0
#define asmc_law_SZ_W 0
int asmc_wheels(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int asmc_wheels_checkout(void);
void asmc_wheels_release(int mem);
void asmc_wheels_incref(void);
void asmc_wheels_decref(void);
casadi_int asmc_wheels_n_in(void);
casadi_int asmc_wheels_n_out(void);
casadi_real asmc_wheels_default_in(casadi_int i);
const char* asmc_wheels_name_in(casadi_int i);
const char* asmc_wheels_name_out(casadi_int i);
const casadi_int* asmc_wheels_sparsity_in(casadi_int i);
const casadi_int* asmc_wheels_sparsity_out(casadi_int i);
int asmc_wheels_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int asmc_wheels_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define asmc_wheels_SZ_ARG 1
#define asmc_wheels_SZ_RES 1
#define asmc_wheels_SZ_IW 0
#define asmc_wheels_SZ_W 0
int asmc_recover(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int asmc_recover_checkout(void);
void asmc_recover_release(int mem);
void asmc_recover_incref(void);
void asmc_recover_decref(void);
casadi_int asmc_recover_n_in(void);
casadi_int asmc_recover_n_out(void);
casadi_real asmc_recover_default_in(casadi_int i);
const char* asmc_recover_name_in(casadi_int i);
const char* asmc_recover_name_out(casadi_int i);
const casadi_int* asmc_recover_sparsity_in(casadi_int i);
const casadi_int* asmc_recover_sparsity_out(casadi_int i);
int asmc_recover_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int asmc_recover_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define asmc_recover_SZ_ARG 5
#define asmc_recover_SZ_RES 4
#define asmc_recover_SZ_IW 0
#define asmc_recover_SZ_W 0
int asmc_limit_saturation(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int asmc_limit_saturation_checkout(void);
void asmc_limit_saturation_release(int mem);
void asmc_limit_saturation_incref(void);
void asmc_limit_saturation_decref(void);
casadi_int asmc_limit_saturation_n_in(void);
casadi_int asmc_limit_saturation_n_out(void);
casadi_real asmc_limit_saturation_default_in(casadi_int i);
const char* asmc_limit_saturation_name_in(casadi_int i);
const char* asmc_limit_saturation_name_out(casadi_int i);
const casadi_int* asmc_limit_saturation_sparsity_in(casadi_int i);
const casadi_int* asmc_limit_saturation_sparsity_out(casadi_int i);
int asmc_limit_saturation_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int asmc_limit_saturation_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define asmc_limit_saturation_SZ_ARG 1
#define asmc_limit_saturation_SZ_RES 1
#define asmc_limit_saturation_SZ_IW 0
#define asmc_limit_saturation_SZ_W 0
int asmc_limit_ramp(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int asmc_limit_ramp_checkout(void);
void asmc_limit_ramp_release(int mem);
void asmc_limit_ramp_incref(void);
void asmc_limit_ramp_decref(void);
casadi_int asmc_limit_ramp_n_in(void);
casadi_int asmc_limit_ramp_n_out(void);
casadi_real asmc_limit_ramp_default_in(casadi_int i);
const char* asmc_limit_ramp_name_in(casadi_int i);
const char* asmc_limit_ramp_name_out(casadi_int i);
const casadi_int* asmc_limit_ramp_sparsity_in(casadi_int i);
const casadi_int* asmc_limit_ramp_sparsity_out(casadi_int i);
int asmc_limit_ramp_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int asmc_limit_ramp_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define asmc_limit_ramp_SZ_ARG 1
#define asmc_limit_ramp_SZ_RES 1
#define asmc_limit_ramp_SZ_IW 0
#define asmc_limit_ramp_SZ_W 0
int asmc_limit_ramp_turn_first(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int asmc_limit_ramp_turn_first_checkout(void);
void asmc_limit_ramp_turn_first_release(int mem);
void asmc_limit_ramp_turn_first_incref(void);
void asmc_limit_ramp_turn_first_decref(void);
casadi_int asmc_limit_ramp_turn_first_n_in(void);
casadi_int asmc_limit_ramp_turn_first_n_out(void);
casadi_real asmc_limit_ramp_turn_first_default_in(casadi_int i);
const char* asmc_limit_ramp_turn_first_name_in(casadi_int i);
const char* asmc_limit_ramp_turn_first_name_out(casadi_int i);
const casadi_int* asmc_limit_ramp_turn_first_sparsity_in(casadi_int i);
const casadi_int* asmc_limit_ramp_turn_first_sparsity_out(casadi_int i);
int asmc_limit_ramp_turn_first_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int asmc_limit_ramp_turn_first_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define asmc_limit_ramp_turn_first_SZ_ARG 1
#define asmc_limit_ramp_turn_first_SZ_RES 1
#define asmc_limit_ramp_turn_first_SZ_IW 0
#define asmc_limit_ramp_turn_first_SZ_W 0
int asmc_limit_turn_limit(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int asmc_limit_turn_limit_checkout(void);
void asmc_limit_turn_limit_release(int mem);
void asmc_limit_turn_limit_incref(void);
void asmc_limit_turn_limit_decref(void);
casadi_int asmc_limit_turn_limit_n_in(void);
casadi_int asmc_limit_turn_limit_n_out(void);
casadi_real asmc_limit_turn_limit_default_in(casadi_int i);
const char* asmc_limit_turn_limit_name_in(casadi_int i);
const char* asmc_limit_turn_limit_name_out(casadi_int i);
const casadi_int* asmc_limit_turn_limit_sparsity_in(casadi_int i);
const casadi_int* asmc_limit_turn_limit_sparsity_out(casadi_int i);
int asmc_limit_turn_limit_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int asmc_limit_turn_limit_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define asmc_limit_turn_limit_SZ_ARG 1
#define asmc_limit_turn_limit_SZ_RES 1
#define asmc_limit_turn_limit_SZ_IW 0
#define asmc_limit_turn_limit_SZ_W 0
void asmc_cg__casadi_version(int* major, int* minor, int* patch);
int asmc_cg__casadi_int_size(void);
int asmc_cg__casadi_real_size(void);
#ifdef __cplusplus
} /* extern "C" */
#endif
#endif /* ASMC_CASADI_H */
