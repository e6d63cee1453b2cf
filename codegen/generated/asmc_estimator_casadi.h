/*
 * asmc_estimator_casadi.h: CasADi-generated periods of the online slip estimators
 *     (derivations.to_casadi.estimator_casadi, slope_estimator_casadi), routed through
 *     asmc_internal.h so -DASMC_SINGLE is single precision. Estimator expressions sha256:
 *     b6c01f2d5d3677d5054061bacd840590ff38e57bc5813ba33aa3d87d7f51de0e
 *     (derivations/slip_estimator.py); the IMU estimator: derivations/slope_estimator.py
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
#ifndef ASMC_ESTIMATOR_CASADI_H
#define ASMC_ESTIMATOR_CASADI_H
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

int asmc_estimator_step(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int asmc_estimator_step_checkout(void);
void asmc_estimator_step_release(int mem);
void asmc_estimator_step_incref(void);
void asmc_estimator_step_decref(void);
casadi_int asmc_estimator_step_n_in(void);
casadi_int asmc_estimator_step_n_out(void);
casadi_real asmc_estimator_step_default_in(casadi_int i);
const char* asmc_estimator_step_name_in(casadi_int i);
const char* asmc_estimator_step_name_out(casadi_int i);
const casadi_int* asmc_estimator_step_sparsity_in(casadi_int i);
const casadi_int* asmc_estimator_step_sparsity_out(casadi_int i);
int asmc_estimator_step_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int asmc_estimator_step_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define asmc_estimator_step_SZ_ARG 4
#define asmc_estimator_step_SZ_RES 1
#define asmc_estimator_step_SZ_IW 0
#define asmc_estimator_step_SZ_W 0
int asmc_slope_estimator_step(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int asmc_slope_estimator_step_checkout(void);
void asmc_slope_estimator_step_release(int mem);
void asmc_slope_estimator_step_incref(void);
void asmc_slope_estimator_step_decref(void);
casadi_int asmc_slope_estimator_step_n_in(void);
casadi_int asmc_slope_estimator_step_n_out(void);
casadi_real asmc_slope_estimator_step_default_in(casadi_int i);
const char* asmc_slope_estimator_step_name_in(casadi_int i);
const char* asmc_slope_estimator_step_name_out(casadi_int i);
const casadi_int* asmc_slope_estimator_step_sparsity_in(casadi_int i);
const casadi_int* asmc_slope_estimator_step_sparsity_out(casadi_int i);
int asmc_slope_estimator_step_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int asmc_slope_estimator_step_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define asmc_slope_estimator_step_SZ_ARG 1
#define asmc_slope_estimator_step_SZ_RES 1
#define asmc_slope_estimator_step_SZ_IW 0
#define asmc_slope_estimator_step_SZ_W 0
int asmc_slope_estimator_start(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int asmc_slope_estimator_start_checkout(void);
void asmc_slope_estimator_start_release(int mem);
void asmc_slope_estimator_start_incref(void);
void asmc_slope_estimator_start_decref(void);
casadi_int asmc_slope_estimator_start_n_in(void);
casadi_int asmc_slope_estimator_start_n_out(void);
casadi_real asmc_slope_estimator_start_default_in(casadi_int i);
const char* asmc_slope_estimator_start_name_in(casadi_int i);
const char* asmc_slope_estimator_start_name_out(casadi_int i);
const casadi_int* asmc_slope_estimator_start_sparsity_in(casadi_int i);
const casadi_int* asmc_slope_estimator_start_sparsity_out(casadi_int i);
int asmc_slope_estimator_start_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int asmc_slope_estimator_start_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define asmc_slope_estimator_start_SZ_ARG 1
#define asmc_slope_estimator_start_SZ_RES 1
#define asmc_slope_estimator_start_SZ_IW 0
#define asmc_slope_estimator_start_SZ_W 0
int asmc_aid_rule_step(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int asmc_aid_rule_step_checkout(void);
void asmc_aid_rule_step_release(int mem);
void asmc_aid_rule_step_incref(void);
void asmc_aid_rule_step_decref(void);
casadi_int asmc_aid_rule_step_n_in(void);
casadi_int asmc_aid_rule_step_n_out(void);
casadi_real asmc_aid_rule_step_default_in(casadi_int i);
const char* asmc_aid_rule_step_name_in(casadi_int i);
const char* asmc_aid_rule_step_name_out(casadi_int i);
const casadi_int* asmc_aid_rule_step_sparsity_in(casadi_int i);
const casadi_int* asmc_aid_rule_step_sparsity_out(casadi_int i);
int asmc_aid_rule_step_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int asmc_aid_rule_step_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define asmc_aid_rule_step_SZ_ARG 1
#define asmc_aid_rule_step_SZ_RES 1
#define asmc_aid_rule_step_SZ_IW 0
#define asmc_aid_rule_step_SZ_W 0
int asmc_lookahead_step(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int asmc_lookahead_step_checkout(void);
void asmc_lookahead_step_release(int mem);
void asmc_lookahead_step_incref(void);
void asmc_lookahead_step_decref(void);
casadi_int asmc_lookahead_step_n_in(void);
casadi_int asmc_lookahead_step_n_out(void);
casadi_real asmc_lookahead_step_default_in(casadi_int i);
const char* asmc_lookahead_step_name_in(casadi_int i);
const char* asmc_lookahead_step_name_out(casadi_int i);
const casadi_int* asmc_lookahead_step_sparsity_in(casadi_int i);
const casadi_int* asmc_lookahead_step_sparsity_out(casadi_int i);
int asmc_lookahead_step_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int asmc_lookahead_step_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define asmc_lookahead_step_SZ_ARG 1
#define asmc_lookahead_step_SZ_RES 1
#define asmc_lookahead_step_SZ_IW 0
#define asmc_lookahead_step_SZ_W 0
int asmc_pose_filter_step(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int asmc_pose_filter_step_checkout(void);
void asmc_pose_filter_step_release(int mem);
void asmc_pose_filter_step_incref(void);
void asmc_pose_filter_step_decref(void);
casadi_int asmc_pose_filter_step_n_in(void);
casadi_int asmc_pose_filter_step_n_out(void);
casadi_real asmc_pose_filter_step_default_in(casadi_int i);
const char* asmc_pose_filter_step_name_in(casadi_int i);
const char* asmc_pose_filter_step_name_out(casadi_int i);
const casadi_int* asmc_pose_filter_step_sparsity_in(casadi_int i);
const casadi_int* asmc_pose_filter_step_sparsity_out(casadi_int i);
int asmc_pose_filter_step_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int asmc_pose_filter_step_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define asmc_pose_filter_step_SZ_ARG 1
#define asmc_pose_filter_step_SZ_RES 1
#define asmc_pose_filter_step_SZ_IW 0
#define asmc_pose_filter_step_SZ_W 0
void asmc_est_cg__casadi_version(int* major, int* minor, int* patch);
int asmc_est_cg__casadi_int_size(void);
int asmc_est_cg__casadi_real_size(void);
#ifdef __cplusplus
} /* extern "C" */
#endif
#endif /* ASMC_ESTIMATOR_CASADI_H */
