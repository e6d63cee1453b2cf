/* Processor-in-the-loop program of the online slip estimator: asmc_estimator_init with
   ASMC_TUNED_ESTIMATOR_PARAMS, then asmc_estimator_update on every row of estimator_inputs.h
   (written by verify/c/estimator_pil.py: x, y, theta, left, right, dt as float bits). Prints
       E <index> <code> <sigma bits> <i_left bits> <i_right bits> <stack bytes used>
   between "PIL begin" and "PIL end". */
#include <stdint.h>
#include <string.h>

#include "antislip_smc.h"
#include "antislip_smc_gains.h"
#include "asmc_estimator.h"
#include "estimator_inputs.h"
#include "semihost.h"
#include "pil_util.h"

#ifndef PIL_PAINT_WORDS
#define PIL_PAINT_WORDS 2048u /* 0 for the instruction-trace build */
#endif

__attribute__((noinline)) static int measured_update(asmc_estimator *est, const asmc_pose *pose,
                                                     const asmc_wheel_command *wheels, asmc_real dt,
                                                     asmc_slip_estimate *out, uint32_t *stack_used)
{
    volatile uint32_t *top = (volatile uint32_t *)(uintptr_t)(stack_pointer() & ~3u);
    int code;
    paint_stack(top, PIL_PAINT_WORDS);
    code = asmc_estimator_update(est, pose, wheels, dt, out);
    *stack_used = painted_stack_used(top, PIL_PAINT_WORDS);
    return code;
}

int main(void)
{
    static const asmc_estimator_params params = ASMC_TUNED_ESTIMATOR_PARAMS;
    static const asmc_vehicle vehicle = {ASMC_LITERAL(0.3), ASMC_LITERAL(1.0), ASMC_LITERAL(2.5)};
    asmc_estimator est;
    uint32_t n, stack_used;
    char line[80];

    sh_write0("PIL begin\n");
    if (asmc_estimator_init(&est, &params, &vehicle) != ASMC_OK) {
        sh_write0("init failed\n");
        sh_exit(1);
    }
    for (n = 0; n < EST_N; ++n) {
        asmc_pose pose;
        asmc_wheel_command wheels;
        asmc_slip_estimate out;
        int code;
        char *p = line;
        pose.x = real(estimator_inputs[n][0]);
        pose.y = real(estimator_inputs[n][1]);
        pose.theta = real(estimator_inputs[n][2]);
        wheels.left = real(estimator_inputs[n][3]);
        wheels.right = real(estimator_inputs[n][4]);
        wheels.scale = ASMC_LITERAL(1.0);
        code = measured_update(&est, &pose, &wheels, real(estimator_inputs[n][5]), &out, &stack_used);
        *p++ = 'E';
        *p++ = ' ';
        p = put_hex(p, n, 4);
        *p++ = ' ';
        *p++ = code < 0 ? '-' : '+';
        *p++ = (char)('0' + (code < 0 ? -code : code));
        *p++ = ' ';
        p = put_hex(p, bits(out.sigma), 8);
        *p++ = ' ';
        p = put_hex(p, bits(out.i_left), 8);
        *p++ = ' ';
        p = put_hex(p, bits(out.i_right), 8);
        *p++ = ' ';
        p = put_hex(p, stack_used, 4);
        *p++ = '\n';
        *p = '\0';
        sh_write0(line);
    }
    sh_write0("PIL end\n");
    return 0;
}
