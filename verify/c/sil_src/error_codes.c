/* Error-code checks in C (run plain and under -fsanitize=address,undefined): every input
 * field NaN/Inf, each invalid gain, the singular set, NULL pointers, and the wheel helper.
 * Each failing case prints one line; the exit status is the number of failures. */
#include <float.h>
#include <math.h>
#include <stdio.h>

#include "antislip_smc.h"
#include "antislip_smc_gains.h"

static int failures = 0;

static void expect(int ok, const char *what, int index)
{
    if (!ok) {
        printf("FAIL: %s (case %d)\n", what, index);
        ++failures;
    }
}

static int call(const asmc_real *x, asmc_command *cmd)
{
    asmc_pose pose;
    asmc_reference ref;
    asmc_gains g;
    pose.x = x[0]; pose.y = x[1]; pose.theta = x[2];
    ref.x = x[3]; ref.y = x[4]; ref.theta = x[5]; ref.v = x[6]; ref.omega = x[7];
    g.xi1 = x[9]; g.xi2 = x[10]; g.k1 = x[11]; g.k2 = x[12];
    g.alpha = x[13]; g.beta = x[14]; g.c = x[15];
    cmd->v = (asmc_real)42;
    cmd->omega = (asmc_real)42;
    return asmc_control(&g, &pose, &ref, x[8], cmd);
}

static int stopped(const asmc_command *cmd)
{
    return cmd->v == 0 && cmd->omega == 0;
}

int main(void)
{
    static const asmc_gains tuned = ASMC_TUNED_GAINS;
    const asmc_real base[16] = {
        (asmc_real)0.5, (asmc_real)0.5, (asmc_real)0.785, (asmc_real)0.0, (asmc_real)1.0,
        (asmc_real)0.0, (asmc_real)1.0, (asmc_real)-1.0, (asmc_real)0.05,
        tuned.xi1, tuned.xi2, tuned.k1, tuned.k2, tuned.alpha, tuned.beta, tuned.c};
    const asmc_real bad[3] = {(asmc_real)NAN, (asmc_real)INFINITY, -(asmc_real)INFINITY};
    asmc_real x[16];
    asmc_command cmd;
    asmc_vehicle veh;
    asmc_wheel_command w;
    asmc_pose pose;
    asmc_reference ref;
    int i, j, code;

    for (i = 0; i < 16; ++i) x[i] = base[i];
    code = call(x, &cmd);
    expect(code == ASMC_OK && isfinite(cmd.v) && isfinite(cmd.omega) && !stopped(&cmd), "nominal call is OK", 0);

    for (i = 0; i < 16; ++i) {
        for (j = 0; j < 3; ++j) {
            int k;
            for (k = 0; k < 16; ++k) x[k] = base[k];
            x[i] = bad[j];
            code = call(x, &cmd);
            expect(code == ASMC_ERR_NONFINITE && stopped(&cmd), "non-finite input field -> NONFINITE, stop", 3 * i + j);
        }
    }

    {
        /* gain index, invalid value */
        const int idx[] = {9, 10, 11, 12, 13, 13, 14, 15, 15};
        const asmc_real val[] = {(asmc_real)-1e-9, (asmc_real)-1, (asmc_real)-1e-9, (asmc_real)-2,
                                 (asmc_real)0, (asmc_real)-1, (asmc_real)-1e-9, (asmc_real)0, (asmc_real)-1};
        for (i = 0; i < (int)(sizeof idx / sizeof idx[0]); ++i) {
            for (j = 0; j < 16; ++j) x[j] = base[j];
            x[idx[i]] = val[i];
            code = call(x, &cmd);
            expect(code == ASMC_ERR_GAINS && stopped(&cmd), "invalid gain -> GAINS, stop", i);
        }
        /* the C API is looser than the paper: xi = k = beta = 0 and alpha < 1 are accepted */
        for (j = 0; j < 16; ++j) x[j] = base[j];
        x[9] = x[10] = x[11] = x[12] = x[14] = (asmc_real)0;
        x[13] = (asmc_real)0.5;
        expect(call(x, &cmd) == ASMC_OK, "zero xi, k, beta and alpha = 0.5 accepted", 0);
    }

    /* singular set: theta_p = 0, sigma = 0 gives X_e = X_d - X_p, so X_e = -1/c is singular */
    for (j = 0; j < 16; ++j) x[j] = base[j];
    x[2] = 0; x[8] = 0; x[0] = 0; x[3] = -(asmc_real)1 / x[15];
    code = call(x, &cmd);
    expect(code == ASMC_ERR_SINGULAR && stopped(&cmd), "X_e = -1/c -> SINGULAR, stop", 0);
    x[3] = -((asmc_real)1 - ASMC_SINGULAR_EPS / 2) / x[15];
    code = call(x, &cmd);
    expect(code == ASMC_ERR_SINGULAR && stopped(&cmd), "|1 + c X_e| = eps/2 -> SINGULAR", 1);
    x[3] = -((asmc_real)1 - 4 * ASMC_SINGULAR_EPS) / x[15];
    expect(call(x, &cmd) == ASMC_OK, "|1 + c X_e| = 4 eps is OK", 2);
    x[3] = -(asmc_real)2 / x[15];
    code = call(x, &cmd);
    expect(code == ASMC_ERR_SINGULAR && stopped(&cmd), "1 + c X_e = -1 (beyond the set) -> SINGULAR", 3);

    /* overflow of the result: huge gain and error */
    for (j = 0; j < 16; ++j) x[j] = base[j];
    x[2] = 0; x[8] = 0; x[3] = (asmc_real)1e3; x[13] = (asmc_real)3;
#ifdef ASMC_SINGLE
    x[9] = FLT_MAX;
#else
    x[9] = DBL_MAX;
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

    printf("%d failures\n", failures);
    return failures;
}
