"""A reference that follows a speed-plan table (``t, s, x, y, theta, v, omega``, one row per path
point; `tuning.speed_plan` writes it): the interface of the trajectories of
`verify.sim.trajectories` (``reference``, ``derivatives``, ``params``; no start ramp), so
`verify.sim.simulate` and the physics plant run it unchanged. It is not one of the scenario
file's ``[trajectory]`` kinds yet (a `Scenario` validates its trajectory against them): until
``trajectory.speed_plan`` is wired, put it in with ``scenario.model_copy(update={"trajectory": ref})``.

Kinematically consistent by construction, integrated from the plan's v and omega: between rows
k and k+1 the speed changes at a constant rate, v(t) = v_k + (v_k+1 - v_k)(t - t_k)/(t_k+1 - t_k),
so the distance along the segment is sigma(t) = int v dt (ds_k = (v_k + v_k+1)(t_k+1 - t_k)/2 in
all). The heading along the segment is the cubic Hermite theta(sigma) through the rows' headings
with the rows' curvatures kappa_k = omega_k / v_k as its slopes (the neighbouring segment's
(theta_k+1 - theta_k) / ds where v_k = 0), omega = theta'(sigma) v, and X, Y are the integrals of
v cos(theta), v sin(theta) from the first row's pose (`GAUSS_NODES`-point Gauss-Legendre on each
stretch: exact to rounding for this heading). The heading meets every row; the table's s must
follow from t and v (to 1e-6 m) and its x, y must lie within `POSITION_TOL` of the integrated
pose, or the file is refused with the line that does not. A segment with ds = 0 (standing)
turns on the spot at the rate its two headings imply. After the last row the reference goes on
at the last speed and curvature (a line or an arc).

Examples
--------
>>> t = np.array([0.0, 1.0, 2.0]); v = np.array([0.0, 1.0, 1.0])     # start from rest, then 1 m/s
>>> s = np.array([0.0, 0.5, 1.5]); z = 0 * t
>>> ref = PlannedReference({"t": t, "s": s, "x": s, "y": z, "theta": z, "v": v, "omega": z})
>>> np.round(ref.reference(np.array([0.5, 1.5, 3.0])), 4).tolist()
[[0.125, 0.0, 0.0, 0.5, 0.0], [1.0, 0.0, 0.0, 1.0, 0.0], [2.5, 0.0, 0.0, 1.0, 0.0]]
"""
import hashlib
from pathlib import Path

import numpy as np

from common.errors import UserError
from common.files import read_csv_columns

PLAN_COLUMNS = ("t", "s", "x", "y", "theta", "v", "omega")
"""The columns of a speed-plan table, in file order (s, m, m, m, rad, m/s, rad/s)."""
POSITION_TOL = 0.01
"""Largest distance (m) between a row's x, y and the pose integrated from the first row."""
GAUSS_NODES = 6
"""Gauss-Legendre nodes of the position integral on each stretch of a segment."""
SPOT = 1e-12
"""A segment shorter than this (m) stands: it turns on the spot."""


def _refuse(where, bad, column, what):
    """`UserError` naming the first table row (file line: header = line 1) where ``bad`` holds."""
    idx = np.flatnonzero(bad)
    if idx.size:
        raise UserError(f"{where}: line {idx[0] + 2}, column {column}: {what}")


