/*
 * asmc_estimator.h: online slip estimator API (hand-written template codegen/api/). Estimator
 *     expressions sha256: b6c01f2d5d3677d5054061bacd840590ff38e57bc5813ba33aa3d87d7f51de0e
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
#ifndef ASMC_ESTIMATOR_H
#define ASMC_ESTIMATOR_H
/* Online slip estimator (derivations/slip_estimator.py): sigma, i_left, i_right from the
 * measured pose and the wheel speeds applied, once per control period, before asmc_control.
 *
 * Same conventions as the law: C99, no dynamic memory, no mutable globals, the state is
 * caller-allocated; double, or float with -DASMC_SINGLE. Method: cascaded recursive least
 * squares with forgetting on the exact discretisation of Eqs. 8 and 11 over one period
 * (ZOH wheel speeds); outlier gate, freeze when unobservable, covariance bound, clamps.
 */
#include "antislip_smc.h"

#ifdef __cplusplus
extern "C" {
#endif

/* asmc_slip_estimate (antislip_smc.h): sigma for asmc_control; i_left, i_right, longitudinal slip
 * ratios for asmc_wheel_speeds (signed: a skid-steer inner wheel may slip backwards); this
 * estimator leaves track_scale at 1 and x_eff at 0. */

/* Tuning (derivations.estimator_numeric.EstimatorParams, same names and order):
 * forgetting factors in (0, 1]; freeze below v_min [m/s]; a period is an outlier above
 * gate_position [m] or gate_heading [rad]; covariances <= cov_max; clamps |sigma| <= sigma_max,
 * i_min <= i <= i_max (< 1); initial estimates and variances (<= cov_max). */
typedef struct {
    asmc_real lambda_sigma, lambda_p, v_min, gate_position, gate_heading, cov_max,
        sigma_max, i_min, i_max, sigma0, i_left0, i_right0, P0_sigma, P0_p;
} asmc_estimator_params;

/* Caller-allocated state; touch it only through the two calls. */
typedef struct {
    asmc_real sigma, P_sigma, p_left, p_right, P_11, P_12, P_22; /* p = 1 - i */
    asmc_real x_prev, y_prev, theta_prev;
    int has_prev, ready;
    asmc_estimator_params params;
    asmc_real wheel_radius, track_width;
} asmc_estimator;

/* Validates params and vehicle (radius, track > 0) and starts from the initial estimates.
 * ASMC_ERR_ARGUMENT for NULL or invalid values: the state then gives zero slip and every
 * update returns ASMC_ERR_ARGUMENT until a successful init. */
int asmc_estimator_init(asmc_estimator *est, const asmc_estimator_params *params,
                        const asmc_vehicle *vehicle);

/* One period: measured = pose now, applied = wheel angular speeds [rad/s] held during the
 * period that just ended (.scale ignored), dt = its length [s]. The first call stores the pose.
 * Writes the estimate to *out; on any error (ASMC_ERR_NONFINITE for NaN/Inf inputs or an
 * overflowed result, ASMC_ERR_ARGUMENT for NULL, dt <= 0 or an uninitialised state) the state
 * is unchanged and *out is the last good estimate (zero slip before any). */
int asmc_estimator_update(asmc_estimator *est, const asmc_pose *measured,
                          const asmc_wheel_command *applied, asmc_real dt, asmc_slip_estimate *out);

#ifdef __cplusplus
}
#endif

#endif /* ASMC_ESTIMATOR_H */
