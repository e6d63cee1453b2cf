/* Processor-in-the-loop program of the IMU estimator: asmc_estimator_init_imu with
   ASMC_TUNED_SLOPE_ESTIMATOR_PARAMS, then each period asmc_estimator_set_reference and
   asmc_estimator_update_imu on every row of slope_inputs.h (written by
   verify/c/slope_estimator_pil.py: x, y, theta, g_x, g_y, g_z, left, right, dt, v_d, omega_d as
   float bits). Prints
       S <index> <code> <sigma> <i_left> <i_right> <track_scale> <stack bytes used>
   (estimates as float bits) between "PIL begin" and "PIL end". */
#include <stdint.h>
#include <string.h>

#include "antislip_smc.h"
#include "antislip_smc_gains.h"
#include "asmc_estimator.h"
#include "slope_inputs.h"
#include "semihost.h"
#include "pil_util.h"

#ifndef PIL_PAINT_WORDS
#define PIL_PAINT_WORDS 2048u /* 0 for the instruction-trace build */
#endif

__attribute__((noinline)) static int measured_update(asmc_estimator *est, const asmc_pose *pose,
                                                     const asmc_real gravity[3], const asmc_wheel_command *wheels,
                                                     asmc_real dt, asmc_slip_estimate *out, uint32_t *stack_used)
{
    volatile uint32_t *top = (volatile uint32_t *)(uintptr_t)(stack_pointer() & ~3u);
    int code;
    paint_stack(top, PIL_PAINT_WORDS);
    code = asmc_estimator_update_imu(est, pose, gravity, wheels, dt, out);
    *stack_used = painted_stack_used(top, PIL_PAINT_WORDS);
    return code;
}

static char *put_word(char *p, uint32_t value, int digits)
{
    *p++ = ' ';
    return put_hex(p, value, digits);
}

int main(void)
{
    static const asmc_slope_estimator_params params = ASMC_TUNED_SLOPE_ESTIMATOR_PARAMS;
    static const asmc_vehicle vehicle = {ASMC_LITERAL(0.3), ASMC_LITERAL(1.0), ASMC_LITERAL(2.5)};
    static asmc_estimator est;
    uint32_t n, stack_used;
    char line[96];

    sh_write0("PIL begin\n");
    if (asmc_estimator_init_imu(&est, &params, &vehicle) != ASMC_OK) {
        sh_write0("init failed\n");
        sh_exit(1);
    }
    for (n = 0; n < SLOPE_N; ++n) {
        const uint32_t *r = slope_inputs[n];
        asmc_pose pose;
        asmc_real gravity[3];
        asmc_wheel_command wheels;
        asmc_slip_estimate out;
        int code;
        char *p = line;
        pose.x = real(r[0]);
        pose.y = real(r[1]);
        pose.theta = real(r[2]);
        gravity[0] = real(r[3]);
        gravity[1] = real(r[4]);
        gravity[2] = real(r[5]);
        wheels.left = real(r[6]);
        wheels.right = real(r[7]);
        wheels.scale = ASMC_LITERAL(1.0);
        stack_used = 0u;
        code = asmc_estimator_set_reference(&est, real(r[9]), real(r[10]));
        if (code == ASMC_OK) {
            code = measured_update(&est, &pose, gravity, &wheels, real(r[8]), &out, &stack_used);
        } else {
            static const asmc_real none[3] = {0, 0, 0};
            (void)asmc_estimator_update_imu(&est, &pose, none, &wheels, real(r[8]), &out); /* the last good */
        }
        *p++ = 'S';
        p = put_word(p, n, 4);
        *p++ = ' ';
        *p++ = code < 0 ? '-' : '+';
        *p++ = (char)('0' + (code < 0 ? -code : code));
        p = put_word(p, bits(out.sigma), 8);
        p = put_word(p, bits(out.i_left), 8);
        p = put_word(p, bits(out.i_right), 8);
        p = put_word(p, bits(out.track_scale), 8);
        p = put_word(p, stack_used, 4);
        *p++ = '\n';
        *p = '\0';
        sh_write0(line);
    }
    sh_write0("PIL end\n");
    return 0;
}
