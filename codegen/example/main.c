/* Minimal firmware-style control loop around the generated tracker (codegen/generated/).
 *
 * Every controller period: read the pose, evaluate the reference, compute the command with
 * asmc_control, turn it into wheel speeds with asmc_wheel_speeds, drive the wheels; on any
 * error code, stop. The board layer (board_*) is the only part to replace with your HAL.
 *
 * Host build (Makefile target `host`): a toy board with perfect wheels and no slip, so the
 * loop runs on a PC and prints the tracking error; the verified closed loop is verify/c/sil.py.
 * Cortex-M4F build (target `m4`): board stubs over memory you would map to your hardware. */
#include <math.h>

#include "antislip_smc.h"
#include "antislip_smc_gains.h"

#ifdef ASMC_SINGLE
#define EX_SIN(x) sinf(x)
#define EX_COS(x) cosf(x)
#else
#define EX_SIN(x) sin(x)
#define EX_COS(x) cos(x)
#endif

#define RATE_HZ 100                  /* controller rate, as tuned */
#define CIRCLE_RADIUS ASMC_LITERAL(1.0)
#define CIRCLE_RATE ASMC_LITERAL(1.0) /* rad/s: the paper's circle X_d = R sin wt, Y_d = R cos wt */

/* ---- board layer: replace with your HAL ---------------------------------------------- */
#if defined(__arm__)
/* Stand-ins for sensor and actuator registers; a real board reads its localisation here. */
static volatile asmc_real board_pose_in[3];
static volatile asmc_real board_slip_in;
static volatile asmc_real board_wheels_out[2];

static int board_wait_tick(void)
{
    __asm__ volatile("wfi"); /* a timer interrupt at RATE_HZ wakes the core */
    return 1;
}
static void board_read_pose(asmc_pose *pose)
{
    pose->x = board_pose_in[0];
    pose->y = board_pose_in[1];
    pose->theta = board_pose_in[2];
}
static asmc_real board_slip_estimate(void) { return board_slip_in; }
static void board_set_wheels(asmc_real left, asmc_real right)
{
    board_wheels_out[0] = left;
    board_wheels_out[1] = right;
}
static void board_report(unsigned tick, const asmc_pose *pose, const asmc_reference *ref, int code)
{
    (void)tick; (void)pose; (void)ref; (void)code;
}
#else
#include <stdio.h>
/* Toy board for the host: integrates the wheels exactly as commanded (no slip, Euler). */
static asmc_pose board_state = {ASMC_LITERAL(0.5), ASMC_LITERAL(0.5), ASMC_LITERAL(0.785398)};
static asmc_real board_v, board_omega;
static const asmc_real board_radius = ASMC_LITERAL(0.3), board_track = ASMC_LITERAL(1.0);
static unsigned board_ticks;

static int board_wait_tick(void)
{
    const asmc_real dt = ASMC_LITERAL(1.0) / RATE_HZ;
    board_state.x += board_v * EX_COS(board_state.theta) * dt;
    board_state.y += board_v * EX_SIN(board_state.theta) * dt;
    board_state.theta += board_omega * dt;
    return board_ticks++ < 20 * RATE_HZ; /* 20 s */
}
static void board_read_pose(asmc_pose *pose) { *pose = board_state; }
static asmc_real board_slip_estimate(void) { return ASMC_LITERAL(0.0); }
static void board_set_wheels(asmc_real left, asmc_real right)
{
    /* differential drive without slip: v = R (wL + wR) / 2, omega = R (wR - wL) / b */
    board_v = board_radius * (left + right) / 2;
    board_omega = board_radius * (right - left) / board_track;
}
static void board_report(unsigned tick, const asmc_pose *pose, const asmc_reference *ref, int code)
{
    if (tick % (2 * RATE_HZ) == 0 || code != ASMC_OK) {
        printf("t=%5.2f s  position error %.4f m  code %d\n", (double)tick / RATE_HZ,
               hypot((double)(ref->x - pose->x), (double)(ref->y - pose->y)), code);
    }
}
#endif
/* ---- end of board layer -------------------------------------------------------------- */

static void reference_at(asmc_real t, asmc_reference *ref)
{
    const asmc_real phase = CIRCLE_RATE * t;
    ref->x = CIRCLE_RADIUS * EX_SIN(phase);
    ref->y = CIRCLE_RADIUS * EX_COS(phase);
    ref->theta = -phase;                      /* heading of (cos wt, -sin wt) */
    ref->v = CIRCLE_RADIUS * CIRCLE_RATE;
    ref->omega = -CIRCLE_RATE;
}

int main(void)
{
    static const asmc_gains gains = ASMC_TUNED_GAINS;
    const asmc_vehicle vehicle = {ASMC_LITERAL(0.3), ASMC_LITERAL(1.0), ASMC_LITERAL(2.5)};
    unsigned tick = 0;

    while (board_wait_tick()) {
        asmc_pose pose;
        asmc_reference ref;
        asmc_command cmd;
        asmc_wheel_command wheels;
        int code;

        board_read_pose(&pose);
        reference_at((asmc_real)tick / RATE_HZ, &ref);
        code = asmc_control(&gains, &pose, &ref, board_slip_estimate(), &cmd);
        if (code == ASMC_OK) {
            /* estimated longitudinal slip of each wheel (0 here) */
            code = asmc_wheel_speeds(&vehicle, &cmd, ASMC_LITERAL(0.0), ASMC_LITERAL(0.0), &wheels);
        }
        if (code == ASMC_OK) {
            board_set_wheels(wheels.left, wheels.right);
        } else {
            board_set_wheels(ASMC_LITERAL(0.0), ASMC_LITERAL(0.0)); /* every error: stop */
        }
        board_report(tick, &pose, &ref, code);
        ++tick;
    }
    return 0;
}
