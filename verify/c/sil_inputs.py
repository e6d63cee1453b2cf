"""Inputs of the SIL check: seeded random rows and hand-picked edges for every C entry point.

One sampler for all: a `RowKind` names an entry point's columns, the distribution each is drawn
from (`uniform`, `log_uniform`, `choice`, `near`, `mixture`: functions of a NumPy ``Generator``
and a count), how the drawn columns become rows (`codegen.binding`'s layouts) and its edge sets.
`input_sets(kind, n, seed)` gives ``{label: rows}``: ``n`` seeded draws, then every edge set.

The law (`LAW`): poses up to 100 m, errors of every size (scaled by 1, 1e-3, 1e-9), heading
errors anywhere, near zero and within 1e-9..1e-3 of the +-pi wrap cut, slip up to +-0.6, gains
valid or on an edge (xi, k = 0, alpha = 1, beta = 0; four decades of xi, k and c); three in four
draws beyond the singular set 1 + c X_e < 0 are mirrored into the domain (X_e -> -X_e) so that
most rows compare values (93 % in double and in float). Its edges: s = 0 exactly, theta_e near
+-pi, tiny and large errors, sigma = 0 and +-1, the singular set, NaN/Inf in every field, invalid
and zero gains, overflow. The wheel helper, ramp and turn limit (`WHEELS`, `RAMP`, `TURN`):
inputs inside and beyond their limits, infinite limits, invalid arguments, NaN/Inf in every field.

Examples
--------
>>> sets = input_sets(WHEELS, 5, seed=1)
>>> list(sets)[:2], sets["wheels: random (seed 1)"].shape
(['wheels: random (seed 1)', 'wheels: saturating'], (5, 7))
"""
import math
from dataclasses import dataclass

import numpy as np

from codegen.binding import LAW_WIDTH, RAMP_WIDTH, SINGULAR_EPS, TURN_WIDTH, WHEEL_WIDTH
from derivations.gains import DEFAULT_GAINS


# ----------------------------------------------------------------------------- distributions
def uniform(lo, hi):
    return lambda rng, n: rng.uniform(lo, hi, n)


def log_uniform(lo, hi):
    return lambda rng, n: np.exp(rng.uniform(math.log(lo), math.log(hi), n))


def choice(*values):
    return lambda rng, n: rng.choice(np.array(values, dtype=float), n)


def near(centres, offset):
    """One of ``centres``, plus or minus an ``offset`` draw."""
    return lambda rng, n: choice(*centres)(rng, n) + choice(1.0, -1.0)(rng, n) * offset(rng, n)


def mixture(*parts):
    """Each row from one of ``parts``, picked with equal odds."""
    def draw(rng, n):
        pick = rng.integers(len(parts), size=n)
        drawn = [part(rng, n) for part in parts]
        return np.choose(pick, drawn)
    return draw


@dataclass(frozen=True)
class RowKind:
    """An entry point's input rows: drawn ``columns`` (name -> distribution), ``assemble`` (drawn
    columns -> rows of ``width``) and ``edges`` (-> {label: rows})."""

    name: str
    width: int
    columns: dict
    edges: object
    assemble: object = None


def draw(kind, n, seed=0):
    """(n, kind.width) rows: every column drawn in order from one seeded NumPy Generator."""
    rng = np.random.default_rng(seed)
    cols = {name: np.asarray(dist(rng, n), dtype=float) for name, dist in kind.columns.items()}
    rows = kind.assemble(cols) if kind.assemble else np.column_stack(list(cols.values()))
    return np.ascontiguousarray(rows, dtype=float).reshape(n, kind.width)


def input_sets(kind, n, seed=0):
    """{label: rows}: ``n`` seeded draws of ``kind``, then every one of its edge sets."""
    sets = {f"{kind.name}: random (seed {seed})": draw(kind, n, seed)}
    sets.update({f"{kind.name}: {label}": rows for label, rows in kind.edges().items()})
    return sets


def _nonfinite(base, columns, keep=lambda i, bad: True):
    """Rows of ``base`` with NaN, +inf or -inf in each of ``columns`` (``keep(i, bad)`` filters)."""
    rows = []
    for i in columns:
        for bad in (math.nan, math.inf, -math.inf):
            if keep(i, bad):
                row = list(base)
                row[i] = bad
                rows.append(row)
    return rows


def _arrays(edges):
    return {k: np.array(v, dtype=float) for k, v in edges.items()}


