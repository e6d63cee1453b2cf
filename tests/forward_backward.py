"""The classic forward-backward integration of the speed plan's point-mass limits, written from
the model as `verify.sim.speed_plan`'s docstring states it and never imported from it: the independent
check of its optimality (tests/test_speed_plan.py) and the baseline of its benchmark
(verify/bench/speed_plan.py).

The pass runs on any sampling of the path (non-uniform ds): forward it accelerates at the largest
tangential acceleration the friction circle (with gravity) and the drive leave at the point,
backward it brakes at the largest deceleration, and it keeps the smaller speed, under the
pointwise cap of the wheel, rollover, lateral-friction and nominal-speed limits.
"""
import math

import numpy as np

G = 9.81


def dense_path(scenario, samples=50_001):
    """(ds, theta, kappa, v_nom) of the scenario's reference sampled densely in time (chord lengths)."""
    traj = scenario.trajectory
    duration = scenario.duration
    if hasattr(traj, "inner"):  # a soft start: the same stretch of path at the inner trajectory's speed
        duration = float(traj.warp(np.array(duration))[0])
        traj = traj.inner
    ref = traj.reference(np.linspace(0.0, duration, samples))
    ds = np.hypot(np.diff(ref[:, 0]), np.diff(ref[:, 1]))
    return ds, ref[:, 2], ref[:, 4] / ref[:, 3], ref[:, 3]


def forward_backward(ds, theta, kappa, v_nom, vehicle, ground, start_speed, eta=0.7, ltr_max=0.6, accel=math.inf,
                     chi=1.0, wheel_use=1.0, accel_per_speed=0.0):
    """Speeds (m/s) at the points of the forward-backward pass (``start_speed`` None: free); the drive
    limit accel + accel_per_speed v at the slower end of each step."""
    phi, psi = math.radians(ground.slope_deg), math.radians(ground.downhill_deg)
    gx, gy = G * math.sin(phi) * math.cos(psi), G * math.sin(phi) * math.sin(psi)
    g_t = gx * np.cos(theta) + gy * np.sin(theta)  # gravity along the tangent
    g_n = -gx * np.sin(theta) + gy * np.cos(theta)  # ... and along the left normal
    F = eta * ground.friction * G * math.cos(phi)
    L = ltr_max * vehicle.track_width / (2 * vehicle.com_height) * G * math.cos(phi)
    k = np.abs(kappa)
    with np.errstate(divide="ignore"):
        lateral_cap = np.where(k > 0, (np.minimum(F, L) + np.sign(kappa) * g_n) / k, np.inf)
    wheel = wheel_use * vehicle.wheel_speed_limit / (1 + k * chi * vehicle.track_width / 2)
    cap = np.minimum.reduce([v_nom ** 2, wheel ** 2, lateral_cap])

    def room(i, b):  # how much of the friction circle the lateral force leaves at point i
        return math.sqrt(max(F * F - (b * kappa[i] - g_n[i]) ** 2, 0.0))

    b = cap.copy()
    b[0] = cap[0] if start_speed is None else start_speed ** 2
    for i in range(len(ds)):  # forward: the largest acceleration
        up = min(g_t[i] + room(i, b[i]), accel + accel_per_speed * math.sqrt(b[i]))
        b[i + 1] = min(cap[i + 1], b[i] + 2 * ds[i] * up)
    for i in range(len(ds) - 1, -1, -1):  # backward: the largest deceleration
        down = min(room(i + 1, b[i + 1]) - g_t[i + 1], accel + accel_per_speed * math.sqrt(b[i + 1]))
        b[i] = min(b[i], b[i + 1] + 2 * ds[i] * down)
    return np.sqrt(np.maximum(b, 0.0))


def forward_backward_time(ds, theta, kappa, v_nom, vehicle, ground, start_speed, **limits):
    """Traversal time (s) of the forward-backward pass: sum of 2 ds / (v_i + v_i+1)."""
    v = forward_backward(ds, theta, kappa, v_nom, vehicle, ground, start_speed, **limits)
    return float(np.sum(2 * ds / (v[:-1] + v[1:])))
