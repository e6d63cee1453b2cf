/* Closed-loop example in C (test code): asmc_slip_model_evaluate + asmc_control +
 * asmc_wheel_speeds at the controller rate, the plant stepped exactly as verify/sim/plant.py does
 * it -- zero-order-hold wheel speeds, classical RK4 with `substeps` equal substeps of the slip
 * model's plant (Eq. 8 with the true i_L, i_R and effective track chi b_w, then Eq. 11 with the true
 * sigma and its heading and speed terms). Each substep is asmc_plant_substep and the IMU's gravity
 * asmc_plant_gravity, which CasADi generates from the simulator's own builders and integrator
 * (verify/c/closed_loop.py), so no model or integrator is typed here.
 *
 * The scenario's time tables come on stdin (what a robot would get from its sensors and
 * planner): all doubles,
 *   n_steps, substeps, period, gains[7], vehicle[3] (R_c, b_w, limit), pose0[3],
 *   plane[2] (slope, downhill azimuth, rad), slip_model[13] (the controller's fixed model; its
 *   sigma_0 is replaced each period by the estimate table's sigma), plant_model[6] (true chi,
 *   sigma_cos, sigma_sin, creep_cos, creep_sin, creep_v0),
 *   reference[(n_steps+1)*5], estimate[(n_steps+1)*3] (sigma_0, i_L, i_R),
 *   noise[(n_steps+1)*3], true_slip[n_steps*(2*substeps+1)*3] (sigma_0, i_L, i_R at the RK4 nodes
 *   t_k + j h/2, j = 0..2*substeps; substep j uses nodes 2j, 2j+1, 2j+2).
 * Output on stdout, per controller tick k = 0..n_steps, 11 doubles:
 *   x, y, theta (true pose at t_k), v, omega (command), w_left, w_right (applied), code (law),
 *   sigma, track_scale (the slip model's output), code (slip model). */
#include <stdio.h>
#include <stdlib.h>

#include "antislip_smc.h"
#include "asmc_plant.h"

#define OUT_COLS 11

/* One RK4 substep of width h from the node triple (start, middle, end) of true slip. */
static void substep(double *pose, double wl, double wr, const double *nodes, const double *veh,
                    const double *plant_model, double h)
{
    double wheels[2], next[3];
    const double *arg[asmc_plant_substep_SZ_ARG];
    double *res[asmc_plant_substep_SZ_RES];
    wheels[0] = wl; wheels[1] = wr;
    arg[0] = pose; arg[1] = wheels; arg[2] = nodes; arg[3] = veh; arg[4] = plant_model; arg[5] = &h;
    res[0] = next;
    (void)asmc_plant_substep(arg, res, NULL, NULL, 0);
    pose[0] = next[0]; pose[1] = next[1]; pose[2] = next[2];
}

/* The IMU: unit gravity in the body frame on the plane, at the (measured) heading. */
static void gravity(const double *plane, double heading, double *g)
{
    const double *arg[asmc_plant_gravity_SZ_ARG];
    double *res[asmc_plant_gravity_SZ_RES];
    arg[0] = plane; arg[1] = &heading;
    res[0] = g;
    (void)asmc_plant_gravity(arg, res, NULL, NULL, 0);
}

static int read_all(double *dst, size_t n)
{
    return fread(dst, sizeof(double), n, stdin) == n;
}

