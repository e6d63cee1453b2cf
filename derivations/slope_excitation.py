"""Which coefficients of `derivations.slope_model` a path excites: the information matrix over a path.

Each period of a path at the reference (v, omega, heading) on a plane gives three rows, one per
block, of the linear measurement the estimator uses (`derivations.slope_estimator`):

* lateral velocity: phi_lat(g_x, g_y, v, omega) . (sigma_0, a_s, a_g, a_c, a_x, a_w, a_cc), noise s_lat;
* yaw rate: (1 - i) d phi_trk(g_y, omega) . (k_0, k_y, k_w, k_yw), d the wheels' geometric yaw rate
  under the prior (d = omega / ((1 - i) kappa)), noise s_yaw;
* forward speed: -s phi_lon(g_x) . (i_0, i_x), s the wheel surface speed, noise s_fwd.

With the prior covariance P0 = diag(std^2) the posterior of a block is P = (P0^-1 + sum phi phi^T /
s^2)^-1 (`posterior`); sqrt(P_jj / P0_jj) << 1 means coefficient j is seen, 1 that the path says
nothing about it. Directions matter as much as coefficients: at a constant speed on a contour line
-sigma_0 v, a_s g_y v and a_g g_y c(v) are one constant lateral velocity, so the path fixes their sum
and none alone; `excitation` also counts the eigen-directions whose std falls below a tenth of the
prior's (in prior-scaled coordinates).

`paths` builds the report's paths (the physics scenarios': 1 m/s contour line, 5 m circle at
0.2 rad/s, 10 m x 5 m figure-eight at 0.2 rad/s) from their curves' SymPy expressions.
"""
import math
from functools import cache

import numpy as np
import sympy as sp

from .slope_model import (
    COEFFICIENT_NAMES,
    LATERAL,
    LONGITUDINAL,
    TRACK,
    g_x,
    g_y,
    lateral_regressor,
    longitudinal_regressor,
    plane_gravity_numeric,
    track_regressor,
)
from .symbols import omega_p, v_p

NOISE = (5e-3, 5e-3, 10e-3)
"""Per-period noise of the lateral velocity (m/s), yaw rate (rad/s) and forward speed (m/s)."""
tau = sp.Symbol("t", real=True)


@cache
def _regressors():
    args = (g_x, g_y, v_p, omega_p, sp.Symbol("v_0", positive=True))
    lat = sp.lambdify(args, lateral_regressor(g_x, g_y, v_p, omega_p, args[-1]), "numpy")
    trk = sp.lambdify((g_y, omega_p), track_regressor(), "numpy")
    lon = sp.lambdify((g_x,), longitudinal_regressor(), "numpy")
    return lat, trk, lon


def _rows(f, *args):
    n = np.broadcast(*args).shape
    return np.stack([np.broadcast_to(np.asarray(r, dtype=float), n) for r in f(*args)], axis=-1)


def curve_rates(x, y):
    """(heading, v, omega) expressions of a planar curve (x(t), y(t)) traversed forward."""
    dx, dy = sp.diff(x, tau), sp.diff(y, tau)
    turn = (dx * sp.diff(dy, tau) - dy * sp.diff(dx, tau)) / (dx ** 2 + dy ** 2)
    return sp.atan2(dy, dx), sp.sqrt(dx ** 2 + dy ** 2), turn


def paths(duration=35.0, rate=100.0):
    """{name: (t, heading, v, omega, slope rad, downhill rad)} of the report's paths (downhill -Y)."""
    t = np.arange(int(duration * rate)) / rate
    down = -math.pi / 2
    out = {}
    for name, slope in (("contour line 10°", 10.0), ("contour line 15°", 15.0)):
        out[name] = (t, np.zeros_like(t), np.ones_like(t), np.zeros_like(t), math.radians(slope), down)
    circle = (5 * sp.sin(sp.Rational(1, 5) * tau), 5 * sp.cos(sp.Rational(1, 5) * tau))  # 1 m/s, clockwise
    eight = (5 * sp.sin(sp.Rational(1, 5) * tau), sp.Rational(5, 2) * sp.sin(sp.Rational(2, 5) * tau))
    for name, curve, slope in (("flat 5 m circle", circle, 0.0), ("10° 5 m circle", circle, 10.0),
                               ("15° 5 m circle", circle, 15.0), ("10° figure-eight", eight, 10.0)):
        th, v, w = (np.broadcast_to(np.asarray(f(t), dtype=float), t.shape)
                    for f in (sp.lambdify(tau, e, "numpy") for e in curve_rates(*curve)))
        out[name] = (t, np.unwrap(th), v, w, math.radians(slope), down)
    return out


