"""Reaching laws s' = R(s): the paper's (Eqs. 17/24, 19/26) and the fixed-time double-power law."""
import sympy as sp

from common.errors import UserError

from .symbols import alpha, beta, k_1, k_2, xi_1, xi_2

REACHING_LAWS = {
    "sgn": "paper Eqs. 17/24: -xi |s|^alpha sgn(s) - k s |s|^beta",
    "tanh": "paper Eqs. 19/26 (soft switching): -xi |s|^alpha tanh(s) - k s |s|^beta",
    "double_power": "fixed-time double-power law: -xi |s|^alpha sgn(s) - k |s|^beta sgn(s)",
}


def check_reaching(name):
    """Raise `UserError` unless ``name`` is a known reaching law."""
    if name not in REACHING_LAWS:
        raise UserError(f"unknown reaching law {name!r}; choose one of {', '.join(REACHING_LAWS)}")


def reaching_law(name, s, xi, k, a=alpha, b=beta):
    """R(s) of the named reaching law for one sliding variable ``s``."""
    check_reaching(name)
    if name == "sgn":
        return -xi * sp.Abs(s) ** a * sp.sign(s) - k * s * sp.Abs(s) ** b
    if name == "tanh":
        return -xi * sp.Abs(s) ** a * sp.tanh(s) - k * s * sp.Abs(s) ** b
    return -xi * sp.Abs(s) ** a * sp.sign(s) - k * sp.Abs(s) ** b * sp.sign(s)


def reaching_vector(name, s1, s2):
    """(R_1(s_1), R_2(s_2)) with the gains (xi_1, k_1) and (xi_2, k_2) of Eq. 17."""
    return sp.Matrix([reaching_law(name, s1, xi_1, k_1), reaching_law(name, s2, xi_2, k_2)])
