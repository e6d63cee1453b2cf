"""derivations/to_casadi.py: the CasADi form of the law agrees with the NumPy form (both lambdified from
one SymPy law)."""
import numpy as np
import pytest

from derivations.gains import DEFAULT_GAINS
from derivations.numeric import control
from derivations.to_casadi import control_casadi


@pytest.mark.parametrize("variant", ["paper_noslip", "paper", "paper_fixed", "exact"])
def test_casadi_function_matches_numpy_reference(variant):
    rng = np.random.default_rng(3)
    f = control_casadi(variant, "tanh")
    pose, ref, slip = rng.normal(size=(50, 3)), rng.normal(size=(50, 5)), rng.uniform(-0.2, 0.2, 50)
    v, w, d = control(pose, ref, slip, DEFAULT_GAINS, variant, "tanh")
    fm = f.map(50)
    out = fm(pose.T, ref.T, slip[None, :], np.tile(np.array(DEFAULT_GAINS.as_tuple())[:, None], 50))
    for ours, theirs in zip((v, w, d), out):
        np.testing.assert_allclose(np.asarray(theirs).ravel(), ours, rtol=1e-12, atol=1e-12)