# ----------------------------------------------------------------------------- the law
def _law_rows(c):
    dx, dy = c["dx"] * c["scale"], c["dy"] * c["scale"]
    th, sig = c["theta"], c["sigma"]
    xe = (np.cos(th) + sig * np.sin(th)) * dx + (np.sin(th) - sig * np.cos(th)) * dy
    mirror = (1 + c["c"] * xe < 0) & (c["mirror"] > 0)
    dx, dy = np.where(mirror, -dx, dx), np.where(mirror, -dy, dy)
    gains = [c[name] for name in DEFAULT_GAINS.as_dict()]
    return np.column_stack([c["x"], c["y"], th, c["x"] + dx, c["y"] + dy, th + c["dtheta"], c["v_d"], c["omega_d"],
                            sig, *gains])


def _base_row(**kw):
    row = dict(x=0.5, y=0.5, th=0.785, xd=0.0, yd=1.0, thd=0.0, vd=1.0, wd=-1.0, sigma=0.05)
    row.update(kw)
    return [row["x"], row["y"], row["th"], row["xd"], row["yd"], row["thd"], row["vd"], row["wd"], row["sigma"],
            *kw.get("gains", DEFAULT_GAINS.as_tuple())]


def _exact_zero_surface_rows():
    """Rows with s1 = X_e = 0 and s2 = theta_e + c Y_e + atan(sigma) = 0 exactly in double.

    theta_p = 0 gives X_e = dX - sigma dY and Y_e = sigma dX + dY (Eq. 20); choose dY = 1,
    dX = sigma, then theta_e = -(c Y_e + atan sigma); keep candidates where the double
    arithmetic of the law lands exactly on 0 (checked with the same expressions).
    """
    rows = [_base_row(x=0, y=0, th=0, xd=0, yd=0, thd=0, sigma=0.0)]  # on the reference: s = 0
    for sigma in (0.0, 0.05, -0.1, 0.25):
        for c in (0.5, 1.0, 2.0, 4.0):
            ye = sigma * sigma + 1.0
            the = -(c * ye + math.atan(sigma))
            if not -math.pi < the <= math.pi:
                continue
            s2 = c * ye + math.atan2(math.sin(the), math.cos(the)) + math.atan(sigma)
            xe = (sigma - 0.0) * 1.0 + (1.0 - 0.0) * (0.0 - sigma * 1.0)
            if s2 == 0.0 and xe == 0.0:
                g = DEFAULT_GAINS.as_tuple()[:6] + (c,)
                rows.append(_base_row(x=0, y=0, th=0, xd=sigma, yd=1.0, thd=the, sigma=sigma, gains=g))
    return rows


def edge_rows():
    """{label: rows} of the law's hand-picked edges (see the module docstring)."""
    c = DEFAULT_GAINS.c
    edges = {"s = 0 exactly": _exact_zero_surface_rows()}
    edges["theta_e near +-pi"] = [
        _base_row(th=th, thd=th + side * math.pi + off, sigma=sig)
        for th in (0.0, 1.0, -2.5, 30.0) for side in (1, -1) for sig in (0.0, 0.1)
        for off in (0.0, 1e-15, -1e-15, 1e-9, -1e-9, 1e-6, -1e-6, 1e-3, -1e-3)]
    edges["tiny errors"] = [
        _base_row(xd=0.5 + d, yd=0.5 - d, thd=0.785 + d, sigma=sig)
        for d in (0.0, 1e-300, 1e-200, 1e-100, 5e-324, 1e-15, 1e-10, 1e-6) for sig in (0.0, 0.05)]
    edges["large errors"] = [
        _base_row(x=0, y=0, th=th, xd=d, yd=-d / 3, thd=th + 2.0, sigma=sig)
        for d in (1e2, 1e3, 1e4, -1e4, 1e6) for th in (0.0, 2.0) for sig in (0.0, 0.3)]
    edges["sigma = 0"] = [_base_row(sigma=0.0, thd=t) for t in np.linspace(-3, 3, 13)]
    edges["sigma = +-1 (45 deg slip)"] = [_base_row(sigma=s, thd=t) for s in (1.0, -1.0) for t in (-1.0, 0.0, 1.0)]
    edges["singular set"] = [
        _base_row(x=0, y=0, th=0, xd=-(1 - f * eps) / c, sigma=0.0) for eps in SINGULAR_EPS.values()
        for f in (0.0, 0.5, -0.5, 0.999, -0.999, 1.5, -1.5, 4.0, -4.0, 100.0)]
    edges["NaN/Inf in every field"] = _nonfinite(_base_row(), range(LAW_WIDTH))
    invalid = []
    for i, bad in ((9, -1e-9), (10, -1.0), (11, -1e-9), (12, -3.0), (13, 0.0), (13, -1.0), (14, -1e-9),
                   (15, 0.0), (15, -1.0)):
        row = _base_row()
        row[i] = bad
        invalid.append(row)
    edges["invalid gains"] = invalid
    edges["zero xi, k, beta"] = [_base_row(gains=(0.0, 0.0, 0.0, 0.0, a, 0.0, c)) for a in (0.5, 1.0, 2.0)]
    edges["overflow"] = [_base_row(x=0, y=0, th=0, xd=1e3, sigma=0.0, gains=(1e300, 1.0, 1.0, 1.0, 3.0, 0.5, 0.5)),
                         _base_row(x=0, y=0, th=0, xd=1e200, sigma=0.0)]
    return _arrays(edges)