class PlannedReference:
    """The reference of a speed-plan table (module docstring); ``table`` maps `PLAN_COLUMNS` to arrays.

    ``source`` (the file it came from) and ``path_params`` (the scenario table of the planned
    path) make `params`; ``where`` names the table in error messages.
    """

    kind = "planned"
    start_accel = None  # no start ramp: the plan starts at its own v_0
    closed = True  # defined for every t (after the last row it goes on at the last speed and curvature)

    def __init__(self, table, source=None, path_params=None, where="speed plan"):
        cols = {k: np.asarray(table[k], dtype=float) for k in PLAN_COLUMNS}
        t, v, theta, omega = cols["t"], cols["v"], cols["theta"], cols["omega"]
        if t.ndim != 1 or t.size < 2 or any(c.shape != t.shape for c in cols.values()):
            raise UserError(f"{where}: expected columns {', '.join(PLAN_COLUMNS)} of equal length >= 2")
        if not all(np.all(np.isfinite(c)) for c in cols.values()):
            raise UserError(f"{where}: every value must be finite")
        if t[0] != 0.0:
            raise UserError(f"{where}: line 2, column t: the table must start at t = 0, got {t[0]:g}")
        _refuse(where, np.concatenate([[False], np.diff(t) <= 0]), "t", "time not strictly increasing")
        _refuse(where, v < 0, "v", "negative speed")
        self.source, self.path_params, self.table = source, path_params, cols
        self.end_time = float(t[-1])
        dt = np.diff(t)
        ds = (v[:-1] + v[1:]) / 2 * dt
        s = np.concatenate([[0.0], np.cumsum(ds)])
        _refuse(where, np.abs(s - cols["s"] + cols["s"][0]) > 1e-6 * (1 + np.abs(s)), "s",
                "s does not follow from t and v (constant acceleration between rows)")
        spot = ds <= SPOT
        with np.errstate(divide="ignore", invalid="ignore"):
            chord = np.where(spot, np.nan, np.diff(theta) / ds)  # mean curvature of each moving segment
            kappa = omega / v
        # where v = 0 a row's curvature is its moving neighbour's mean curvature (0 if it has none)
        after, before = np.append(chord, np.nan), np.insert(chord, 0, np.nan)
        fallback = np.where(np.isfinite(after), after, np.where(np.isfinite(before), before, 0.0))
        kappa = np.where(v > 0, kappa, fallback)
        # one segment per row: rows 0 .. n-2 up to the next row; the last row on at its speed and curvature
        self._t, self._v, self._theta = t, v, theta
        self._a = np.append(np.diff(v) / dt, 0.0)
        self._ds = np.append(np.where(spot, 0.0, ds), np.inf)
        self._kappa0, self._kappa1 = kappa, np.append(kappa[1:], kappa[-1])
        self._theta1 = np.append(theta[1:], np.nan)  # unused on the last segment (an arc)
        self._spin = np.append(np.where(spot, np.diff(theta) / dt, 0.0), 0.0)
        self._x, self._y = np.full_like(t, cols["x"][0]), np.full_like(t, cols["y"][0])
        k = np.arange(t.size - 1)
        dx, dy = self._displacement(k, ds)
        self._x[1:] += np.cumsum(dx)
        self._y[1:] += np.cumsum(dy)
        _refuse(where, np.hypot(self._x - cols["x"], self._y - cols["y"]) > POSITION_TOL, "x",
                f"x, y more than {POSITION_TOL:g} m from the pose that t, v, theta and omega give")
        self._digest = hashlib.sha1(np.stack(list(cols.values())).tobytes()).hexdigest()[:16]

    def _heading(self, k, sigma):
        """(theta, dtheta/dsigma) at distance ``sigma`` into segment ``k`` (cubic Hermite; arc after the end)."""
        L = self._ds[k]
        last = ~np.isfinite(L)
        L = np.where(last | (L == 0), 1.0, L)
        u = sigma / L
        m0, m1 = self._kappa0[k] * L, self._kappa1[k] * L
        th0, th1 = self._theta[k], np.where(last, 0.0, self._theta1[k])
        h = (th0 * (2 * u ** 3 - 3 * u ** 2 + 1) + m0 * (u ** 3 - 2 * u ** 2 + u) + th1 * (-2 * u ** 3 + 3 * u ** 2)
             + m1 * (u ** 3 - u ** 2))
        dh = (th0 * (6 * u ** 2 - 6 * u) + m0 * (3 * u ** 2 - 4 * u + 1) + th1 * (-6 * u ** 2 + 6 * u)
              + m1 * (3 * u ** 2 - 2 * u)) / L
        arc = th0 + self._kappa0[k] * sigma
        return np.where(last, arc, h), np.where(last, self._kappa0[k], dh)

    def _displacement(self, k, sigma):
        """(dX, dY) from row k's pose after ``sigma`` metres along segment ``k`` (Gauss-Legendre)."""
        nodes, weights = np.polynomial.legendre.leggauss(GAUSS_NODES)
        at = sigma[..., None] * (1 + nodes) / 2
        theta, _ = self._heading(k[..., None], at)
        w = sigma[..., None] * weights / 2
        dx, dy = np.sum(w * np.cos(theta), axis=-1), np.sum(w * np.sin(theta), axis=-1)
        # after the last row: an arc of any length, in closed form
        half = self._kappa0[k] * sigma / 2
        chord = sigma * np.sinc(half / np.pi)  # numpy sinc(u) = sin(pi u) / (pi u)
        last = ~np.isfinite(self._ds[k])
        return (np.where(last, chord * np.cos(self._theta[k] + half), dx),
                np.where(last, chord * np.sin(self._theta[k] + half), dy))

    def _state(self, t):
        t = np.asarray(t, dtype=float)
        k = np.clip(np.searchsorted(self._t, t, side="right") - 1, 0, self._t.size - 1)
        tau = np.maximum(t - self._t[k], 0.0)
        v0, a = self._v[k], self._a[k]
        v = v0 + a * tau
        sigma = v0 * tau + a * tau * tau / 2
        theta, slope = self._heading(k, sigma)
        theta = theta + self._spin[k] * tau
        dx, dy = self._displacement(k, sigma)
        return self._x[k] + dx, self._y[k] + dy, theta, v, slope * v + self._spin[k], a

    @classmethod
    def from_csv(cls, path, path_params=None):
        """Read a plan table written by ``python -m tuning.speed_plan`` (`UserError` naming the line)."""
        data = read_csv_columns(path, {k: (k,) for k in PLAN_COLUMNS}, "speed plan")
        return cls(data, str(path), path_params, where=str(Path(path)))

    def reference(self, t):
        """(X_d, Y_d, theta_d, v_d, omega_d) on a last axis of length 5, straight from the plan."""
        x, y, theta, v, omega, _ = self._state(t)
        return np.stack([x, y, theta, v, omega], axis=-1)

    path_reference = reference

    def derivatives(self, t):
        x, y, theta, v, omega, a = self._state(t)
        c, s = np.cos(theta), np.sin(theta)
        return x, y, v * c, v * s, a * c - v * omega * s, a * s + v * omega * c

    def params(self):
        """The planned path's scenario table with ``speed_plan`` = the file (or the table's digest)."""
        base = dict(self.path_params) if self.path_params else {"kind": self.kind}
        return {**base, "speed_plan": self.source if self.source else f"<table {self._digest}>"}
