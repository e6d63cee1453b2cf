/* SIL harness (test code, not firmware): batch entry points for ctypes, and with
 * -DASMC_SIL_MAIN a stdin/stdout program for the sanitizer build, which cannot be dlopen'ed
 * into an uninstrumented Python. Inputs are double and cast to asmc_real, outputs cast back. */
#include <stddef.h>

#include "antislip_smc.h"
#include "asmc_law_row.h"  /* ASMC_LAW_ROW_LEN, ASMC_LAW_ROW_LOAD: written from derivations.numeric.LAW_ARGS */

#define ASMC_SIL_LAW_IN ASMC_LAW_ROW_LEN
#define ASMC_SIL_WHEEL_IN 7  /* v, omega, i_L, i_R, wheel_radius, track_width, wheel_speed_limit */
#define ASMC_SIL_RAMP_IN 8   /* left, right, scale, previous left, right, accel_limit, wheel_radius, dt */
#define ASMC_SIL_TURN_IN 6   /* v, omega, omega_ref, v_applied, rate, per_speed */

void asmc_sil_control_batch(int n, const double *in, double *out, int *codes)
{
    int i;
    for (i = 0; i < n; ++i) {
        const double *x = in + (size_t)i * ASMC_SIL_LAW_IN;
        asmc_pose pose;
        asmc_reference ref;
        asmc_gains g;
        asmc_command cmd;
        asmc_real sigma;
        ASMC_LAW_ROW_LOAD(x, (asmc_real), pose, ref, sigma, g);
        cmd.v = (asmc_real)42; cmd.omega = (asmc_real)42;  /* must be overwritten, also on error */
        codes[i] = asmc_control(&g, &pose, &ref, sigma, &cmd);
        out[2 * (size_t)i] = (double)cmd.v;
        out[2 * (size_t)i + 1] = (double)cmd.omega;
    }
}

void asmc_sil_wheels_batch(int n, const double *in, double *out, int *codes)
{
    int i;
    for (i = 0; i < n; ++i) {
        const double *x = in + (size_t)i * ASMC_SIL_WHEEL_IN;
        asmc_vehicle veh;
        asmc_command cmd;
        asmc_wheel_command w;
        cmd.v = (asmc_real)x[0]; cmd.omega = (asmc_real)x[1];
        veh.wheel_radius = (asmc_real)x[4]; veh.track_width = (asmc_real)x[5];
        veh.wheel_speed_limit = (asmc_real)x[6];
        w.left = (asmc_real)42; w.right = (asmc_real)42; w.scale = (asmc_real)42;
        codes[i] = asmc_wheel_speeds(&veh, &cmd, (asmc_real)x[2], (asmc_real)x[3], &w);
        out[3 * (size_t)i] = (double)w.left;
        out[3 * (size_t)i + 1] = (double)w.right;
        out[3 * (size_t)i + 2] = (double)w.scale;
    }
}

/* Row: command left, right, scale; previous left, right; accel_limit, wheel_radius, dt. */
static void ramp_batch(int n, const double *in, double *out, int *codes, int turn_first)
{
    int i;
    for (i = 0; i < n; ++i) {
        const double *x = in + (size_t)i * ASMC_SIL_RAMP_IN;
        asmc_wheel_command cmd, prev;
        cmd.left = (asmc_real)x[0]; cmd.right = (asmc_real)x[1]; cmd.scale = (asmc_real)x[2];
        prev.left = (asmc_real)x[3]; prev.right = (asmc_real)x[4]; prev.scale = (asmc_real)1;
        codes[i] = (turn_first ? asmc_ramp_turn_first : asmc_ramp)(&cmd, &prev, (asmc_real)x[5], (asmc_real)x[6],
                                                                   (asmc_real)x[7]);
        out[3 * (size_t)i] = (double)cmd.left;
        out[3 * (size_t)i + 1] = (double)cmd.right;
        out[3 * (size_t)i + 2] = (double)cmd.scale;
    }
}

void asmc_sil_ramp_batch(int n, const double *in, double *out, int *codes)
{
    ramp_batch(n, in, out, codes, 0);
}

/* The same rows through asmc_ramp_turn_first. */
void asmc_sil_ramp_turn_first_batch(int n, const double *in, double *out, int *codes)
{
    ramp_batch(n, in, out, codes, 1);
}

/* Row: v, omega, omega_ref, v_applied, rate, per_speed. */
void asmc_sil_turn_batch(int n, const double *in, double *out, int *codes)
{
    int i;
    for (i = 0; i < n; ++i) {
        const double *x = in + (size_t)i * ASMC_SIL_TURN_IN;
        asmc_command cmd;
        cmd.v = (asmc_real)x[0]; cmd.omega = (asmc_real)x[1];
        codes[i] = asmc_turn_limit(&cmd, (asmc_real)x[2], (asmc_real)x[3], (asmc_real)x[4], (asmc_real)x[5]);
        out[2 * (size_t)i] = (double)cmd.v;
        out[2 * (size_t)i + 1] = (double)cmd.omega;
    }
}

#ifdef ASMC_SIL_MAIN
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* usage: harness control|wheels|ramp|turn N < inputs (N rows of doubles) > outputs (doubles, then ints) */
int main(int argc, char **argv)
{
    int n, law, ramp, turn, width_in, width_out, ok;
    double *in, *out;
    int *codes;
    if (argc != 3 || (strcmp(argv[1], "control") != 0 && strcmp(argv[1], "wheels") != 0
                      && strcmp(argv[1], "ramp") != 0 && strcmp(argv[1], "turn") != 0)) {
        fprintf(stderr, "usage: %s control|wheels|ramp|turn N < inputs > outputs\n", argv[0]);
        return 2;
    }
    law = strcmp(argv[1], "control") == 0;
    ramp = strcmp(argv[1], "ramp") == 0;
    turn = strcmp(argv[1], "turn") == 0;
    n = atoi(argv[2]);
    width_in = law ? ASMC_SIL_LAW_IN : ramp ? ASMC_SIL_RAMP_IN : turn ? ASMC_SIL_TURN_IN : ASMC_SIL_WHEEL_IN;
    width_out = law || turn ? 2 : 3;
    in = malloc(sizeof(double) * (size_t)(n * width_in + 1));
    out = malloc(sizeof(double) * (size_t)(n * width_out + 1));
    codes = malloc(sizeof(int) * (size_t)(n + 1));
    ok = in && out && codes && fread(in, sizeof(double), (size_t)(n * width_in), stdin) == (size_t)(n * width_in);
    if (ok) {
        if (law) {
            asmc_sil_control_batch(n, in, out, codes);
        } else if (ramp) {
            asmc_sil_ramp_batch(n, in, out, codes);
        } else if (turn) {
            asmc_sil_turn_batch(n, in, out, codes);
        } else {
            asmc_sil_wheels_batch(n, in, out, codes);
        }
        ok = fwrite(out, sizeof(double), (size_t)(n * width_out), stdout) == (size_t)(n * width_out)
             && fwrite(codes, sizeof(int), (size_t)n, stdout) == (size_t)n;
    }
    free(in);
    free(out);
    free(codes);
    if (!ok) {
        fprintf(stderr, "harness: short read or write\n");
        return 1;
    }
    return 0;
}
#endif
