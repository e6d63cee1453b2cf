/* Error-code checks in C (run plain and under -fsanitize=address,undefined): every input
 * field NaN/Inf, each invalid gain, the singular set, NULL pointers, the wheel helper, the ramp and the
 * turn limit.
 * Each failing case prints one line; the exit status is the number of failures. */
#include <float.h>
#include <math.h>
#include <stdio.h>

#include "antislip_smc.h"
#include "antislip_smc_gains.h"
#include "asmc_law_row.h"  /* the row layout, written from derivations.numeric.LAW_ARGS */

static int failures = 0;

static void expect(int ok, const char *what, int index)
{
    if (!ok) {
        printf("FAIL: %s (case %d)\n", what, index);
        ++failures;
    }
}

#define AS_IS(v) (v)

static int call(const asmc_real *x, asmc_command *cmd)
{
    asmc_pose pose;
    asmc_reference ref;
    asmc_gains g;
    asmc_real sigma;
    ASMC_LAW_ROW_LOAD(x, AS_IS, pose, ref, sigma, g);
    cmd->v = (asmc_real)42;
    cmd->omega = (asmc_real)42;
    return asmc_control(&g, &pose, &ref, sigma, cmd);
}

static int stopped(const asmc_command *cmd)
{
    return cmd->v == 0 && cmd->omega == 0;
}

