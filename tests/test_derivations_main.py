"""`python -m derivations`: bad input gives one line and exit 2; CasADi agrees with NumPy."""
import subprocess
import sys

import numpy as np
import pytest

from derivations.gains import DEFAULT_GAINS
from derivations.numeric import control
from derivations.to_casadi import control_casadi


def test_unwritable_output_is_one_line_error(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    proc = subprocess.run([sys.executable, "-m", "derivations", "--out", str(blocker / "sub")],
                          capture_output=True, text=True)
    assert proc.returncode == 2
    lines = [line for line in proc.stderr.splitlines() if line.startswith("error:")]
    assert len(lines) == 1 and "cannot write" in lines[0] and "Traceback" not in proc.stderr
    assert blocker.read_text() == "not a folder"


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
