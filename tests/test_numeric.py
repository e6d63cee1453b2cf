"""The lambdified laws (derivations.numeric) against ONE independent hand-written implementation.

The hand-written forms below are typed from the paper's printed equations (18, 25; reaching
laws 17/19, 24/26) and the derived forms of `paper_fixed` and `exact`; nothing is imported
from the derivation except the lambdified function under test.
"""
import numpy as np
import pytest

from derivations import numeric
from derivations.gains import Gains


def _reaching(s, xi, k, alpha, beta, reaching):
    switch = np.sign(s) if reaching == "sgn" else np.tanh(s)
    return -xi * np.abs(s) ** alpha * switch - k * s * np.abs(s) ** beta


def _wrap(a):
    return np.arctan2(np.sin(a), np.cos(a))


def hand_law(variant, reaching, pose, ref, sigma, g):
    X, Y, th = pose
    Xd, Yd, thd, vd, wd = ref
    xi1, xi2, k1, k2, alpha, beta, c = g
    dX, dY = Xd - X, Yd - Y
    sig = 0.0 if variant == "paper_noslip" else sigma  # Eq. 12 ignores slip, Eq. 20 uses it
    a = np.cos(th) + sig * np.sin(th)
    b = np.sin(th) - sig * np.cos(th)
    Xe = a * dX + b * dY
    Ye = -b * dX + a * dY
    te = _wrap(thd - th)
    q = 1 + sigma ** 2
    s1 = Xe
    s2 = te + c * Ye + (np.arctan(sigma) if variant == "exact" else 0.0)
    R1 = _reaching(s1, xi1, k1, alpha, beta, reaching)
    R2 = _reaching(s2, xi2, k2, alpha, beta, reaching)
    if variant == "paper_noslip":  # Eq. 18 as printed (theta_e, not sin theta_e)
        w = (-R2 + wd + c * vd * te) / (1 + c * Xe)
        v = -R1 + Ye * w + vd * np.cos(te)
    elif variant == "paper":  # Eq. 25 as printed
        w = (-R2 + wd + q * vd * np.sin(te)) / q
        v = (-R1 + Ye * w + q * vd * np.cos(te)) / q
    elif variant == "paper_fixed":  # Eq. 25 re-solved from Eq. 23
        w = (-R2 + wd + c * q * vd * np.sin(te)) / (1 + c * Xe)
        v = (-R1 + Ye * w + q * vd * np.cos(te)) / q
    else:  # exact: robot slips, reference does not
        w = (-R2 + wd + c * vd * (np.sin(te) + sigma * np.cos(te))) / (1 + c * Xe)
        v = (-R1 + Ye * w + vd * (np.cos(te) - sigma * np.sin(te))) / q
    return v, w


@pytest.mark.parametrize("reaching", ["sgn", "tanh"])
@pytest.mark.parametrize("variant", ["paper_noslip", "paper", "paper_fixed", "exact"])
def test_lambdified_law_matches_hand_written(variant, reaching):
    rng = np.random.default_rng(3)
    n = 2000
    pose = np.stack([rng.uniform(-2, 2, n), rng.uniform(-2, 2, n), rng.uniform(-4, 4, n)])
    ref = np.stack([rng.uniform(-2, 2, n), rng.uniform(-2, 2, n), rng.uniform(-4, 4, n),
                    rng.uniform(0.1, 2, n), rng.uniform(-1.5, 1.5, n)])
    sigma = rng.uniform(-0.3, 0.3, n)
    g = Gains(xi1=1.3, xi2=0.7, k1=2.1, k2=3.4, alpha=1.6, beta=0.4, c=1.7)
    v, w, den = numeric.control_function(variant, reaching)(*pose, *ref, sigma, *g.as_tuple())
    v_ref, w_ref = hand_law(variant, reaching, pose, ref, sigma, g.as_tuple())
    ok = np.abs(den) > 1e-2  # away from the law's own singularity
    assert ok.sum() > n // 2
    np.testing.assert_allclose(w[ok], w_ref[ok], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(v[ok], v_ref[ok], rtol=1e-9, atol=1e-9)


def test_simulation_uses_the_lambdified_law():
    """One controller step of the simulator returns exactly what derivations.numeric gives."""
    from verify.sim.scenario import Controller, Scenario
    from verify.sim.simulate import simulate_batch

    s = Scenario("step", 0.01, controller=Controller("exact", "sgn", 100.0))
    res = simulate_batch([s])
    pose = np.array(s.initial_pose)
    ref = s.trajectory.reference(np.array([0.0]))[0]
    v, w, _ = numeric.control(pose, ref, 0.0, s.controller.gains, "exact", "sgn")
    assert res.v[0, 0] == pytest.approx(float(v), rel=1e-12)
    assert res.w[0, 0] == pytest.approx(float(w), rel=1e-12)
