/*
 * antislip_smc_gains.h: the tuned gains as an asmc_gains initializer.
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
#ifndef ANTISLIP_SMC_GAINS_H
#define ANTISLIP_SMC_GAINS_H
#include "antislip_smc.h"

/* Tuned for 50, 100 Hz; vehicle wheel radius 0.3 m, track width 1 m, wheel surface-speed
 * limit 2.5 m/s; 12 scenario(s): circle_longitudinal, circle_noslip, circle_sigma5deg,
 * circle_sigma5deg_est70, circle_sigma5deg_noisy, circle_sigma5deg_noisy_online,
 * circle_sigma5deg_online, circle_sigma_sine, figure8_50hz_sigma8deg_est80,
 * figure8_sigma_sine, figure8_sigma_sine_online, figure8_sigma_step. Gains tuned for one
 * rate and vehicle are not valid for another: re-tune when either changes. */
#define ASMC_TUNED_RATES_HZ {ASMC_LITERAL(50.0), ASMC_LITERAL(100.0)}  /* every controller rate of the tuning set */
/* The control rate: the fastest of the tuning set; -DASMC_TUNED_RATE_HZ=50 for the other. */
#ifndef ASMC_TUNED_RATE_HZ
#define ASMC_TUNED_RATE_HZ ASMC_LITERAL(100.0)  /* call asmc_control at this rate */
#endif
#define ASMC_TUNED_VEHICLE {.wheel_radius = ASMC_LITERAL(0.3), .track_width = ASMC_LITERAL(1.0), .wheel_speed_limit = ASMC_LITERAL(2.5)}
#define ASMC_TUNED_SCENARIOS "circle_longitudinal, circle_noslip, circle_sigma5deg, circle_sigma5deg_est70, circle_sigma5deg_noisy, circle_sigma5deg_noisy_online, circle_sigma5deg_online, circle_sigma_sine, figure8_50hz_sigma8deg_est80, figure8_sigma_sine, figure8_sigma_sine_online, figure8_sigma_step"
#define ASMC_TUNED_GAINS_SHA256 "45d0ad75005f8290cbc7a677d8f5056b038430314be4a520013e086d55178833"
/* static const asmc_gains g = ASMC_TUNED_GAINS; */
#define ASMC_TUNED_GAINS { \
    .xi1 = ASMC_LITERAL(728.2751), \
    .xi2 = ASMC_LITERAL(0.00099999996), \
    .k1 = ASMC_LITERAL(14.36747), \
    .k2 = ASMC_LITERAL(5.3484292), \
    .alpha = ASMC_LITERAL(1.001), \
    .beta = ASMC_LITERAL(0.00099999), \
    .c = ASMC_LITERAL(5.43319)}

/* Recovery defaults (derivations.recovery.DEFAULT_BANDS,
 * derivations.kanayama.DEFAULT_KANAYAMA_GAINS); headings in rad.
 * static const asmc_recovery r = ASMC_DEFAULT_RECOVERY; */
#define ASMC_DEFAULT_RECOVERY { \
    .mode = ASMC_RECOVERY_BLEND, \
    .kx = ASMC_LITERAL(10.0), \
    .ky = ASMC_LITERAL(64.0), \
    .ktheta = ASMC_LITERAL(16.0), \
    .band_low = ASMC_LITERAL(0.1), \
    .band_high = ASMC_LITERAL(0.9), \
    .radius_low = ASMC_LITERAL(0.25), \
    .radius_high = ASMC_LITERAL(0.5), \
    .heading_low = ASMC_LITERAL(1.0471975511965976), \
    .heading_high = ASMC_LITERAL(1.5707963267948966)}

/* Online estimator parameters (tuning/gains.json "estimator"; how they were chosen: tuning_record.json), asmc_estimator.h
 * order: lambda_sigma, lambda_p, v_min, gate_position, gate_heading, cov_max, sigma_max, i_min, i_max, sigma0, i_left0, i_right0, P0_sigma, P0_p.
 * static const asmc_estimator_params p = ASMC_TUNED_ESTIMATOR_PARAMS; */
