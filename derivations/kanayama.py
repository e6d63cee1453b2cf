"""Kanayama et al. (ICRA 1990) tracking law, in SymPy: the globally defined baseline and recovery tracker.

    v = v_d cos(theta_e) + K_x X_e,    omega = omega_d + v_d (K_y Y_e + K_theta sin(theta_e))

with (X_e, Y_e, theta_e) the reference in the robot frame, the paper's Eq. 12 (no slip in the
frame). Unlike the sliding-mode laws it divides by nothing, so it is defined for every pose;
`lyapunov_rate` proves V' <= 0 for Kanayama's V on the no-slip error dynamics (Eq. 14).
Every numeric copy (Python simulation, CasADi, generated C) is built from these expressions.
"""
import sympy as sp

from .error_dynamics import error_dynamics
from .symbols import X_e, Y_e, omega_d, omega_p, theta_e, v_d, v_p

K_x, K_y, K_theta = sp.symbols("K_x K_y K_theta", positive=True)
KANAYAMA_GAINS = (K_x, K_y, K_theta)
"""Gains K_x (1/s), K_y (1/m^2), K_theta (1/m), in this order everywhere (C struct, lambdify)."""
KANAYAMA_GAIN_NAMES = ("kx", "ky", "ktheta")
DEFAULT_KANAYAMA_GAINS = {"kx": 10.0, "ky": 64.0, "ktheta": 16.0}
"""Default K_x (1/s), K_y (1/m^2), K_theta (1/m): critically damped at v_d = 1 m/s, natural frequency
8 rad/s (K_theta = 2 sqrt(K_y)). The simulator's and the firmware's (ASMC_DEFAULT_RECOVERY) defaults."""


def kanayama_law():
    """(v, omega) of Kanayama's law in error coordinates (Eq. 12 frame).

    Examples
    --------
    >>> v, omega = kanayama_law()
    >>> v
    K_x*X_e + v_d*cos(theta_e)
    """
    v = v_d * sp.cos(theta_e) + K_x * X_e
    omega = omega_d + v_d * (K_y * Y_e + K_theta * sp.sin(theta_e))
    return v, omega


def lyapunov_function():
    """Kanayama's V = (X_e^2 + Y_e^2) / 2 + (1 - cos theta_e) / K_y (>= 0, zero only at e = 0 mod 2 pi)."""
    return (X_e ** 2 + Y_e ** 2) / 2 + (1 - sp.cos(theta_e)) / K_y


def lyapunov_rate():
    """V' along the no-slip error dynamics (Eq. 14) under the law, simplified.

    Examples
    --------
    >>> sp.factor(lyapunov_rate())
    -(K_theta*v_d*sin(theta_e)**2 + K_x*K_y*X_e**2)/K_y
    """
    v, omega = kanayama_law()
    rates = error_dynamics(0, 0, 0).subs({v_p: v, omega_p: omega}, simultaneous=True)
    V = lyapunov_function()
    dV = sum(sp.diff(V, e) * r for e, r in zip((X_e, Y_e, theta_e), rates))
    return sp.simplify(sp.expand(dV))
