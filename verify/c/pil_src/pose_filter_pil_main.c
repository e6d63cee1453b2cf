/* Processor-in-the-loop program of the pose filter: asmc_pose_filter_init, then asmc_pose_filter_update on
   every row of pose_filter_inputs.h (written by verify/c/pose_filter_pil.py: x, y, theta, left, right, sigma,
   i_left, i_right, track_scale, dt, position_gain, heading_gain as float bits; wheel radius 0.3 m, track 1 m).
   Prints
       P <index> <code> <x> <y> <theta> <stack bytes used>
   (the filtered pose as float bits) between "PIL begin" and "PIL end". */
#include <stdint.h>
#include <string.h>

#include "antislip_smc.h"
#include "antislip_smc_gains.h"
#include "asmc_estimator.h"
#include "pose_filter_inputs.h"
#include "semihost.h"
#include "pil_util.h"

#ifndef PIL_PAINT_WORDS
#define PIL_PAINT_WORDS 1024u /* 0 for the instruction-trace build */
#endif

__attribute__((noinline)) static int measured_update(asmc_pose_filter_state *state,
                                                     const asmc_pose_filter_params *params, const asmc_pose *pose,
                                                     const asmc_wheel_command *wheels, const asmc_slip_estimate *slip,
                                                     asmc_real dt, asmc_pose *out, uint32_t *stack_used)
{
    volatile uint32_t *top = (volatile uint32_t *)(uintptr_t)(stack_pointer() & ~3u);
    int code;
    paint_stack(top, PIL_PAINT_WORDS);
    code = asmc_pose_filter_update(state, params, pose, wheels, slip, ASMC_LITERAL(0.3), ASMC_LITERAL(1.0), dt, out);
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
    static asmc_pose_filter_state state;
    uint32_t n, stack_used;
    char line[80];

    sh_write0("PIL begin\n");
    if (asmc_pose_filter_init(&state) != ASMC_OK) {
        sh_write0("init failed\n");
        sh_exit(1);
    }
    for (n = 0; n < POSE_FILTER_N; ++n) {
        const uint32_t *r = pose_filter_inputs[n];
        asmc_pose pose, out;
        asmc_wheel_command wheels;
        asmc_slip_estimate slip;
        asmc_pose_filter_params params;
        int code;
        char *p = line;
        pose.x = real(r[0]);
        pose.y = real(r[1]);
        pose.theta = real(r[2]);
        wheels.left = real(r[3]);
        wheels.right = real(r[4]);
        wheels.scale = ASMC_LITERAL(1.0);
        slip.sigma = real(r[5]);
        slip.i_left = real(r[6]);
        slip.i_right = real(r[7]);
        slip.track_scale = real(r[8]);
        slip.x_eff = ASMC_LITERAL(0.0);
        params.position_gain = real(r[10]);
        params.heading_gain = real(r[11]);
        stack_used = 0u;
        code = measured_update(&state, &params, &pose, &wheels, &slip, real(r[9]), &out, &stack_used);
        *p++ = 'P';
        p = put_word(p, n, 4);
        *p++ = ' ';
        *p++ = code < 0 ? '-' : '+';
        *p++ = (char)('0' + (code < 0 ? -code : code));
        p = put_word(p, bits(out.x), 8);
        p = put_word(p, bits(out.y), 8);
        p = put_word(p, bits(out.theta), 8);
        p = put_word(p, stack_used, 4);
        *p++ = '\n';
        *p = '\0';
        sh_write0(line);
    }
    sh_write0("PIL end\n");
    return 0;
}