#define ASMC_TUNED_ESTIMATOR_PARAMS {ASMC_LITERAL(0.95514331), ASMC_LITERAL(0.99916348), ASMC_LITERAL(0.05), ASMC_LITERAL(0.05), ASMC_LITERAL(0.2), ASMC_LITERAL(100.0), ASMC_LITERAL(0.57735027), ASMC_LITERAL(-0.5), ASMC_LITERAL(0.899), ASMC_LITERAL(0.0), ASMC_LITERAL(0.0), ASMC_LITERAL(0.0), ASMC_LITERAL(0.1), ASMC_LITERAL(0.1)}

/* IMU estimator parameters (asmc_estimator.h): prior means, prior std (sigma_0, a_s, a_g, a_c,
 * a_x, a_w, a_cc, k_0, k_y, k_w, k_yw, i_0, i_x), then tau_body, window, tau_revert, nis_gate,
 * spin_gate, unfit_windows, unfit_memory, refit_windows, tau_fallback, tau_return, v_min,
 * start_hold, pos_std, head_std, lat_floor, fwd_floor, head_floor, bound_std, sigma_max,
 * chi_min, chi_max, i_max, v_floor, creep_v0, instrumental, gravity_tolerance.
 * static const asmc_slope_estimator_params q = ASMC_TUNED_SLOPE_ESTIMATOR_PARAMS; */
/* derivations.slope_estimator_numeric.DEFAULT_PARAMS: the project physics robot's calibrated prior */
#define ASMC_TUNED_SLOPE_ESTIMATOR_PARAMS { \
    {ASMC_LITERAL(0.0), ASMC_LITERAL(0.0), ASMC_LITERAL(0.14515588838000826), \
     ASMC_LITERAL(-0.08696006672826084), ASMC_LITERAL(-0.8969944606328534), \
     ASMC_LITERAL(2.484328813521176), ASMC_LITERAL(-0.1422074908343447), \
     ASMC_LITERAL(0.557726572119863), ASMC_LITERAL(-0.4397644697173555), \
     ASMC_LITERAL(-0.11026813998705165), ASMC_LITERAL(-0.3113986338292982), ASMC_LITERAL(-0.0011), \
     ASMC_LITERAL(-0.15)}, \
    {ASMC_LITERAL(0.0), ASMC_LITERAL(0.0), ASMC_LITERAL(0.05), ASMC_LITERAL(0.05), \
     ASMC_LITERAL(0.3), ASMC_LITERAL(1.0), ASMC_LITERAL(0.1), ASMC_LITERAL(0.1), ASMC_LITERAL(0.2), \
     ASMC_LITERAL(0.1), ASMC_LITERAL(0.3), ASMC_LITERAL(0.02), ASMC_LITERAL(0.1)}, \
    ASMC_LITERAL(0.04), ASMC_LITERAL(20.0), ASMC_LITERAL(2000.0), ASMC_LITERAL(16.0), \
    ASMC_LITERAL(0.1), ASMC_LITERAL(3.0), ASMC_LITERAL(5.0), ASMC_LITERAL(10.0), ASMC_LITERAL(0.5), \
    ASMC_LITERAL(2.0), ASMC_LITERAL(0.2), ASMC_LITERAL(1.0), ASMC_LITERAL(0.0), ASMC_LITERAL(0.0), \
    ASMC_LITERAL(0.001), ASMC_LITERAL(0.002), ASMC_LITERAL(0.0005), ASMC_LITERAL(6.0), \
    ASMC_LITERAL(0.5773502691896257), ASMC_LITERAL(0.5), ASMC_LITERAL(5.0), ASMC_LITERAL(0.5), \
    ASMC_LITERAL(0.2), ASMC_LITERAL(0.05), ASMC_LITERAL(2.0), ASMC_LITERAL(0.1)}
