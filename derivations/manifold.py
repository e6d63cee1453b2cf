"""What the paper skips: motion on the sliding manifold, the slip offset, reaching time, domain.

On s = 0, X_e = 0 and theta_e is fixed by Y_e, so Y_e' reduces to a scalar ODE; its
equilibrium under slip is the steady lateral offset the paper's surface leaves, and the
shift atan(sigma) in the `exact` surface removes it.
"""
import sympy as sp

from .control_law import sliding_surface
from .error_dynamics import error_dynamics
from .symbols import X_e, Y_e, alpha, beta, c, k_1, sigma, theta_e, xi_1

s, p, eps, s0 = sp.symbols("s p epsilon s_0", positive=True)


def manifold_rate(surface, dynamics):
    """Y_e' on s = 0 (X_e = 0, theta_e from s_2 = 0) for a surface and error dynamics."""
    on_manifold = {X_e: 0, theta_e: sp.solve(surface[1], theta_e)[0]}
    return sp.simplify(dynamics[1].subs(on_manifold))


def manifold_cases():
    """Reduced dynamics, equilibrium and its linear rate for the cases that matter.

    Returns a dict name -> {"surface", "rate", "equilibrium", "slope"}: Y_e' as a function of
    Y_e, the equilibrium next to Y_e = 0, and d(Y_e')/dY_e there (negative: stable).
    """
    cases = {
        "no_slip": (sliding_surface("paper_fixed"), error_dynamics(0, 0, 0)),
        "paper_surface_under_slip": (sliding_surface("paper_fixed"), error_dynamics(sigma, 0, sigma)),
        "exact_surface_under_slip": (sliding_surface("exact"), error_dynamics(sigma, 0, sigma)),
    }
    out = {}
    for name, (surface, dynamics) in cases.items():
        rate = sp.simplify(sp.expand_trig(manifold_rate(surface, dynamics)))
        y_star = sp.atan(sigma) / c if name == "paper_surface_under_slip" else sp.Integer(0)
        if sp.simplify(sp.expand_trig(rate.subs(Y_e, y_star))) != 0:
            raise AssertionError(f"{name}: {y_star} is not an equilibrium of {rate}")
        slope = sp.simplify(sp.diff(rate, Y_e).subs(Y_e, y_star))
        out[name] = {"surface": surface[1], "rate": rate, "equilibrium": y_star, "slope": slope,
                     "theta_e": sp.solve(surface[1], theta_e)[0].subs(Y_e, y_star)}
    return out


def slip_offset():
    """Steady lateral offset on the paper's surface under slip: (in the Eq. 20 frame, in metres)."""
    y_star = sp.atan(sigma) / c
    # Eq. 20 scales the error by sqrt(1 + sigma^2), so the distance on the ground is smaller.
    return y_star, sp.simplify(y_star / sp.sqrt(1 + sigma ** 2))


def reaching_time():
    """Convergence class of each reaching law for alpha > 1, 0 < beta < 1 (scalar |s| = p).

    Returns a dict of SymPy results: the lower bound exponent near 0, the divergent integral
    that makes the printed law asymptotic only, upper bounds on the time to |s| <= epsilon,
    and the fixed-time bound of the double-power law.
    """
    mu = sp.Symbol("mu", positive=True)  # m = 1 + mu > 1
    # Near 0 (p <= 1): xi p^alpha + k p^(1+beta) <= (xi + k) p^m with m = min(alpha, 1 + beta) > 1,
    # so the time to reach s = 0 is at least the integral below times 1 / (xi + k).
    lower_integral = sp.simplify(sp.integrate(p ** (-1 - mu), (p, eps, 1)))
    to_epsilon = sp.simplify(sp.integrate(1 / (k_1 * p ** (1 + beta)), (p, eps, s0)))
    from_infinity = sp.simplify(sp.integrate(1 / (xi_1 * p ** alpha), (p, 1, sp.oo), conds="none"))
    fixed_time_small = sp.simplify(sp.integrate(1 / (k_1 * p ** beta), (p, 0, 1), conds="none"))
    return {
        "near_zero_exponent": sp.Min(alpha, 1 + beta),
        "lower_bound_integral": lower_integral,
        "lower_bound_limit": sp.limit(lower_integral, eps, 0, "+"),
        "time_to_epsilon_upper_bound": sp.expand(to_epsilon),
        "time_from_infinity_to_one_upper_bound": from_infinity,
        "double_power_fixed_time_bound": sp.Add(from_infinity, fixed_time_small, evaluate=False),
    }


def singular_set():
    """The set where omega's denominator 1 + c X_e vanishes, and the invariant domain."""
    return {"set": sp.Eq(1 + c * X_e, 0), "X_e": sp.solve(1 + c * X_e, X_e)[0],
            "domain": sp.StrictGreaterThan(X_e, -1 / c)}
