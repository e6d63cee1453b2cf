#ifndef ANTISLIP_SMC_H
#define ANTISLIP_SMC_H
/* Antislip soft-switching sliding-mode trajectory tracker: public C API.
 *
 * C99, freestanding-friendly (<math.h> only), no dynamic memory, no mutable globals,
 * reentrant: every call works on the caller's stack. asmc_real is double, or float when
 * compiled with -DASMC_SINGLE. Do not compile with -ffast-math: the NaN/Inf checks rely
 * on IEEE semantics.
 */

#ifdef __cplusplus
extern "C" {
#endif

/* ASMC_LITERAL(x): the number x as an asmc_real constant, for integer and floating literals
 * alike (ASMC_LITERAL(1), ASMC_LITERAL(0.3)) and in static initialisers. The cast is folded
 * at compile time: under -DASMC_SINGLE no double arithmetic is left in the object code. */
#ifdef ASMC_SINGLE
typedef float asmc_real;
#else
typedef double asmc_real;
#endif
#define ASMC_LITERAL(x) ((asmc_real)(x))

/* Below this 1 + c*X_e the law is called singular: omega divides by it (Eq. 25 solved
 * exactly), and from 1 + c*X_e < 0 the loop would have to cross 1 + c*X_e = 0. Double: 1e-6, the threshold of the Python simulation (verify.sim.simulate). Float:
 * 1 + c*X_e carries ~1e-7 absolute rounding, so below 1e-3 omega would have fewer than four
 * correct digits. The same threshold guards |1 - i| in asmc_wheel_speeds (Eq. 8 divides by
 * it). Override with -DASMC_SINGULAR_EPS=... */
#ifndef ASMC_SINGULAR_EPS
#ifdef ASMC_SINGLE
#define ASMC_SINGULAR_EPS 1e-3f
#else
#define ASMC_SINGULAR_EPS 1e-6
#endif
#endif

/* Gains of Eqs. 15-19. Surfaces s_1 = X_e [m], s_2 = theta_e + c*Y_e [rad], so c is in 1/m.
 * Reaching law s' = -xi*|s|^alpha*tanh(s) - k*s*|s|^beta per surface: alpha, beta are
 * dimensionless exponents, xi1, k1 act on s_1 and xi2, k2 on s_2 (1/s when alpha = 1, beta = 0). */
typedef struct { asmc_real xi1, xi2, k1, k2, alpha, beta, c; } asmc_gains;
typedef struct { asmc_real x, y, theta; } asmc_pose;                 /* global frame: m, m, rad */
/* Reference pose (m, m, rad) and its feed-forward speeds v [m/s], omega [rad/s]. */
typedef struct { asmc_real x, y, theta, v, omega; } asmc_reference;
typedef struct { asmc_real v, omega; } asmc_command;                 /* body speeds: m/s, rad/s */

/* Vehicle for asmc_wheel_speeds: wheel radius R_c [m], track width b_w [m], and the
 * wheel surface-speed limit R_c*|omega_wheel| [m/s] (INFINITY for none). */
typedef struct { asmc_real wheel_radius, track_width, wheel_speed_limit; } asmc_vehicle;
/* Wheel angular speeds [rad/s]; scale is the common factor saturation applied (1: none). */
typedef struct { asmc_real left, right, scale; } asmc_wheel_command;

#define ASMC_OK 0
#define ASMC_ERR_NONFINITE (-1)   /* an input or the result is NaN/Inf */
#define ASMC_ERR_GAINS     (-2)   /* xi, k < 0, c <= 0, alpha <= 0 or beta < 0 */
#define ASMC_ERR_SINGULAR  (-3)   /* 1 + c*X_e (or |1 - i|) below ASMC_SINGULAR_EPS */
#define ASMC_ERR_ARGUMENT  (-4)   /* a NULL pointer, or vehicle parameters not > 0 */
#define ASMC_ERR_GRAVITY   (-5)   /* a gravity vector whose length is far from 1 (asmc_slip_model_evaluate, asmc_estimator_update_imu) */
/* Not an error: asmc_control_recover's command is valid and must be applied, but it comes
 * (partly) from the recovery tracker, not from the sliding-mode law alone. */
#define ASMC_RECOVERING    1
/* Not an error: asmc_ramp limited the change of the wheel command; apply the limited command. */
#define ASMC_RAMPED        2
/* Not an error: asmc_turn_limit limited the turn correction; apply the limited command. */
#define ASMC_TURN_LIMITED  3

/* This period's slip, for asmc_control (sigma) and asmc_wheel_speeds (i_left, i_right, and the
 * track vehicle.track_width * track_scale, track_scale = chi, the effective-track scale); x_eff [m]
 * is the yaw share of the lateral velocity (derivations/slope_model.py). */
#ifndef ASMC_SLIP_ESTIMATE_DEFINED
#define ASMC_SLIP_ESTIMATE_DEFINED
typedef struct { asmc_real sigma, i_left, i_right, track_scale, x_eff; } asmc_slip_estimate;
#endif

/* Recovery near and outside the law's domain (derivations/recovery.py): Kanayama gains
 * kx [1/s], ky [1/m^2], ktheta [1/m]; the sliding-mode law alone where 1 + c*X_e >= band_high,
 * the position error <= radius_low [m] and |theta_e| <= heading_low [rad]; Kanayama's
 * tracker alone where 1 + c*X_e <= band_low, the error >= radius_high or |theta_e| >=
 * heading_high; a C^1 blend between. mode ASMC_RECOVERY_STOP keeps the hard stop of
 * asmc_control. ASMC_DEFAULT_RECOVERY (antislip_smc_gains.h) holds the defaults. */
#define ASMC_RECOVERY_STOP  0
#define ASMC_RECOVERY_BLEND 1
typedef struct {
    int mode;
    asmc_real kx, ky, ktheta;
    asmc_real band_low, band_high, radius_low, radius_high, heading_low, heading_high;
} asmc_recovery;

/* Body speed command of the `exact` law with the tanh (soft-switching) reaching law.
 * sigma: lateral slip ratio the controller assumes, paper's sign convention (0: no slip).
 * theta_e = theta_d - theta_p is wrapped to (-pi, pi]. On any error *cmd = {0, 0} (stop)
 * and the code is returned. */
int asmc_control(const asmc_gains *gains, const asmc_pose *pose,
                 const asmc_reference *ref, asmc_real sigma, asmc_command *cmd);

/* asmc_control with a recovery choice. ASMC_RECOVERY_STOP: exactly asmc_control.
 * ASMC_RECOVERY_BLEND: never ASMC_ERR_SINGULAR; returns ASMC_OK where the sliding-mode law
 * alone gave the command, ASMC_RECOVERING where the blend weight was below 1 (approaching or
 * beyond the singular set, far from the reference or heading away from it). The command is a
 * continuous function of pose and reference, so it has no burst near 1 + c*X_e = 0.
 * ASMC_ERR_GAINS also for invalid recovery parameters (gains <= 0, a band with low >= high). */
int asmc_control_recover(const asmc_gains *gains, const asmc_recovery *recovery, const asmc_pose *pose,
                         const asmc_reference *ref, asmc_real sigma, asmc_command *cmd);

/* Wheel angular speeds producing *cmd under estimated longitudinal slip i_left, i_right
 * (Eq. 8 solved); if either wheel's surface speed exceeds the limit, both are scaled by
 * the same factor (keeps the curvature). On any error *out = {0, 0, 0}. */
int asmc_wheel_speeds(const asmc_vehicle *vehicle, const asmc_command *cmd,
                      asmc_real i_left, asmc_real i_right, asmc_wheel_command *out);

/* Traction-aware start-up: limits how fast the wheel command may change, so a standing start
 * on a slope does not spin the wheels. *previous is the command applied over the period that
 * just ended (zero at rest), accel_limit the largest change of wheel surface speed [m/s^2]
 * (INFINITY: no limit; at or below the traction limit g sqrt(mu^2 cos^2 phi - sin^2 phi) on a
 * side slope phi), dt the period [s]. Where the larger of R |left - previous->left| and
 * R |right - previous->right| exceeds accel_limit * dt, both changes are scaled by one common
 * factor (the direction of the change, so a steady turn ratio, is kept):
 * cmd = previous + (accel_limit dt / change) (cmd - previous), and ASMC_RAMPED is returned;
 * otherwise *cmd is left as it is and ASMC_OK. cmd->scale (the saturation factor of
 * asmc_wheel_speeds) is not changed. Call it after asmc_wheel_speeds, on the saturated command.
 * The Python twin is verify.sim.plant.ramp (the SIL check compares them). Errors, with
 * *cmd = {0, 0, 0}: ASMC_ERR_NONFINITE for NaN/Inf in a command, the radius or dt, or a NaN
 * accel_limit; ASMC_ERR_ARGUMENT for a NULL pointer or accel_limit, wheel_radius or dt not > 0. */
int asmc_ramp(asmc_wheel_command *cmd, const asmc_wheel_command *previous, asmc_real accel_limit,
              asmc_real wheel_radius, asmc_real dt);

/* The same limit with the turn first (derivations.command_limits.ramp_turn_first): where asmc_ramp would
 * limit the change, the change of the wheels' difference (the turn) gets the accel_limit dt budget first
 * and the common speed what is left, so a law asking much more speed and a little more turn still turns.
 * Elsewhere *cmd is left as it is. Same checks, codes and errors as asmc_ramp. The field loop's start-up
 * aids ramp this way (asmc_aid_rule_update's accel_limit). */
int asmc_ramp_turn_first(asmc_wheel_command *cmd, const asmc_wheel_command *previous, asmc_real accel_limit,
                         asmc_real wheel_radius, asmc_real dt);

/* Traction-aware turning: limits the law's turn correction, |cmd->omega - omega_ref| <=
 * rate + per_speed |v_applied|, so the robot does not answer a small lateral error with a turn
 * on the spot (a skid-steer turns by sliding its tyres sideways, and a sliding tyre no longer
 * holds the robot against a side slope). omega_ref is the reference's turn rate (ref->omega),
 * v_applied the forward speed of the wheel command applied over the period that just ended
 * (R (left + right) / 2, zero at rest), rate [rad/s] the correction allowed at rest (INFINITY:
 * no limit), per_speed [rad/m] the extra per m/s: the yaw-induced slip angle of a tyre is about
 * atan(per_speed L / 2) on wheelbase L. Where the bound is exceeded cmd->omega is set to it and
 * ASMC_TURN_LIMITED is returned; otherwise *cmd is left as it is and ASMC_OK. cmd->v is not
 * changed. Call it after asmc_control_recover (or asmc_control), before asmc_wheel_speeds.
 * The Python twin is verify.sim.plant.turn_limit (the SIL check compares them). Errors, with
 * *cmd = {0, 0}: ASMC_ERR_NONFINITE for NaN/Inf in the command, omega_ref or v_applied, or a
 * NaN rate or per_speed; ASMC_ERR_ARGUMENT for a NULL pointer, rate or per_speed below 0, or
 * an infinite per_speed. */
int asmc_turn_limit(asmc_command *cmd, asmc_real omega_ref, asmc_real v_applied, asmc_real rate,
                    asmc_real per_speed);

#ifdef __cplusplus
}
#endif

#include "asmc_slip_model.h"  /* the fixed slip model: asmc_slip_model_evaluate */

#endif /* ANTISLIP_SMC_H */
