/*
 * antislip_smc.c: C API wrapper (hand-written template codegen/api/antislip_smc.c).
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
/* Hand-written wrapper around the generated functions (asmc_casadi.c): input checks, the C
 * structs and the error codes. No arithmetic of the law, the wheel-speed saturation, the command
 * ramp or the turn limit lives here (derivations/command_limits.py). */
#include <stddef.h>

#include "antislip_smc.h"
#include "asmc_casadi.h"
#include "asmc_internal.h"

/* C forbids zero-length arrays; CasADi's work sizes may be 0. */
#define ASMC_ATLEAST1(n) ((n) > 0 ? (n) : 1)

static int all_finite(const asmc_real *x, int n)
{
    int i;
    for (i = 0; i < n; ++i) {
        if (!isfinite(x[i])) {
            return 0;
        }
    }
    return 1;
}

/* One call of a generated command limit (asmc_limit_*): flat inputs in, flat outputs out. */
#define ASMC_CALL_LIMIT(fn, in, out)                                        \
    do {                                                                    \
        const asmc_real *arg_[ASMC_ATLEAST1(fn##_SZ_ARG)];                  \
        asmc_real *res_[ASMC_ATLEAST1(fn##_SZ_RES)];                        \
        int iw_[ASMC_ATLEAST1(fn##_SZ_IW)];                                 \
        asmc_real w_[ASMC_ATLEAST1(fn##_SZ_W)];                             \
        arg_[0] = (in);                                                     \
        res_[0] = (out);                                                    \
        (void)fn(arg_, res_, iw_, w_, 0);                                   \
    } while (0)

static int fail(asmc_command *cmd, int code)
{
    cmd->v = ASMC_R(0.0);
    cmd->omega = ASMC_R(0.0);
    return code;
}

int asmc_control(const asmc_gains *gains, const asmc_pose *pose,
                 const asmc_reference *ref, asmc_real sigma, asmc_command *cmd)
{
    asmc_real p[3], r[5], s[1], g[7], v[1], omega[1], den[1];
    const asmc_real *arg[ASMC_ATLEAST1(asmc_law_SZ_ARG)];
    asmc_real *res[ASMC_ATLEAST1(asmc_law_SZ_RES)];
    int iw[ASMC_ATLEAST1(asmc_law_SZ_IW)];
    asmc_real w[ASMC_ATLEAST1(asmc_law_SZ_W)];

    if (cmd == NULL) {
        return ASMC_ERR_ARGUMENT;
    }
    if (gains == NULL || pose == NULL || ref == NULL) {
        return fail(cmd, ASMC_ERR_ARGUMENT);
    }
    /* Argument order of derivations.to_casadi.control_casadi. */
    p[0] = pose->x; p[1] = pose->y; p[2] = pose->theta;
    r[0] = ref->x; r[1] = ref->y; r[2] = ref->theta; r[3] = ref->v; r[4] = ref->omega;
    s[0] = sigma;
    g[0] = gains->xi1; g[1] = gains->xi2; g[2] = gains->k1; g[3] = gains->k2;
    g[4] = gains->alpha; g[5] = gains->beta; g[6] = gains->c;
    if (!all_finite(p, 3) || !all_finite(r, 5) || !all_finite(s, 1) || !all_finite(g, 7)) {
        return fail(cmd, ASMC_ERR_NONFINITE);
    }
    /* Looser than the paper's constraints (alpha > 1, 0 < beta < 1): what the law is
     * defined for, so tuned or experimental gains outside the proof still run. */
    if (g[0] < 0 || g[1] < 0 || g[2] < 0 || g[3] < 0 || !(g[6] > 0) || !(g[4] > 0) || g[5] < 0) {
        return fail(cmd, ASMC_ERR_GAINS);
    }
    arg[0] = p; arg[1] = r; arg[2] = s; arg[3] = g;
    res[0] = v; res[1] = omega; res[2] = den;
    (void)asmc_law(arg, res, iw, w, 0);
    if (!isfinite(den[0])) {
        return fail(cmd, ASMC_ERR_NONFINITE);
    }
    /* Signed: beyond the singular set the loop would have to cross it (derivation report). */
    if (!(den[0] >= ASMC_SINGULAR_EPS)) {
        return fail(cmd, ASMC_ERR_SINGULAR);
    }
    if (!isfinite(v[0]) || !isfinite(omega[0])) {
        return fail(cmd, ASMC_ERR_NONFINITE);
    }
    cmd->v = v[0];
    cmd->omega = omega[0];
    return ASMC_OK;
}

static int recovery_valid(const asmc_recovery *q)
{
    return q->kx > 0 && q->ky > 0 && q->ktheta > 0 && q->band_low > 0 && q->band_low < q->band_high
        && q->radius_low > 0 && q->radius_low < q->radius_high && q->heading_low > 0
        && q->heading_low < q->heading_high;
}

int asmc_control_recover(const asmc_gains *gains, const asmc_recovery *recovery, const asmc_pose *pose,
                         const asmc_reference *ref, asmc_real sigma, asmc_command *cmd)
{
    asmc_real p[3], r[5], s[1], g[7], q[9], v[1], omega[1], den[1], blend[1];
    const asmc_real *arg[ASMC_ATLEAST1(asmc_recover_SZ_ARG)];
    asmc_real *res[ASMC_ATLEAST1(asmc_recover_SZ_RES)];
    int iw[ASMC_ATLEAST1(asmc_recover_SZ_IW)];
    asmc_real w[ASMC_ATLEAST1(asmc_recover_SZ_W)];

    if (cmd == NULL) {
        return ASMC_ERR_ARGUMENT;
    }
    if (recovery == NULL) {
        return fail(cmd, ASMC_ERR_ARGUMENT);
    }
    if (recovery->mode == ASMC_RECOVERY_STOP) {
        return asmc_control(gains, pose, ref, sigma, cmd);
    }
    if (recovery->mode != ASMC_RECOVERY_BLEND || gains == NULL || pose == NULL || ref == NULL) {
        return fail(cmd, ASMC_ERR_ARGUMENT);
    }
    /* Argument order of derivations.to_casadi.recovery_casadi. */
    p[0] = pose->x; p[1] = pose->y; p[2] = pose->theta;
    r[0] = ref->x; r[1] = ref->y; r[2] = ref->theta; r[3] = ref->v; r[4] = ref->omega;
    s[0] = sigma;
    g[0] = gains->xi1; g[1] = gains->xi2; g[2] = gains->k1; g[3] = gains->k2;
    g[4] = gains->alpha; g[5] = gains->beta; g[6] = gains->c;
    q[0] = recovery->kx; q[1] = recovery->ky; q[2] = recovery->ktheta;
    q[3] = recovery->band_low; q[4] = recovery->band_high; q[5] = recovery->radius_low;
    q[6] = recovery->radius_high; q[7] = recovery->heading_low; q[8] = recovery->heading_high;
    if (!all_finite(p, 3) || !all_finite(r, 5) || !all_finite(s, 1) || !all_finite(g, 7) || !all_finite(q, 9)) {
        return fail(cmd, ASMC_ERR_NONFINITE);
    }
    if (g[0] < 0 || g[1] < 0 || g[2] < 0 || g[3] < 0 || !(g[6] > 0) || !(g[4] > 0) || g[5] < 0
        || !recovery_valid(recovery)) {
        return fail(cmd, ASMC_ERR_GAINS);
    }
    arg[0] = p; arg[1] = r; arg[2] = s; arg[3] = g; arg[4] = q;
    res[0] = v; res[1] = omega; res[2] = den; res[3] = blend;
    (void)asmc_recover(arg, res, iw, w, 0);
    if (!isfinite(v[0]) || !isfinite(omega[0]) || !isfinite(blend[0])) {
        return fail(cmd, ASMC_ERR_NONFINITE);
    }
    cmd->v = v[0];
    cmd->omega = omega[0];
    return blend[0] < ASMC_R(1.0) ? ASMC_RECOVERING : ASMC_OK;
}

static int wheel_fail(asmc_wheel_command *out, int code)
{
    out->left = ASMC_R(0.0);
    out->right = ASMC_R(0.0);
    out->scale = ASMC_R(0.0);
    return code;
}

int asmc_wheel_speeds(const asmc_vehicle *vehicle, const asmc_command *cmd,
                      asmc_real i_left, asmc_real i_right, asmc_wheel_command *out)
{
    asmc_real in[6], wheels[2], limit_in[4], limited[4];
    const asmc_real *arg[ASMC_ATLEAST1(asmc_wheels_SZ_ARG)];
    asmc_real *res[ASMC_ATLEAST1(asmc_wheels_SZ_RES)];
    int iw[ASMC_ATLEAST1(asmc_wheels_SZ_IW)];
    asmc_real w[ASMC_ATLEAST1(asmc_wheels_SZ_W)];

    if (out == NULL) {
        return ASMC_ERR_ARGUMENT;
    }
    if (vehicle == NULL || cmd == NULL) {
        return wheel_fail(out, ASMC_ERR_ARGUMENT);
    }
    /* Argument order of codegen.generate.wheel_casadi: v, omega, i_L, i_R, R_c, b_w. */
    in[0] = cmd->v; in[1] = cmd->omega; in[2] = i_left; in[3] = i_right;
    in[4] = vehicle->wheel_radius; in[5] = vehicle->track_width;
    if (!all_finite(in, 6) || isnan(vehicle->wheel_speed_limit)) {
        return wheel_fail(out, ASMC_ERR_NONFINITE);
    }
    if (!(in[4] > 0) || !(in[5] > 0) || !(vehicle->wheel_speed_limit > 0)) {
        return wheel_fail(out, ASMC_ERR_ARGUMENT);
    }
    if (ASMC_FABS(ASMC_R(1.0) - i_left) < ASMC_SINGULAR_EPS
        || ASMC_FABS(ASMC_R(1.0) - i_right) < ASMC_SINGULAR_EPS) {
        return wheel_fail(out, ASMC_ERR_SINGULAR);
    }
    arg[0] = in;
    res[0] = wheels;
    (void)asmc_wheels(arg, res, iw, w, 0);
    if (!isfinite(wheels[0]) || !isfinite(wheels[1])) {
        return wheel_fail(out, ASMC_ERR_NONFINITE);
    }
    /* Saturation: one common factor for both wheels keeps the commanded curvature. */
    limit_in[0] = wheels[0]; limit_in[1] = wheels[1]; limit_in[2] = in[4]; limit_in[3] = vehicle->wheel_speed_limit;
    ASMC_CALL_LIMIT(asmc_limit_saturation, limit_in, limited);
    out->left = limited[0];
    out->right = limited[1];
    out->scale = limited[2];
    return ASMC_OK;
}

/* The checks and calls both ramps share; turn_first picks derivations.command_limits.ramp_turn_first. */
static int ramp_with(asmc_wheel_command *cmd, const asmc_wheel_command *previous, asmc_real accel_limit,
                     asmc_real wheel_radius, asmc_real dt, int turn_first)
{
    asmc_real in[7], out[3];

    if (cmd == NULL) {
        return ASMC_ERR_ARGUMENT;
    }
    if (previous == NULL) {
        return wheel_fail(cmd, ASMC_ERR_ARGUMENT);
    }
    in[0] = cmd->left; in[1] = cmd->right; in[2] = previous->left; in[3] = previous->right;
    in[4] = wheel_radius; in[5] = dt;  /* the finite ones; accel_limit may be INFINITY */
    if (!all_finite(in, 6) || isnan(accel_limit)) {
        return wheel_fail(cmd, ASMC_ERR_NONFINITE);
    }
    if (!(accel_limit > 0) || !(wheel_radius > 0) || !(dt > 0)) {
        return wheel_fail(cmd, ASMC_ERR_ARGUMENT);
    }
    /* derivations.command_limits.ramp(_turn_first); argument order: left, right, previous left, right, R,
     * accel, dt. */
    in[0] = cmd->left; in[1] = cmd->right; in[2] = previous->left; in[3] = previous->right;
    in[4] = wheel_radius; in[5] = accel_limit; in[6] = dt;
    if (turn_first) {
        ASMC_CALL_LIMIT(asmc_limit_ramp_turn_first, in, out);
    } else {
        ASMC_CALL_LIMIT(asmc_limit_ramp, in, out);
    }
    if (out[2] == 0) {
        return ASMC_OK;
    }
    cmd->left = out[0];
    cmd->right = out[1];
    return ASMC_RAMPED;
}

int asmc_ramp(asmc_wheel_command *cmd, const asmc_wheel_command *previous, asmc_real accel_limit,
              asmc_real wheel_radius, asmc_real dt)
{
    return ramp_with(cmd, previous, accel_limit, wheel_radius, dt, 0);
}

int asmc_ramp_turn_first(asmc_wheel_command *cmd, const asmc_wheel_command *previous, asmc_real accel_limit,
                         asmc_real wheel_radius, asmc_real dt)
{
    return ramp_with(cmd, previous, accel_limit, wheel_radius, dt, 1);
}

int asmc_turn_limit(asmc_command *cmd, asmc_real omega_ref, asmc_real v_applied, asmc_real rate,
                    asmc_real per_speed)
{
    asmc_real in[6], out[2];

    if (cmd == NULL) {
        return ASMC_ERR_ARGUMENT;
    }
    in[0] = cmd->v; in[1] = cmd->omega; in[2] = omega_ref; in[3] = v_applied;
    if (!all_finite(in, 4) || isnan(rate) || isnan(per_speed)) {
        return fail(cmd, ASMC_ERR_NONFINITE);
    }
    if (!(rate >= 0) || !(per_speed >= 0) || isinf(per_speed)) {
        return fail(cmd, ASMC_ERR_ARGUMENT);
    }
    /* derivations.command_limits.turn_limit; argument order: omega, omega_ref, v_applied, rate, per_speed. */
    in[4] = rate;
    in[5] = per_speed;
    ASMC_CALL_LIMIT(asmc_limit_turn_limit, in + 1, out);
    if (out[1] == 0) {
        return ASMC_OK;
    }
    cmd->omega = out[0];
    return ASMC_TURN_LIMITED;
}