int main(void)
{
    static const asmc_gains tuned = ASMC_TUNED_GAINS;
    asmc_real base[ASMC_LAW_ROW_LEN];
    const asmc_real bad[3] = {(asmc_real)NAN, (asmc_real)INFINITY, -(asmc_real)INFINITY};
    asmc_real x[ASMC_LAW_ROW_LEN];
    asmc_command cmd;
    asmc_vehicle veh;
    asmc_wheel_command w;
    asmc_pose pose;
    asmc_reference ref;
    int i, j, code;

    base[ASMC_ROW_POSE_X] = (asmc_real)0.5; base[ASMC_ROW_POSE_Y] = (asmc_real)0.5;
    base[ASMC_ROW_POSE_THETA] = (asmc_real)0.785; base[ASMC_ROW_REF_X] = (asmc_real)0.0;
    base[ASMC_ROW_REF_Y] = (asmc_real)1.0; base[ASMC_ROW_REF_THETA] = (asmc_real)0.0;
    base[ASMC_ROW_REF_V] = (asmc_real)1.0; base[ASMC_ROW_REF_OMEGA] = (asmc_real)-1.0;
    base[ASMC_ROW_SIGMA] = (asmc_real)0.05;
    base[ASMC_ROW_GAINS_XI1] = tuned.xi1; base[ASMC_ROW_GAINS_XI2] = tuned.xi2;
    base[ASMC_ROW_GAINS_K1] = tuned.k1; base[ASMC_ROW_GAINS_K2] = tuned.k2;
    base[ASMC_ROW_GAINS_ALPHA] = tuned.alpha; base[ASMC_ROW_GAINS_BETA] = tuned.beta;
    base[ASMC_ROW_GAINS_C] = tuned.c;
    for (i = 0; i < ASMC_LAW_ROW_LEN; ++i) x[i] = base[i];
    code = call(x, &cmd);
    expect(code == ASMC_OK && isfinite(cmd.v) && isfinite(cmd.omega) && !stopped(&cmd), "nominal call is OK", 0);

    for (i = 0; i < ASMC_LAW_ROW_LEN; ++i) {
        for (j = 0; j < 3; ++j) {
            int k;
            for (k = 0; k < ASMC_LAW_ROW_LEN; ++k) x[k] = base[k];
            x[i] = bad[j];
            code = call(x, &cmd);
            expect(code == ASMC_ERR_NONFINITE && stopped(&cmd), "non-finite input field -> NONFINITE, stop", 3 * i + j);
        }
    }

    {
        /* gain index, invalid value */
        const int idx[] = {ASMC_ROW_GAINS_XI1, ASMC_ROW_GAINS_XI2, ASMC_ROW_GAINS_K1, ASMC_ROW_GAINS_K2,
                           ASMC_ROW_GAINS_ALPHA, ASMC_ROW_GAINS_ALPHA, ASMC_ROW_GAINS_BETA, ASMC_ROW_GAINS_C,
                           ASMC_ROW_GAINS_C};
        const asmc_real val[] = {(asmc_real)-1e-9, (asmc_real)-1, (asmc_real)-1e-9, (asmc_real)-2,
                                 (asmc_real)0, (asmc_real)-1, (asmc_real)-1e-9, (asmc_real)0, (asmc_real)-1};
        for (i = 0; i < (int)(sizeof idx / sizeof idx[0]); ++i) {
            for (j = 0; j < ASMC_LAW_ROW_LEN; ++j) x[j] = base[j];
            x[idx[i]] = val[i];
            code = call(x, &cmd);
            expect(code == ASMC_ERR_GAINS && stopped(&cmd), "invalid gain -> GAINS, stop", i);
        }
        /* the C API is looser than the paper: xi = k = beta = 0 and alpha < 1 are accepted */
        for (j = 0; j < ASMC_LAW_ROW_LEN; ++j) x[j] = base[j];
        x[ASMC_ROW_GAINS_XI1] = x[ASMC_ROW_GAINS_XI2] = (asmc_real)0;
        x[ASMC_ROW_GAINS_K1] = x[ASMC_ROW_GAINS_K2] = x[ASMC_ROW_GAINS_BETA] = (asmc_real)0;
        x[ASMC_ROW_GAINS_ALPHA] = (asmc_real)0.5;
        expect(call(x, &cmd) == ASMC_OK, "zero xi, k, beta and alpha = 0.5 accepted", 0);
    }

    /* singular set: theta_p = 0, sigma = 0 gives X_e = X_d - X_p, so X_e = -1/c is singular */
    for (j = 0; j < ASMC_LAW_ROW_LEN; ++j) x[j] = base[j];
    x[ASMC_ROW_POSE_THETA] = 0; x[ASMC_ROW_SIGMA] = 0; x[ASMC_ROW_POSE_X] = 0;
    x[ASMC_ROW_REF_X] = -(asmc_real)1 / x[ASMC_ROW_GAINS_C];
    code = call(x, &cmd);
    expect(code == ASMC_ERR_SINGULAR && stopped(&cmd), "X_e = -1/c -> SINGULAR, stop", 0);
    x[ASMC_ROW_REF_X] = -((asmc_real)1 - ASMC_SINGULAR_EPS / 2) / x[ASMC_ROW_GAINS_C];
    code = call(x, &cmd);
    expect(code == ASMC_ERR_SINGULAR && stopped(&cmd), "1 + c X_e = eps/2 -> SINGULAR", 1);
    x[ASMC_ROW_REF_X] = -((asmc_real)1 - 4 * ASMC_SINGULAR_EPS) / x[ASMC_ROW_GAINS_C];
    expect(call(x, &cmd) == ASMC_OK, "1 + c X_e = 4 eps is OK", 2);
    x[ASMC_ROW_REF_X] = -(asmc_real)2 / x[ASMC_ROW_GAINS_C];
    code = call(x, &cmd);
    expect(code == ASMC_ERR_SINGULAR && stopped(&cmd), "1 + c X_e = -1 (beyond the set) -> SINGULAR", 3);

    /* overflow of the result: huge gain and error */
    for (j = 0; j < ASMC_LAW_ROW_LEN; ++j) x[j] = base[j];
    x[ASMC_ROW_POSE_THETA] = 0; x[ASMC_ROW_SIGMA] = 0; x[ASMC_ROW_REF_X] = (asmc_real)1e3;
    x[ASMC_ROW_GAINS_ALPHA] = (asmc_real)3;
#ifdef ASMC_SINGLE
    x[ASMC_ROW_GAINS_XI1] = FLT_MAX;
#else
    x[ASMC_ROW_GAINS_XI1] = DBL_MAX;
#endif
    code = call(x, &cmd);
    expect(code == ASMC_ERR_NONFINITE && stopped(&cmd), "overflowing result -> NONFINITE, stop", 0);

    /* NULL pointers */
    pose.x = pose.y = pose.theta = 0;
    ref.x = ref.y = ref.theta = ref.v = ref.omega = 0;
    cmd.v = cmd.omega = (asmc_real)42;
    expect(asmc_control(NULL, &pose, &ref, 0, &cmd) == ASMC_ERR_ARGUMENT && stopped(&cmd), "NULL gains", 0);
    cmd.v = cmd.omega = (asmc_real)42;
    expect(asmc_control(&tuned, NULL, &ref, 0, &cmd) == ASMC_ERR_ARGUMENT && stopped(&cmd), "NULL pose", 0);
    cmd.v = cmd.omega = (asmc_real)42;
    expect(asmc_control(&tuned, &pose, NULL, 0, &cmd) == ASMC_ERR_ARGUMENT && stopped(&cmd), "NULL reference", 0);
    expect(asmc_control(&tuned, &pose, &ref, 0, NULL) == ASMC_ERR_ARGUMENT, "NULL command", 0);

    /* wheel helper */
    veh.wheel_radius = (asmc_real)0.3; veh.track_width = (asmc_real)1.0; veh.wheel_speed_limit = (asmc_real)2.5;
    cmd.v = (asmc_real)1.0; cmd.omega = (asmc_real)0.5;
    code = asmc_wheel_speeds(&veh, &cmd, (asmc_real)0.1, (asmc_real)0.05, &w);
    expect(code == ASMC_OK && w.scale == 1 && w.left > 0 && w.right > w.left, "wheel speeds nominal", 0);
    cmd.v = (asmc_real)10.0;
    code = asmc_wheel_speeds(&veh, &cmd, 0, 0, &w);
    expect(code == ASMC_OK && w.scale < 1 && fabs((double)(veh.wheel_radius * w.right) - 2.5) < 1e-5,
           "wheel speeds saturate the faster wheel to the limit", 0);
    veh.wheel_speed_limit = (asmc_real)INFINITY;
    expect(asmc_wheel_speeds(&veh, &cmd, 0, 0, &w) == ASMC_OK && w.scale == 1, "no limit", 0);
    expect(asmc_wheel_speeds(&veh, &cmd, 1, 0, &w) == ASMC_ERR_SINGULAR && w.left == 0 && w.right == 0,
           "i_L = 1 -> SINGULAR", 0);
    cmd.omega = (asmc_real)NAN;
    expect(asmc_wheel_speeds(&veh, &cmd, 0, 0, &w) == ASMC_ERR_NONFINITE && w.left == 0 && w.right == 0,
           "NaN command -> NONFINITE", 0);
    cmd.omega = 0;
    veh.wheel_speed_limit = (asmc_real)NAN;
    expect(asmc_wheel_speeds(&veh, &cmd, 0, 0, &w) == ASMC_ERR_NONFINITE, "NaN limit -> NONFINITE", 0);
    veh.wheel_speed_limit = 0;
    expect(asmc_wheel_speeds(&veh, &cmd, 0, 0, &w) == ASMC_ERR_ARGUMENT, "zero limit -> ARGUMENT", 0);
    veh.wheel_speed_limit = (asmc_real)2.5; veh.wheel_radius = 0;
    expect(asmc_wheel_speeds(&veh, &cmd, 0, 0, &w) == ASMC_ERR_ARGUMENT, "zero radius -> ARGUMENT", 0);
    veh.wheel_radius = (asmc_real)0.3; veh.track_width = -1;
    expect(asmc_wheel_speeds(&veh, &cmd, 0, 0, &w) == ASMC_ERR_ARGUMENT, "negative track -> ARGUMENT", 0);
    expect(asmc_wheel_speeds(NULL, &cmd, 0, 0, &w) == ASMC_ERR_ARGUMENT && w.left == 0, "NULL vehicle", 0);
    expect(asmc_wheel_speeds(&veh, &cmd, 0, 0, NULL) == ASMC_ERR_ARGUMENT, "NULL output", 0);

    {   /* asmc_ramp: limited, unchanged, and its error codes */
        asmc_wheel_command c = {8, 4, 1}, prev = {0, 0, 1};
        expect(asmc_ramp(&c, &prev, (asmc_real)2.5, (asmc_real)0.3, (asmc_real)0.01) == ASMC_RAMPED
               && c.left > 0 && fabs((double)(c.left - 2 * c.right)) < 1e-5 && c.scale == 1, "ramp keeps the ratio", 0);
        c.left = (asmc_real)0.05; c.right = (asmc_real)0.05;
        expect(asmc_ramp(&c, &prev, (asmc_real)2.5, (asmc_real)0.3, (asmc_real)0.01) == ASMC_OK && c.left == (asmc_real)0.05,
               "small change passes", 0);
        expect(asmc_ramp(&c, &prev, (asmc_real)INFINITY, (asmc_real)0.3, (asmc_real)0.01) == ASMC_OK, "no limit", 0);
        c.left = (asmc_real)NAN;
        expect(asmc_ramp(&c, &prev, (asmc_real)2.5, (asmc_real)0.3, (asmc_real)0.01) == ASMC_ERR_NONFINITE
               && c.left == 0 && c.right == 0 && c.scale == 0, "NaN command -> NONFINITE, zeroed", 0);
        c.left = 1;
        expect(asmc_ramp(&c, &prev, (asmc_real)NAN, (asmc_real)0.3, (asmc_real)0.01) == ASMC_ERR_NONFINITE,
               "NaN accel_limit -> NONFINITE", 0);
        expect(asmc_ramp(&c, &prev, 0, (asmc_real)0.3, (asmc_real)0.01) == ASMC_ERR_ARGUMENT, "zero accel_limit", 0);
        expect(asmc_ramp(&c, &prev, (asmc_real)2.5, 0, (asmc_real)0.01) == ASMC_ERR_ARGUMENT, "zero radius", 0);
        expect(asmc_ramp(&c, &prev, (asmc_real)2.5, (asmc_real)0.3, 0) == ASMC_ERR_ARGUMENT, "zero dt", 0);
        expect(asmc_ramp(&c, NULL, (asmc_real)2.5, (asmc_real)0.3, (asmc_real)0.01) == ASMC_ERR_ARGUMENT && c.left == 0,
               "NULL previous", 0);
        expect(asmc_ramp(NULL, &prev, (asmc_real)2.5, (asmc_real)0.3, (asmc_real)0.01) == ASMC_ERR_ARGUMENT,
               "NULL command", 0);
    }

    {   /* asmc_turn_limit: limited, unchanged, the reference turn passes, and its error codes */
        asmc_command c = {(asmc_real)0.2, (asmc_real)0.5};
        expect(asmc_turn_limit(&c, 0, 0, 0, (asmc_real)0.05) == ASMC_TURN_LIMITED && c.omega == 0
               && c.v == (asmc_real)0.2, "no correction at rest", 0);
        c.omega = (asmc_real)0.3;
        expect(asmc_turn_limit(&c, (asmc_real)0.2, (asmc_real)1.0, 0, (asmc_real)0.05) == ASMC_TURN_LIMITED
               && fabs((double)c.omega - 0.25) < 1e-6, "bound around the reference turn", 0);
        c.omega = (asmc_real)-0.1;
        expect(asmc_turn_limit(&c, 0, (asmc_real)-4.0, 0, (asmc_real)0.05) == ASMC_OK && c.omega == (asmc_real)-0.1,
               "inside the bound (reversing) passes", 0);
        c.omega = 5;
        expect(asmc_turn_limit(&c, 0, 0, (asmc_real)INFINITY, 0) == ASMC_OK && c.omega == 5, "no limit", 0);
        c.omega = (asmc_real)NAN;
        expect(asmc_turn_limit(&c, 0, 1, 0, (asmc_real)0.05) == ASMC_ERR_NONFINITE && c.v == 0 && c.omega == 0,
               "NaN command -> NONFINITE, zeroed", 0);
        c.v = 1; c.omega = 1;
        expect(asmc_turn_limit(&c, (asmc_real)INFINITY, 1, 0, (asmc_real)0.05) == ASMC_ERR_NONFINITE,
               "Inf omega_ref -> NONFINITE", 0);
        c.v = 1; c.omega = 1;
        expect(asmc_turn_limit(&c, 0, 1, (asmc_real)NAN, (asmc_real)0.05) == ASMC_ERR_NONFINITE, "NaN rate -> NONFINITE", 0);
        c.v = 1; c.omega = 1;
        expect(asmc_turn_limit(&c, 0, 1, (asmc_real)-0.1, (asmc_real)0.05) == ASMC_ERR_ARGUMENT, "negative rate", 0);
        c.v = 1; c.omega = 1;
        expect(asmc_turn_limit(&c, 0, 1, 0, (asmc_real)INFINITY) == ASMC_ERR_ARGUMENT, "infinite per_speed", 0);
        expect(asmc_turn_limit(NULL, 0, 1, 0, (asmc_real)0.05) == ASMC_ERR_ARGUMENT, "NULL command", 0);
    }

    printf("%d failures\n", failures);
    return failures;
}