_GAIN = mixture(uniform(0, 10), log_uniform(1e-3, 10), choice(0.0))
"""xi and k: valid from 0 (the C accepts 0) over four decades."""
LAW = RowKind("law", LAW_WIDTH, {
    "x": uniform(-100, 100), "y": uniform(-100, 100), "theta": uniform(-4 * math.pi, 4 * math.pi),
    "scale": choice(1.0, 1.0, 1.0, 1e-3, 1e-9),  # tiny errors on purpose
    "dx": uniform(-20, 20), "dy": uniform(-20, 20),
    "dtheta": mixture(uniform(-7, 7), uniform(-7, 7), uniform(-1e-6, 1e-6),
                      near((math.pi, -math.pi), uniform(1e-9, 1e-3))),  # near the wrap cut, not on it
    "v_d": uniform(-3, 3), "omega_d": uniform(-3, 3), "sigma": uniform(-0.6, 0.6),
    **{name: _GAIN for name in ("xi1", "xi2", "k1", "k2")},
    "alpha": mixture(uniform(0.05, 3), choice(1.0)), "beta": mixture(uniform(0, 1.5), choice(0.0)),
    "c": mixture(uniform(0.01, 10), log_uniform(0.01, 10)),
    "mirror": choice(1.0, 1.0, 1.0, 0.0),
}, edge_rows, _law_rows)
"""Rows of `codegen.binding.LAW_WIDTH` for ``asmc_control``."""


# ----------------------------------------------------------------------------- the helpers
def wheel_edge_rows():
    """{label: rows} of wheel-helper edges (v, omega, i_L, i_R, R, b, limit)."""
    edges = {"saturating": [[v, w, 0.1, 0.0, 0.3, 1.0, 2.5] for v in (5.0, -8.0, 0.0) for w in (0.0, 6.0, -20.0)],
             "no limit (inf)": [[9.0, 3.0, 0.0, 0.0, 0.3, 1.0, math.inf]],
             "i = 1 (singular)": [[1.0, 0.5, 1.0, 0.0, 0.3, 1.0, 2.5]] + [
                 [1.0, 0.5, 0.0, 1.0 - f * eps, 0.3, 1.0, 2.5] for eps in SINGULAR_EPS.values() for f in (0.5, 2.0)],
             "invalid vehicle": [[1.0, 0.5, 0.0, 0.0, r, b, lim] for r, b, lim in
                                 ((0.0, 1.0, 2.5), (-0.3, 1.0, 2.5), (0.3, 0.0, 2.5), (0.3, 1.0, 0.0),
                                  (0.3, 1.0, -1.0))]}
    # an infinite limit means "no limit"
    edges["NaN/Inf in every field"] = _nonfinite([1.0, 0.5, 0.1, 0.05, 0.3, 1.0, 2.5], range(WHEEL_WIDTH),
                                                 lambda i, bad: not (i == 6 and bad == math.inf))
    return _arrays(edges)


def ramp_edge_rows():
    """{label: rows} of ramp edges (command left, right, scale, previous left, right, accel, R, dt)."""
    base = [5.0, 2.0, 1.0, 0.0, 0.0, 2.5, 0.3, 0.01]
    exact = 2.5 * 0.01 / 0.3  # a change of exactly accel_limit * dt at the surface: not limited
    edges = {"standing start": [[wl, wr, 1.0, 0.0, 0.0, a, 0.3, 0.01]
                                for wl, wr in ((8.3, 8.3), (8.3, 4.0), (-8.3, 2.0)) for a in (0.5, 2.5, 10.0)],
             "steady (no change)": [[3.0, 3.5, 0.7, 3.0, 3.5, 2.5, 0.3, 0.01],
                                    [0.0, 0.0, 1.0, 0.0, 0.0, 2.5, 0.3, 0.01]],
             "one side changes": [[3.0, 6.0, 1.0, 3.0, 3.0, 2.5, 0.3, 0.01],
                                  [-1.0, 3.0, 1.0, 3.0, 3.0, 2.5, 0.3, 0.01]],
             "reversal": [[-8.0, -8.0, 1.0, 8.0, 8.0, 2.5, 0.3, 0.01]],
             "at the limit": [[1.0 + exact, 1.0, 1.0, 1.0, 1.0, 2.5, 0.3, 0.01]],
             "no limit (inf)": [[8.0, -8.0, 1.0, 0.0, 0.0, math.inf, 0.3, 0.01]],
             "invalid accel, radius, dt": [[*base[:5], a, r, dt] for a, r, dt in
                                           ((0.0, 0.3, 0.01), (-1.0, 0.3, 0.01), (-math.inf, 0.3, 0.01),
                                            (2.5, 0.0, 0.01), (2.5, -0.3, 0.01), (2.5, 0.3, 0.0), (2.5, 0.3, -0.01))]}
    # the scale is passed through, not read; an infinite accel_limit means "no limit" (-inf: invalid set)
    edges["NaN/Inf in every field"] = _nonfinite(base, (0, 1, 3, 4, 5, 6, 7),
                                                 lambda i, bad: not (i == 5 and not math.isnan(bad)))
    return _arrays(edges)


