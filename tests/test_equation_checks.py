"""derivations/equation_checks.py: which printed equations hold (Eq. 10 a reflection), and what the residuals are."""
import pytest
import sympy as sp

from derivations.equation_checks import check_all
from derivations.kinematics import body_to_global_printed
from derivations.symbols import X_e, c, sigma, theta_e, theta_p, v_d


@pytest.fixture(scope="module")
def checks():
    return {ch.key: ch for ch in check_all()}


def test_statuses_match_the_derivation(checks):
    expected = {"eq5": "holds", "eq8": "holds", "eq10": "conditional", "eq11": "holds", "eq14": "holds",
                "eq16": "holds", "eq20": "holds", "eq21": "conditional", "eq23": "conditional",
                "eq18_v": "holds", "eq18_omega": "fails", "eq25_v": "holds", "eq25_omega": "fails",
                "vdot_17": "holds"}
    assert {k: ch.status for k, ch in checks.items()} == expected


def test_eq18_omega_residual_is_theta_minus_sin(checks):
    expected = c * v_d * (theta_e - sp.sin(theta_e)) / (1 + c * X_e)
    assert sp.simplify(checks["eq18_omega"].residual - expected) == 0
    # first order agreement only: the series starts at theta_e^3
    series = sp.series(checks["eq18_omega"].residual, theta_e, 0, 3).removeO()
    assert sp.simplify(series) == 0


def test_eq21_needs_a_slipping_reference(checks):
    ch = checks["eq21"]
    assert ch.extra["condition_verified"] is True
    assert ch.residual[2] == 0 and ch.residual[0] != 0 and ch.residual[1] != 0
    assert all(sp.simplify(r.subs(sigma, 0)) == 0 for r in ch.residual)  # no slip: no discrepancy
    assert checks["eq23"].extra["condition_verified"] is True


def test_eq25_omega_lacks_c_and_the_right_denominator(checks):
    residual = checks["eq25_omega"].residual
    assert sp.simplify(residual.subs(sigma, 0).subs(X_e, 0).subs(c, 1)) == 0  # agree only at c=1, X_e=0, sigma=0
    assert sp.simplify(residual.subs({sigma: 0, X_e: 0, c: 2})) != 0


def test_eq10_is_a_reflection_with_rightward_slip():
    M = body_to_global_printed()
    assert sp.simplify(M.det()) == -1
    # body (1, sigma) at heading 0 with sigma > 0 goes to global -Y: to the right of +X
    vel = M.subs(theta_p, 0) * sp.Matrix([1, sp.Rational(1, 10), 0])
    assert vel[1] < 0
