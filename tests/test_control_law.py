"""derivations/control_law.py: the exact law without slip is the corrected Eq. 18; unknown names are
one-line errors."""
import pytest
import sympy as sp

from common.errors import UserError
from derivations.control_law import control_law
from derivations.symbols import X_e, c, sigma


def test_exact_law_reduces_to_corrected_eq18_without_slip():
    exact = control_law("exact", "sgn")
    fixed = control_law("paper_fixed", "sgn")
    assert sp.simplify(exact.omega.subs(sigma, 0) - fixed.omega.subs(sigma, 0)) == 0
    assert sp.simplify(exact.v.subs(sigma, 0) - fixed.v.subs(sigma, 0)) == 0
    assert sp.simplify(exact.omega_denominator - (1 + c * X_e)) == 0


def test_unknown_names_are_user_errors():
    with pytest.raises(UserError, match="unknown law variant 'papr'"):
        control_law("papr", "sgn")
    with pytest.raises(UserError, match="unknown reaching law 'sign'"):
        control_law("exact", "sign")