int main(void)
{
    double head[3], gains[7], veh[3], pose[3], plane[2], plant_model[6];
    double *ref, *est, *noise, *slip, *out;
    long n, sub, k, j;
    double period, h;
    int ok;
    asmc_gains g;
    asmc_vehicle vehicle;
    asmc_slip_model model;

    if (!read_all(head, 3) || !read_all(gains, 7) || !read_all(veh, 3) || !read_all(pose, 3)
        || !read_all(plane, 2) || !read_all(model.coefficients, ASMC_SLIP_MODEL_COEFFICIENTS)
        || !read_all(plant_model, 6)) {
        fprintf(stderr, "closed_loop: short header\n");
        return 1;
    }
    n = (long)head[0];
    sub = (long)head[1];
    period = head[2];
    h = period / (double)sub;
    ref = malloc(sizeof(double) * (size_t)((n + 1) * 5));
    est = malloc(sizeof(double) * (size_t)((n + 1) * 3));
    noise = malloc(sizeof(double) * (size_t)((n + 1) * 3));
    slip = malloc(sizeof(double) * (size_t)(n * (2 * sub + 1) * 3 + 1));
    out = malloc(sizeof(double) * (size_t)((n + 1) * OUT_COLS));
    ok = ref && est && noise && slip && out && read_all(ref, (size_t)((n + 1) * 5))
         && read_all(est, (size_t)((n + 1) * 3)) && read_all(noise, (size_t)((n + 1) * 3))
         && read_all(slip, (size_t)(n * (2 * sub + 1) * 3));
    if (!ok) {
        fprintf(stderr, "closed_loop: short input\n");
        return 1;
    }
    g.xi1 = gains[0]; g.xi2 = gains[1]; g.k1 = gains[2]; g.k2 = gains[3];
    g.alpha = gains[4]; g.beta = gains[5]; g.c = gains[6];
    vehicle.wheel_radius = veh[0]; vehicle.track_width = veh[1]; vehicle.wheel_speed_limit = veh[2];

    for (k = 0; k <= n; ++k) {
        asmc_pose meas;
        asmc_reference r;
        asmc_command cmd;
        asmc_wheel_command w;
        asmc_slip_estimate s;
        asmc_vehicle effective = vehicle;
        double imu[3];
        const double *rk = ref + 5 * k, *ek = est + 3 * k, *nk = noise + 3 * k;
        int code, slip_code;
        meas.x = pose[0] + nk[0]; meas.y = pose[1] + nk[1]; meas.theta = pose[2] + nk[2];
        r.x = rk[0]; r.y = rk[1]; r.theta = rk[2]; r.v = rk[3]; r.omega = rk[4];
        /* Each period: the slip model at the IMU's gravity and the reference speeds. */
        gravity(plane, meas.theta, imu);
        model.coefficients[ASMC_SLIP_SIGMA_0] = ek[0];
        slip_code = asmc_slip_model_evaluate(&model, imu, r.v, r.omega, &s);
        if (slip_code != ASMC_OK) {                                /* no model: the paper's */
            s.sigma = ek[0];
            s.track_scale = 1.0;
        }
        effective.track_width = vehicle.track_width * s.track_scale;
        code = asmc_control(&g, &meas, &r, s.sigma, &cmd);        /* error: cmd = {0, 0} */
        if (asmc_wheel_speeds(&effective, &cmd, ek[1], ek[2], &w) != ASMC_OK) {
            w.left = 0.0;                                          /* hold a zero command */
            w.right = 0.0;
        }
        out[OUT_COLS * k + 0] = pose[0]; out[OUT_COLS * k + 1] = pose[1]; out[OUT_COLS * k + 2] = pose[2];
        out[OUT_COLS * k + 3] = cmd.v; out[OUT_COLS * k + 4] = cmd.omega;
        out[OUT_COLS * k + 5] = w.left; out[OUT_COLS * k + 6] = w.right; out[OUT_COLS * k + 7] = (double)code;
        out[OUT_COLS * k + 8] = s.sigma; out[OUT_COLS * k + 9] = s.track_scale;
        out[OUT_COLS * k + 10] = (double)slip_code;
        if (k == n) {
            break;
        }
        for (j = 0; j < sub; ++j) {
            substep(pose, w.left, w.right, slip + 3 * ((2 * sub + 1) * k + 2 * j), veh, plant_model, h);
        }
    }
    ok = fwrite(out, sizeof(double), (size_t)((n + 1) * OUT_COLS), stdout) == (size_t)((n + 1) * OUT_COLS);
    free(ref); free(est); free(noise); free(slip); free(out);
    return ok ? 0 : 1;
}