def turn_edge_rows():
    """{label: rows} of turn-limit edges (v, omega, omega_ref, v_applied, rate, per_speed)."""
    base = [1.0, 0.3, 0.0, 0.5, 0.0, 0.05]
    edges = {"standing start": [[0.2, w, 0.0, 0.0, 0.0, k] for w in (0.5, -0.5, 0.0) for k in (0.05, 1.0)],
             "reference turn passes": [[1.0, 0.2, 0.2, 1.0, 0.0, 0.05], [1.0, 0.3, 0.2, 1.0, 0.0, 0.05],
                                       [1.0, 0.1, 0.2, -1.0, 0.0, 0.05]],
             "at the bound": [[1.0, 0.05, 0.0, 1.0, 0.0, 0.05], [1.0, -0.125, -0.1, 0.5, 0.0, 0.05]],
             "no limit (inf)": [[1.0, 5.0, 0.0, 0.0, math.inf, 0.0], [1.0, -5.0, 0.0, 2.0, math.inf, 0.05]],
             "invalid rate, per_speed": [[*base[:4], r, k] for r, k in
                                         ((-0.1, 0.05), (-math.inf, 0.05), (0.0, -0.05), (0.0, math.inf),
                                          (0.0, -math.inf))]}
    # an infinite rate means "no limit"; the other infinities are in the invalid set
    edges["NaN/Inf in every field"] = _nonfinite(base, range(TURN_WIDTH), lambda i, bad: i < 4 or math.isnan(bad))
    return _arrays(edges)


def _ramp_rows(c):
    cmd = [c[f"prev_{s}"] + c["step"] * c[f"change_{s}"] for s in ("left", "right")]
    return np.column_stack([*cmd, c["scale"], c["prev_left"], c["prev_right"], c["accel"], c["radius"], c["dt"]])


WHEELS = RowKind("wheels", WHEEL_WIDTH, {
    "v": uniform(-5, 5), "omega": uniform(-5, 5), "i_L": uniform(-0.5, 0.9), "i_R": uniform(-0.5, 0.9),
    "radius": uniform(0.05, 1), "track": uniform(0.1, 3), "limit": mixture(uniform(0.05, 10), choice(math.inf)),
}, wheel_edge_rows)
"""Rows of `codegen.binding.WHEEL_WIDTH` for ``asmc_wheel_speeds``."""
RAMP = RowKind("ramp", RAMP_WIDTH, {
    "prev_left": uniform(-10, 10), "prev_right": uniform(-10, 10), "step": choice(1.0, 1.0, 0.1, 1e-3),
    "change_left": uniform(-20, 20), "change_right": uniform(-20, 20),
    "accel": mixture(uniform(0.1, 20), uniform(0.1, 20), choice(math.inf)), "scale": uniform(0, 1),
    "radius": uniform(0.05, 1), "dt": uniform(0.001, 0.1),
}, ramp_edge_rows, _ramp_rows)
"""Rows of `codegen.binding.RAMP_WIDTH` for ``asmc_ramp`` (changes large and small)."""
TURN = RowKind("turn limit", TURN_WIDTH, {
    "v": uniform(-3, 3), "omega": uniform(-5, 5), "omega_ref": uniform(-1, 1), "v_applied": uniform(-3, 3),
    "rate": mixture(uniform(0, 1), choice(0.0), choice(math.inf)), "per_speed": mixture(uniform(0, 2), choice(0.0)),
}, turn_edge_rows)
"""Rows of `codegen.binding.TURN_WIDTH` for ``asmc_turn_limit`` (inside and beyond the bound)."""
KINDS = (LAW, WHEELS, RAMP, TURN)
