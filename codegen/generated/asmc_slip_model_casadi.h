/*
 * asmc_slip_model_casadi.h: CasADi-generated evaluation of the slip model with inputs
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
#ifndef ASMC_SLIP_MODEL_CASADI_H
#define ASMC_SLIP_MODEL_CASADI_H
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

int asmc_slip_eval(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int asmc_slip_eval_checkout(void);
void asmc_slip_eval_release(int mem);
void asmc_slip_eval_incref(void);
void asmc_slip_eval_decref(void);
casadi_int asmc_slip_eval_n_in(void);
casadi_int asmc_slip_eval_n_out(void);
casadi_real asmc_slip_eval_default_in(casadi_int i);
const char* asmc_slip_eval_name_in(casadi_int i);
const char* asmc_slip_eval_name_out(casadi_int i);
const casadi_int* asmc_slip_eval_sparsity_in(casadi_int i);
const casadi_int* asmc_slip_eval_sparsity_out(casadi_int i);
int asmc_slip_eval_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int asmc_slip_eval_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define asmc_slip_eval_SZ_ARG 1
#define asmc_slip_eval_SZ_RES 1
#define asmc_slip_eval_SZ_IW 0
#define asmc_slip_eval_SZ_W 0
void asmc_slip_cg__casadi_version(int* major, int* minor, int* patch);
int asmc_slip_cg__casadi_int_size(void);
int asmc_slip_cg__casadi_real_size(void);
#ifdef __cplusplus
} /* extern "C" */
#endif
#endif /* ASMC_SLIP_MODEL_CASADI_H */
