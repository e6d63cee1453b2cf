"""derivations/manifold.py: the sliding manifold's equilibria with and without slip, the paper surface's
slip offset, and the printed reaching law's time."""
import sympy as sp

from derivations.manifold import manifold_cases, reaching_time, slip_offset
from derivations.symbols import Y_e, c, sigma, v_d


def test_manifold_equilibria_and_slip_offset():
    cases = manifold_cases()
    assert cases["no_slip"]["equilibrium"] == 0
    assert sp.simplify(cases["paper_surface_under_slip"]["equilibrium"] - sp.atan(sigma) / c) == 0
    assert cases["exact_surface_under_slip"]["equilibrium"] == 0
    for case in cases.values():  # stable for a forward-moving reference
        assert case["slope"].subs({v_d: 1, c: 2, sigma: sp.Rational(1, 10)}) < 0
    frame, metres = slip_offset()
    assert sp.simplify(metres - sp.atan(sigma) / (c * sp.sqrt(1 + sigma ** 2))) == 0
    rate = cases["paper_surface_under_slip"]["rate"]
    assert sp.simplify(rate.subs(Y_e, 0) - v_d * sigma) == 0  # starts drifting at v_d sigma


def test_printed_reaching_law_is_only_asymptotic():
    r = reaching_time()
    assert r["lower_bound_limit"] == sp.oo
    assert r["time_from_infinity_to_one_upper_bound"].is_finite is not False
