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
