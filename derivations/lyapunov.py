"""Symbolic Lyapunov proofs for every law variant and reaching law, V_s = (s_1^2 + s_2^2) / 2.

A proof has two parts: (1) along the closed loop, s' equals (R_1, R_2) identically (checked
once per variant and plant with R opaque, so it holds for any reaching law); (2) s R(s) < 0
for s != 0 for the reaching law, by cases s = p and s = -p with p > 0. When (1) fails, a
seeded random search looks for a state where V_s' > 0 and reports it as a counterexample.
"""
from dataclasses import dataclass
from functools import cache

import numpy as np
import sympy as sp

from derivations.control_law import VARIANTS, control_law, opaque_law, reaching_values, surface_rate
from derivations.equation_checks import simplify_residual
from derivations.error_dynamics import error_dynamics
from derivations.gains import DEFAULT_GAINS
from derivations.reaching_law import REACHING_LAWS, reaching_law
from derivations.symbols import (
    GAINS,
    R_1,
    R_2,
    X_e,
    Y_e,
    alpha,
    beta,
    c,
    k_1,
    omega_d,
    omega_p,
    sigma,
    theta_e,
    v_d,
    v_p,
    xi_1,
)

PLANTS = {
    "design": "the error dynamics the variant was solved against",
    "slipping_robot": "robot slips with the known sigma (Eq. 11), reference does not (Eq. 13)",
}


@dataclass(frozen=True)
class LyapunovResult:
    """Outcome of one proof attempt."""

    variant: str
    reaching: str
    plant: str
    status: str
    surface_residual: sp.Matrix
    reason: str
    counterexample: dict | None = None

    @property
    def key(self):
        suffix = "" if self.plant == "design" else f"_{self.plant}"
        return f"{self.variant}_{self.reaching}{suffix}"


def plant_dynamics(variant, plant):
    """Error dynamics of the closed loop's plant, in the variant's error frame."""
    if plant == "design":
        return control_law(variant, "sgn").dynamics
    return error_dynamics(sigma, 0, control_law(variant, "sgn").frame_slip)


@cache
def surface_residual(variant, plant):
    """s' - (R_1, R_2) along the closed loop, R opaque; zero means s' = R(s) for any R."""
    law = control_law(variant, "sgn")
    v, omega, _ = opaque_law(variant)
    s_dot = surface_rate(law.surface, plant_dynamics(variant, plant))
    closed = s_dot.subs({v_p: v, omega_p: omega}, simultaneous=True)
    return simplify_residual(closed - sp.Matrix([R_1, R_2]))


@cache
def reaching_term_negative(reaching):
    """True when s R(s) < 0 for every s != 0 (and the gains' constraints), by sign cases."""
    s, p = sp.Symbol("s", real=True), sp.Symbol("p", positive=True)
    term = s * reaching_law(reaching, s, xi_1, k_1, alpha, beta)
    return all(sp.simplify(term.subs(s, sign * p)).is_negative for sign in (1, -1)) and term.subs(s, 0) == 0


def _vdot_function(variant, reaching, plant):
    """Numeric V_s'(X_e, Y_e, theta_e, v_d, omega_d, sigma, *gains) of the closed loop."""
    law = control_law(variant, reaching)
    R = reaching_values(reaching, law.surface)
    s_dot = sp.Matrix([R[R_1], R[R_2]]) + surface_residual(variant, plant).subs(R)
    vdot = (law.surface.T * s_dot)[0]
    return sp.lambdify((X_e, Y_e, theta_e, v_d, omega_d, sigma) + GAINS, vdot, "numpy")


def find_counterexample(variant, reaching, plant, samples=100_000, seed=0):
    """A state (with DEFAULT_GAINS) where V_s' > 0, or None; seeded search.

    Half the samples are uniform in a box, half close to the manifold (|s_i| from 1e-4 to 1),
    where a perturbation of s' beats the reaching law first; all keep |theta_e| <= pi and
    1 + c X_e >= 0.5, away from the singular set.
    """
    rng = np.random.default_rng(seed)
    g = DEFAULT_GAINS
    n = samples // 2
    sig = np.zeros(2 * n) if (plant == "design" and variant == "paper_noslip") else rng.uniform(-0.15, 0.15, 2 * n)
    y_e = rng.uniform(-1.0, 1.0, 2 * n)
    near = rng.choice([-1.0, 1.0], (2, n)) * 10.0 ** rng.uniform(-4, 0, (2, n))
    s2 = sp.Symbol("s2")
    theta_on = sp.lambdify((s2, Y_e, sigma, c), sp.solve(control_law(variant, reaching).surface[1] - s2, theta_e)[0])
    x_e = np.concatenate([rng.uniform(-0.5 / g.c, 0.5, n), near[0]])
    theta = np.concatenate([rng.uniform(-np.pi, np.pi, n), theta_on(near[1], y_e[n:], sig[n:], g.c) * np.ones(n)])
    points = {"X_e": x_e, "Y_e": y_e, "theta_e": theta, "v_d": rng.uniform(0.1, 2.0, 2 * n),
              "omega_d": rng.uniform(-1.0, 1.0, 2 * n), "sigma": sig}
    f = _vdot_function(variant, reaching, plant)
    with np.errstate(all="ignore"):
        vdot = np.asarray(f(*points.values(), *g.as_tuple()), dtype=float) * np.ones(2 * n)
    admissible = (np.abs(theta) <= np.pi) & (1 + g.c * x_e >= 0.5) & np.isfinite(vdot)
    vdot[~admissible] = -np.inf
    best = int(np.argmax(vdot))
    if vdot[best] <= 0:
        return None
    point = {k: float(v[best]) for k, v in points.items()}
    point["V_dot"] = float(f(*point.values(), *g.as_tuple()))
    return point


def prove(variant, reaching, plant="design"):
    """Try to prove V_s' < 0 off s = 0 for one closed loop; return a `LyapunovResult`."""
    residual = surface_residual(variant, plant)
    if all(r == 0 for r in residual):
        if reaching_term_negative(reaching):
            return LyapunovResult(variant, reaching, plant, "proved", residual,
                                  "s' = R(s) identically and s_i R_i(s_i) < 0 for s_i != 0")
        return LyapunovResult(variant, reaching, plant, "failed", residual,
                              "s' = R(s) but s R(s) < 0 could not be shown")
    point = find_counterexample(variant, reaching, plant)
    reason = "s' != R(s): the law does not cancel the dynamics it is applied to"
    if point is not None:
        reason += f"; V_s' = {point['V_dot']:.3g} > 0 at a sampled state"
    return LyapunovResult(variant, reaching, plant, "failed", residual, reason, point)


@cache
def prove_all():
    """Every variant x reaching law, against its design model and against the slipping robot (a tuple,
    computed once per process)."""
    return tuple(prove(v, r, p) for v in VARIANTS for r in REACHING_LAWS for p in PLANTS)
