/*
 * asmc_slip_model.h: fixed slip model API (hand-written template codegen/api/, coefficient
 *     indices from derivations.slope_model)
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
#ifndef ASMC_SLIP_MODEL_H
#define ASMC_SLIP_MODEL_H
/* Fixed slip model with inputs (derivations/slope_model.py): each period, sigma, i and the
 * effective-track scale chi from the IMU's body-frame gravity, the reference speed and turn rate,
 * with coefficients identified offline (ASMC_TUNED_SLIP_MODEL, antislip_smc_gains.h). No state,
 * no adaptation: the same coefficients every period.
 *
 * Same conventions as the law: C99, no dynamic memory, no mutable globals; double, or float with
 * -DASMC_SINGLE. Call order each period: asmc_slip_model_evaluate, then asmc_control (sigma), then
 * asmc_wheel_speeds with i_left, i_right and a vehicle whose track_width is
 * vehicle.track_width * track_scale.
 */
#include "antislip_smc.h"

/* Coefficients of derivations.slope_model (order of COEFFICIENT_NAMES). Generated with sigma_max 0.57735026918962573, chi_min 0.5, chi_max 5, i_max 0.5, creep_v0 0.050000000000000003, v_floor 0.20000000000000001:
 * |sigma| <= sigma_max, chi_min <= chi <= chi_max, |i| <= i_max; creep_v0 and v_floor [m/s] as in
 * derivations/slope_model.py. */
#define ASMC_SLIP_MODEL_COEFFICIENTS 13
#define ASMC_SLIP_SIGMA_0 0
#define ASMC_SLIP_A_S 1
#define ASMC_SLIP_A_G 2
#define ASMC_SLIP_A_C 3
#define ASMC_SLIP_A_X 4
#define ASMC_SLIP_A_W 5
#define ASMC_SLIP_A_CC 6
#define ASMC_SLIP_K_0 7
#define ASMC_SLIP_K_Y 8
#define ASMC_SLIP_K_W 9
#define ASMC_SLIP_K_YW 10
#define ASMC_SLIP_I_0 11
#define ASMC_SLIP_I_X 12

/* Largest allowed | |gravity_body| - 1 | (the estimator's default gravity_tolerance). Override
 * with -DASMC_GRAVITY_TOLERANCE=... */
#ifndef ASMC_GRAVITY_TOLERANCE
#define ASMC_GRAVITY_TOLERANCE 0.1
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* The coefficients, in the order of the ASMC_SLIP_* indices above (a gains file's "slip_model"). */
typedef struct { asmc_real coefficients[ASMC_SLIP_MODEL_COEFFICIENTS]; } asmc_slip_model;

/* This period's slip from the model: gravity_body is the unit vector of gravity in the body frame
 * from the IMU (x forward, y left, z up; (0, 0, -1) on level ground, y < 0 when the left side is
 * uphill), v [m/s] and omega [rad/s] the reference's speed and turn rate (v_d, omega_d). Writes
 * out->sigma (for asmc_control), out->i_left = out->i_right = i (for asmc_wheel_speeds),
 * out->track_scale = chi and out->x_eff [m] (the yaw share of the lateral velocity), clamped to
 * the bounds above. Errors, with *out untouched: ASMC_ERR_ARGUMENT for a NULL pointer;
 * ASMC_ERR_NONFINITE for NaN/Inf in a coefficient, the gravity, v or omega, or a non-finite result;
 * ASMC_ERR_GRAVITY when | |gravity_body| - 1 | > ASMC_GRAVITY_TOLERANCE. */
int asmc_slip_model_evaluate(const asmc_slip_model *model, const asmc_real gravity_body[3], asmc_real v,
                             asmc_real omega, asmc_slip_estimate *out);

#ifdef __cplusplus
}
#endif

#endif /* ASMC_SLIP_MODEL_H */
