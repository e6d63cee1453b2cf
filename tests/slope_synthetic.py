"""Synthetic data from the slope model for the estimator tests: a robot on a tilted plane driven by
feed-forward wheels (the true model inverted at the reference) plus optional feedback on the noisy
measured pose, each period integrated exactly with (v, v_y, omega) held (the model's discretisation).

The truth uses the estimator's own track regressor (kappa at the reference's |omega_d|), so at the
true coefficients every residual of the estimator is zero on noise-free data.
"""
import math

import numpy as np
import sympy as sp

from derivations import slope_estimator_numeric as sn
from derivations import slope_model as m
from derivations.slip_model import CREEP_V0
from derivations.symbols import omega_p, v_p

R, B = 0.3, 1.0


_LAT = sp.lambdify((m.g_x, m.g_y, v_p, omega_p, m.v_0), m.lateral_regressor(m.g_x, m.g_y, v_p, omega_p, m.v_0),
                   "numpy")
_TRK = sp.lambdify((m.g_y, omega_p), m.track_regressor(), "numpy")


def _dot(f, coef, *args):
    rows = np.broadcast_arrays(*(np.asarray(r, dtype=float) for r in f(*args)))
    return sum(r * c for r, c in zip(rows, coef.T))


def reference(t, speed_swing=0.4):
    """(v_d, omega_d) of an exciting path: turns both ways, speed between 1 -/+ speed_swing m/s."""
    return 1.0 + speed_swing * np.sin(0.31 * t), 0.45 * np.sin(0.23 * t) + 0.25 * np.sin(0.71 * t + 1.0)


def simulate(truth, params, seconds, dt=0.01, pose_noise=0.0, heading_noise=0.0, heading_gain=0.0,
             speed_gain=0.0, seed=0, slope_deg=10.0, downhill_deg=-90.0, spin=None, n=1):
    """Run ``n`` estimators (parameter set ``params``: one or a sequence) on the synthetic robot.

    ``truth``: (n, 13) or (13,) true coefficients; ``pose_noise``, ``heading_noise``: std (m, rad),
    one or one per run; ``spin(t) -> share`` of the wheel speed the body loses (wheelspin) at time t.
    Returns (state, log): log holds per period the estimator's flags, its estimate (5, n), and the
    inputs it was given: the measured pose (n, 3), the gravity (n, 3), the wheels held (n, 2) and the
    reference (n, 2).
    """
    truth = np.broadcast_to(np.asarray(truth, dtype=float), (n, 13))
    rng = np.random.default_rng(seed)
    scale = np.stack([np.broadcast_to(np.asarray(x, dtype=float), (n,)) for x in (pose_noise, pose_noise,
                                                                                  heading_noise)], axis=1)
    slope, down = math.radians(slope_deg), math.radians(downhill_deg)
    code, state = sn.estimator_init(params, (R, B), n)
    assert np.all(code == 0)
    pose = np.zeros((n, 3))
    ref_pose = np.zeros((n, 3))
    wheels = np.zeros((n, 2))
    lat, trk, lon = truth[:, :7], truth[:, 7:11], truth[:, 11:]
    log = {"flags": [], "estimate": [], "pose": [], "gravity": [], "wheels": [], "reference": []}
    for k in range(int(seconds / dt)):
        t = k * dt
        v_d, w_d = (np.full(n, x) for x in reference(t))
        g = np.stack(np.broadcast_arrays(*m.plane_gravity_numeric()(slope, down, pose[:, 2])), axis=1)
        meas = pose + rng.normal(0.0, 1.0, (n, 3)) * scale
        code, state, est, flags = sn.estimator_update(state, meas, g, wheels, np.stack([v_d, w_d], axis=1), dt,
                                                      params, (R, B))
        assert np.all(code == 0)
        log["flags"].append(flags)
        log["estimate"].append(np.array(est))
        log["pose"].append(meas)
        log["gravity"].append(g)
        log["wheels"].append(wheels)
        log["reference"].append(np.stack([v_d, w_d], axis=1))
        # wheels: the true model inverted at the reference, plus feedback on the measured pose
        i = lon[:, 0] + lon[:, 1] * g[:, 0]
        kappa = np.clip(_dot(_TRK, trk, g[:, 1], w_d), 0.2, 2.0)
        err = ref_pose - meas
        along = np.cos(meas[:, 2]) * err[:, 0] + np.sin(meas[:, 2]) * err[:, 1]
        w_cmd = w_d + heading_gain * np.arctan2(np.sin(err[:, 2]), np.cos(err[:, 2]))
        s_cmd = (v_d + speed_gain * along) / (1 - i)
        d_cmd = w_cmd / ((1 - i) * kappa)
        wheels = np.stack([s_cmd - d_cmd * B / 2, s_cmd + d_cmd * B / 2], axis=1) / R
        # the plant over [t, t + dt]: the model at the period's start values, held
        s = R * wheels.sum(axis=1) / 2 * (1.0 if spin is None else 1 - spin(t))
        d = R * (wheels[:, 1] - wheels[:, 0]) / B
        v, w = s * (1 - i), (1 - i) * kappa * d
        vy = _dot(_LAT, lat, g[:, 0], g[:, 1], v, w, CREEP_V0)
        half = w * dt / 2
        S = np.where(np.abs(half) < 1e-8, 1.0, np.sin(half) / np.where(half == 0, 1, half))
        mid = pose[:, 2] + half
        pose = pose + np.stack([dt * S * (v * np.cos(mid) - vy * np.sin(mid)),
                                dt * S * (v * np.sin(mid) + vy * np.cos(mid)), w * dt], axis=1)
        ref_pose = ref_pose + np.stack([v_d * np.cos(ref_pose[:, 2]) * dt, v_d * np.sin(ref_pose[:, 2]) * dt,
                                        w_d * dt], axis=1)
    return state, log
