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

/* Body speed command of the `exact` law with the tanh (soft-switching) reaching law.
 * sigma: lateral slip ratio the controller assumes, paper's sign convention (0: no slip).
 * theta_e = theta_d - theta_p is wrapped to (-pi, pi]. On any error *cmd = {0, 0} (stop)
 * and the code is returned. */
int asmc_control(const asmc_gains *gains, const asmc_pose *pose,
                 const asmc_reference *ref, asmc_real sigma, asmc_command *cmd);

/* Wheel angular speeds producing *cmd under estimated longitudinal slip i_left, i_right
 * (Eq. 8 solved); if either wheel's surface speed exceeds the limit, both are scaled by
 * the same factor (keeps the curvature). On any error *out = {0, 0, 0}. */
int asmc_wheel_speeds(const asmc_vehicle *vehicle, const asmc_command *cmd,
                      asmc_real i_left, asmc_real i_right, asmc_wheel_command *out);

#ifdef __cplusplus
}
#endif

#endif /* ANTISLIP_SMC_H */