def information_rows(heading, v, omega, slope, downhill, prior, v0=0.05):
    """{block: (rows (n, m), noise std)} of a path: the measurement rows of `derivations.slope_estimator`."""
    lat, trk, lon = _regressors()
    gx, gy, _ = (np.asarray(e, dtype=float) for e in plane_gravity_numeric()(slope, downhill, heading))
    gx, gy = np.broadcast_to(gx, np.shape(heading)), np.broadcast_to(gy, np.shape(heading))
    p = dict(zip(COEFFICIENT_NAMES, prior))
    i = p["i_0"] + p["i_x"] * gx
    phi_k = _rows(trk, gy, omega)
    kappa = phi_k @ np.array([p[str(c)] for c in TRACK])
    d = omega / ((1 - i) * kappa)
    return {"lateral": (_rows(lat, gx, gy, v, omega, v0), NOISE[0]),
            "track": ((1 - i)[:, None] * d[:, None] * phi_k, NOISE[1]),
            "longitudinal": (-(v / (1 - i))[:, None] * _rows(lon, gx), NOISE[2])}


def posterior(rows, noise, prior_std):
    """Posterior covariance (P0^-1 + rows^T rows / noise^2)^-1 of one block (prior std > 0)."""
    info = np.diag(1 / np.asarray(prior_std, dtype=float) ** 2) + rows.T @ rows / noise ** 2
    return np.linalg.inv(info)


def excitation(path, prior, prior_std):
    """({coefficient: posterior std / prior std, None if held}, {block: excited directions}) of one path.

    A coefficient with prior std 0 is held at its prior: left out of its block.
    """
    t, heading, v, omega, slope, downhill = path
    ratios, directions = {}, {}
    std = dict(zip(COEFFICIENT_NAMES, prior_std))
    for block, (rows, noise) in information_rows(heading, v, omega, slope, downhill, prior).items():
        names = [str(c) for c in {"lateral": LATERAL, "track": TRACK, "longitudinal": LONGITUDINAL}[block]]
        free = [j for j, k in enumerate(names) if std[k] > 0]
        s0 = np.array([std[names[j]] for j in free])
        P = posterior(rows[:, free], noise, s0)
        ratios.update({k: None for k in names})
        ratios.update({names[j]: float(math.sqrt(P[m, m]) / s0[m]) for m, j in enumerate(free)})
        directions[block] = (int(np.sum(np.linalg.eigvalsh(P / np.outer(s0, s0)) < 0.01)), len(free))
    return ratios, directions


def excitation_table(prior, prior_std, duration=35.0):
    """Markdown lines: the posterior/prior std ratio of every coefficient on each path, and the
    number of excited directions per block."""
    head = "| path | " + " | ".join(COEFFICIENT_NAMES) + " | excited directions (lat/trk/lon) |"
    L = [head, "|---" * (len(COEFFICIENT_NAMES) + 2) + "|"]
    for name, path in paths(duration).items():
        ratios, dirs = excitation(path, prior, prior_std)
        cells = ["held" if r is None else f"**{r:.2f}**" if r < 0.1 else f"{r:.2f}"
                 for r in (ratios[k] for k in COEFFICIENT_NAMES)]
        L.append(f"| {name} | " + " | ".join(cells) + " | "
                 + ", ".join(f"{dirs[b][0]}/{dirs[b][1]}" for b in ("lateral", "track", "longitudinal")) + " |")
    return L
