"""The paper's equations typed exactly as printed, to be checked against the derivation.

This is the only place where printed formulas are entered; every function returns SymPy
objects in the symbols of `derivations.symbols`. Laws take the reaching-law name because
Eqs. 19 and 26 only swap sgn for tanh in Eqs. 17 and 24; ``None`` keeps R_1, R_2 opaque.
"""
import sympy as sp

from .reaching_law import reaching_vector
from .symbols import (
    R_1,
    R_2,
    R_c,
    X_e,
    Y_e,
    alpha,
    b_w,
    beta,
    c,
    i_L,
    i_R,
    k_1,
    k_2,
    omega_d,
    omega_L,
    omega_p,
    omega_R,
    s_1,
    s_2,
    sigma,
    theta_e,
    theta_p,
    v_d,
    v_p,
    xi_1,
    xi_2,
)


def _reaching(reaching):
    return sp.Matrix([R_1, R_2]) if reaching is None else reaching_vector(reaching, s_1, s_2)


def eq8():
    """(v_p, omega_p) from wheel speeds with longitudinal slip."""
    return (
        (R_c * omega_R * (1 - i_R) + R_c * omega_L * (1 - i_L)) / 2,
        (R_c * omega_R * (1 - i_R) - R_c * omega_L * (1 - i_L)) / b_w,
    )


def eq11():
    """Global velocity of the slipping robot."""
    th = theta_p
    return sp.Matrix([[sp.cos(th) + sigma * sp.sin(th), 0], [sp.sin(th) - sigma * sp.cos(th), 0],
                      [0, 1]]) * sp.Matrix([v_p, omega_p])


def eq14():
    """Error dynamics without slip."""
    return sp.Matrix([Y_e * omega_p - v_p + v_d * sp.cos(theta_e),
                      -X_e * omega_p + v_d * sp.sin(theta_e),
                      omega_d - omega_p])


def eq16():
    """s' for s = (X_e, theta_e + c Y_e) without slip."""
    return sp.Matrix([Y_e * omega_p - v_p + v_d * sp.cos(theta_e),
                      omega_d - omega_p + c * (-X_e * omega_p + v_d * sp.sin(theta_e))])


def eq18(reaching="sgn"):
    """Control law without slip; v_p's row still contains omega_p, as printed."""
    R = _reaching(reaching)
    v = -R[0] + Y_e * omega_p + v_d * sp.cos(theta_e)
    omega = (-R[1] + omega_d + c * v_d * theta_e) / (1 + c * X_e)
    return v, omega


def eq21():
    """Error dynamics with slip."""
    q = 1 + sigma ** 2
    return sp.Matrix([Y_e * omega_p - q * v_p + q * v_d * sp.cos(theta_e),
                      -X_e * omega_p + q * v_d * sp.sin(theta_e),
                      omega_d - omega_p])


def eq23():
    """s' for s = (X_e, theta_e + c Y_e) with slip."""
    q = 1 + sigma ** 2
    return sp.Matrix([Y_e * omega_p - q * v_p + q * v_d * sp.cos(theta_e),
                      omega_d - omega_p + c * (-X_e * omega_p + q * v_d * sp.sin(theta_e))])


def eq25(reaching="sgn"):
    """Control law with slip compensation; v_p's row contains omega_p, as printed."""
    q = 1 + sigma ** 2
    R = _reaching(reaching)
    v = (-R[0] + Y_e * omega_p + q * v_d * sp.cos(theta_e)) / q
    omega = (-R[1] + omega_d + q * v_d * sp.sin(theta_e)) / q
    return v, omega


def lyapunov_derivative():
    """V_s' claimed after Eqs. 18 and 25 for the sgn law (last line of the printed chain)."""
    return (-xi_1 * sp.Abs(s_1) ** (alpha + 1) - k_1 * s_1 ** 2 * sp.Abs(s_1) ** beta
            - xi_2 * sp.Abs(s_2) ** (alpha + 1) - k_2 * s_2 ** 2 * sp.Abs(s_2) ** beta)
