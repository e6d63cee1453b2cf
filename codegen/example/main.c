/* Minimal firmware-style control loop around the generated tracker (codegen/generated/).
 *
 * Every controller period: read the pose, evaluate the reference, update the online slip
 * estimate with asmc_estimator_update (the pose now, the wheel speeds applied during the period
 * that just ended), compute the command with asmc_control and the estimated sigma, turn it into
 * wheel speeds with asmc_wheel_speeds and the estimated i_left, i_right, drive the wheels; on
 * any error code of the law, stop. The board layer (board_*) is the only part to replace with
 * your HAL.
 *
 * Host build (Makefile target `host`): a toy board with perfect wheels and a constant 5 deg
 * lateral slip the controller is not told (Eq. 11 integrated exactly over each period), so the
 * loop runs on a PC and prints the tracking error and the slip estimate; the verified closed
 * loop is verify/c/sil.py. Cortex-M4F build (target `m4`): board stubs over memory you would
 * map to your hardware. */
#include <math.h>

#include "antislip_smc.h"
#include "antislip_smc_gains.h"
#include "asmc_estimator.h"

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
static void board_set_wheels(asmc_real left, asmc_real right)
{
    board_wheels_out[0] = left;
    board_wheels_out[1] = right;
}
static void board_report(unsigned tick, const asmc_pose *pose, const asmc_reference *ref,
                         const asmc_slip_estimate *slip, int code, int estimator_code)
{
    (void)tick; (void)pose; (void)ref; (void)slip; (void)code; (void)estimator_code;
}
#else
#include <stdio.h>
/* Toy board for the host: the wheels move the robot as commanded, plus a lateral slip
 * sigma = tan 5 deg (Eq. 11: X' = v (cos th + sigma sin th), Y' = v (sin th - sigma cos th)),
 * integrated exactly over the period with the wheel speeds held. */
static asmc_pose board_state = {ASMC_LITERAL(0.5), ASMC_LITERAL(0.5), ASMC_LITERAL(0.785398)};
static asmc_real board_v, board_omega;
static const asmc_real board_radius = ASMC_LITERAL(0.3), board_track = ASMC_LITERAL(1.0);
static const asmc_real board_sigma = ASMC_LITERAL(0.0874887); /* tan 5 deg, unknown to the controller */
static unsigned board_ticks;

static int board_wait_tick(void)
{
    const asmc_real dt = ASMC_LITERAL(1.0) / RATE_HZ;
    const asmc_real half = board_omega * dt / 2;
    const asmc_real mid = board_state.theta + half;
    /* chord factor sin(half) / half of the arc driven with v, omega held */
    const asmc_real chord = fabs((double)half) < 1e-6 ? ASMC_LITERAL(1.0) : EX_SIN(half) / half;
    board_state.x += board_v * dt * chord * (EX_COS(mid) + board_sigma * EX_SIN(mid));
    board_state.y += board_v * dt * chord * (EX_SIN(mid) - board_sigma * EX_COS(mid));
    board_state.theta += 2 * half;
    return board_ticks++ < 20 * RATE_HZ; /* 20 s */
}
static void board_read_pose(asmc_pose *pose) { *pose = board_state; }
static void board_set_wheels(asmc_real left, asmc_real right)
{
    /* differential drive without longitudinal slip: v = R (wL + wR) / 2, omega = R (wR - wL) / b */
    board_v = board_radius * (left + right) / 2;
    board_omega = board_radius * (right - left) / board_track;
}
static void board_report(unsigned tick, const asmc_pose *pose, const asmc_reference *ref,
                         const asmc_slip_estimate *slip, int code, int estimator_code)
{
    if (tick % (2 * RATE_HZ) == 0 || code != ASMC_OK || estimator_code != ASMC_OK) {
        printf("t=%5.2f s  position error %.4f m  code %d  sigma_hat %.5f (true %.5f)  estimator code %d\n",
               (double)tick / RATE_HZ, hypot((double)(ref->x - pose->x), (double)(ref->y - pose->y)), code,
               (double)slip->sigma, (double)board_sigma, estimator_code);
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
    static const asmc_estimator_params est_params = ASMC_TUNED_ESTIMATOR_PARAMS;
    const asmc_vehicle vehicle = {ASMC_LITERAL(0.3), ASMC_LITERAL(1.0), ASMC_LITERAL(2.5)};
    const asmc_real dt = ASMC_LITERAL(1.0) / RATE_HZ;
    asmc_estimator est; /* caller-allocated estimator state */
    asmc_wheel_command applied = {ASMC_LITERAL(0.0), ASMC_LITERAL(0.0), ASMC_LITERAL(1.0)};
    unsigned tick = 0;

    if (asmc_estimator_init(&est, &est_params, &vehicle) != ASMC_OK) {
        board_set_wheels(ASMC_LITERAL(0.0), ASMC_LITERAL(0.0)); /* a configuration error: never move */
        return 1;
    }
    while (board_wait_tick()) {
        asmc_pose pose;
        asmc_reference ref;
        asmc_slip_estimate slip;
        asmc_command cmd;
        asmc_wheel_command wheels;
        int code, estimator_code;

        board_read_pose(&pose);
        reference_at((asmc_real)tick / RATE_HZ, &ref);
        /* 1. the slip estimate from the pose now and the wheels applied during the last period
         *    (on an error it is the last good estimate and the state is unchanged) */
        estimator_code = asmc_estimator_update(&est, &pose, &applied, dt, &slip);
        /* 2. the law with the estimated lateral slip, 3. wheel speeds with the longitudinal one */
        code = asmc_control(&gains, &pose, &ref, slip.sigma, &cmd);
        if (code == ASMC_OK) {
            code = asmc_wheel_speeds(&vehicle, &cmd, slip.i_left, slip.i_right, &wheels);
        }
        if (code == ASMC_OK) {
            applied = wheels;
        } else {
            applied.left = applied.right = ASMC_LITERAL(0.0); /* every error of the law: stop */
        }
        board_set_wheels(applied.left, applied.right); /* what the estimator is told next period */
        board_report(tick, &pose, &ref, &slip, code, estimator_code);
        ++tick;
    }
    return 0;
}
