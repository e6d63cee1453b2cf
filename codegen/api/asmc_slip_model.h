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

/* @COEFFICIENT_MACROS@ */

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
