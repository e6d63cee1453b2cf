/* Benchmark driver (host): ns per asmc_control call beside the hand-written copy, on the same
 * inputs, interleaved in one process. stdin: n rows of 16 doubles (pose 3, reference 5,
 * sigma, gains 7), then nothing. argv: repetitions. stdout, one line:
 *   generated_ns handwritten_ns max_rel_diff_v max_rel_diff_omega code_mismatches */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "antislip_smc.h"
#include "asmc_law_row.h"

int asmc_handwritten(const asmc_gains *g, const asmc_pose *p, const asmc_reference *r,
                     asmc_real sigma, asmc_command *cmd);

typedef int (*law_fn)(const asmc_gains *, const asmc_pose *, const asmc_reference *, asmc_real,
                      asmc_command *);

typedef struct {
    asmc_gains g;
    asmc_pose p;
    asmc_reference r;
    asmc_real sigma;
} row;

static double now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

static double time_law(law_fn f, const row *rows, int n, int reps, volatile double *sink)
{
    int k, i;
    double t0, acc = 0.0;
    asmc_command cmd;
    t0 = now_ns();
    for (k = 0; k < reps; ++k) {
        for (i = 0; i < n; ++i) {
            f(&rows[i].g, &rows[i].p, &rows[i].r, rows[i].sigma, &cmd);
            acc += (double)cmd.v;
        }
    }
    *sink = acc;
    return (now_ns() - t0) / ((double)n * reps);
}

static double rel(double a, double b)
{
    return fabs(a - b) / (fabs(b) > 1.0 ? fabs(b) : 1.0);
}

int main(int argc, char **argv)
{
    double x[ASMC_LAW_ROW_LEN], best_gen = 1e300, best_hand = 1e300, dv = 0, dw = 0;
    volatile double sink;
    row *rows = NULL;
    int n = 0, cap = 0, reps, i, trial, mismatches = 0;
    reps = argc > 1 ? atoi(argv[1]) : 100;
    while (fread(x, sizeof(double), ASMC_LAW_ROW_LEN, stdin) == ASMC_LAW_ROW_LEN) {
        if (n == cap) {
            row *grown;
            cap = cap ? 2 * cap : 256;
            grown = realloc(rows, sizeof(row) * (size_t)cap);
            if (!grown) {
                free(rows);
                return 1;
            }
            rows = grown;
        }
        ASMC_LAW_ROW_LOAD(x, (asmc_real), rows[n].p, rows[n].r, rows[n].sigma, rows[n].g);
        ++n;
    }
    if (n == 0) {
        fprintf(stderr, "bench: no input rows\n");
        return 1;
    }
    for (i = 0; i < n; ++i) {
        asmc_command a, b;
        int ca = asmc_control(&rows[i].g, &rows[i].p, &rows[i].r, rows[i].sigma, &a);
        int cb = asmc_handwritten(&rows[i].g, &rows[i].p, &rows[i].r, rows[i].sigma, &b);
        if (ca != cb) {
            ++mismatches;
        } else if (ca == ASMC_OK) {
            dv = fmax(dv, rel((double)b.v, (double)a.v));
            dw = fmax(dw, rel((double)b.omega, (double)a.omega));
        }
    }
    for (trial = 0; trial < 5; ++trial) {  /* interleaved; the best of five resists noise */
        best_gen = fmin(best_gen, time_law(asmc_control, rows, n, reps, &sink));
        best_hand = fmin(best_hand, time_law(asmc_handwritten, rows, n, reps, &sink));
    }
    printf("%.3f %.3f %.3e %.3e %d\n", best_gen, best_hand, dv, dw, mismatches);
    free(rows);
    return 0;
}