/* derivations.slope_estimator_numeric.NAIVE_PARAMS: no slip, a track of 1.5 b, for a robot without a log */
#define ASMC_NAIVE_SLOPE_ESTIMATOR_PARAMS { \
    {ASMC_LITERAL(0.0), ASMC_LITERAL(0.0), ASMC_LITERAL(0.0), ASMC_LITERAL(0.0), ASMC_LITERAL(0.0), \
     ASMC_LITERAL(0.0), ASMC_LITERAL(0.0), ASMC_LITERAL(0.6666666666666666), ASMC_LITERAL(0.0), \
     ASMC_LITERAL(0.0), ASMC_LITERAL(0.0), ASMC_LITERAL(0.0), ASMC_LITERAL(0.0)}, \
    {ASMC_LITERAL(0.0), ASMC_LITERAL(0.05), ASMC_LITERAL(0.05), ASMC_LITERAL(0.05), \
     ASMC_LITERAL(0.3), ASMC_LITERAL(1.0), ASMC_LITERAL(0.1), ASMC_LITERAL(0.1), ASMC_LITERAL(0.2), \
     ASMC_LITERAL(0.1), ASMC_LITERAL(0.3), ASMC_LITERAL(0.02), ASMC_LITERAL(0.1)}, \
    ASMC_LITERAL(0.04), ASMC_LITERAL(20.0), ASMC_LITERAL(2000.0), ASMC_LITERAL(16.0), \
    ASMC_LITERAL(0.1), ASMC_LITERAL(3.0), ASMC_LITERAL(5.0), ASMC_LITERAL(10.0), ASMC_LITERAL(0.5), \
    ASMC_LITERAL(2.0), ASMC_LITERAL(0.2), ASMC_LITERAL(1.0), ASMC_LITERAL(0.0), ASMC_LITERAL(0.0), \
    ASMC_LITERAL(0.001), ASMC_LITERAL(0.002), ASMC_LITERAL(0.0005), ASMC_LITERAL(6.0), \
    ASMC_LITERAL(0.5773502691896257), ASMC_LITERAL(0.5), ASMC_LITERAL(5.0), ASMC_LITERAL(0.5), \
    ASMC_LITERAL(0.2), ASMC_LITERAL(0.05), ASMC_LITERAL(2.0), ASMC_LITERAL(0.1)}

/* Start-up aid rule defaults (derivations.field_loop.DEFAULT_AIDS), asmc_estimator.h.
 * static const asmc_aid_params a = ASMC_DEFAULT_AID_RULE; */
#define ASMC_DEFAULT_AID_RULE { \
    .turn_rate = ASMC_LITERAL(0.0), .turn_per_speed = ASMC_LITERAL(0.05), .accel = ASMC_LITERAL(0.5), \
    .ref_margin = ASMC_LITERAL(2.0), .v_rest = ASMC_LITERAL(0.05), .e_track = ASMC_LITERAL(0.05), \
    .t_hold = ASMC_LITERAL(2.0)}

/* Pose filter gains (asmc_estimator.h), TUNED: derivations.pose_filter.NO_FILTER: the measured pose;
 * DEFAULT: gains 1, no filtering.
 * static const asmc_pose_filter_params f = ASMC_TUNED_POSE_FILTER; */
#define ASMC_TUNED_POSE_FILTER { .position_gain = ASMC_LITERAL(1.0), .heading_gain = ASMC_LITERAL(1.0) }
#define ASMC_DEFAULT_POSE_FILTER { .position_gain = ASMC_LITERAL(1.0), .heading_gain = ASMC_LITERAL(1.0) }

/* The fixed slip model (asmc_slip_model.h) from
 * derivations.slope_model_coefficients.PAPER_MODEL: sigma_0 alone, chi = 1, i = 0, Eqs. 8-11;
 * coefficients in derivations.slope_model.COEFFICIENT_NAMES order (ASMC_SLIP_<NAME> indices).
 * static const asmc_slip_model m = ASMC_TUNED_SLIP_MODEL; */
#define ASMC_TUNED_SLIP_MODEL {{ \
    ASMC_LITERAL(0.0) /* sigma_0 */, \
    ASMC_LITERAL(0.0) /* a_s */, \
    ASMC_LITERAL(0.0) /* a_g */, \
    ASMC_LITERAL(0.0) /* a_c */, \
    ASMC_LITERAL(0.0) /* a_x */, \
    ASMC_LITERAL(0.0) /* a_w */, \
    ASMC_LITERAL(0.0) /* a_cc */, \
    ASMC_LITERAL(1.0) /* k_0 */, \
    ASMC_LITERAL(0.0) /* k_y */, \
    ASMC_LITERAL(0.0) /* k_w */, \
    ASMC_LITERAL(0.0) /* k_yw */, \
    ASMC_LITERAL(0.0) /* i_0 */, \
    ASMC_LITERAL(0.0) /* i_x */}}

#endif /* ANTISLIP_SMC_GAINS_H */
