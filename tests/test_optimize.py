"""tuning/optimize.py (through tuning/run.py): the optimiser on a small problem, the estimator's forgetting
factors searched with the gains (and written by codegen), and bad input or a failed solve leaving a
previous gains.json untouched."""
import json
from pathlib import Path

import numpy as np
import pytest
from test_codegen import _estimator_macro

from derivations.gains import load_gains
from tests.conftest import run_main
from tuning import optimize
from tuning import requirements as R
from tuning.gains_file import dumps, load_record, record_path
from tuning.objective import ESTIMATOR_TUNABLE, Weights
from tuning.problem import EXPONENT_EPS, load_set
from tuning.settings import TuningSettings

ROOT = Path(__file__).resolve().parents[1]
TUNE = ROOT / "tuning" / "scenarios" / "tune"
POOR = {"xi1": 0.05, "xi2": 0.05, "k1": 0.1, "k2": 0.1, "alpha": 2.5, "beta": 0.9, "c": 0.2}


def _run_small(tmp_path, *extra):
    out = tmp_path / "gains.json"
    argv = ["--quiet", "--scenarios", str(TUNE / "circle_sigma5deg_est70.toml"), str(TUNE / "circle_noslip.toml"),
            "--heldout", "--targets", "--horizon", "2.5", "--starts", "1", "--max-iter", "25", "--no-figures",
            "--objective", "weights", "--out", str(out), *extra]
    assert optimize.main(argv) == 0
    return load_record(record_path(out)), out


@pytest.mark.slow  # long: `make verify` runs it, `make test` keeps a faster sample of the same check
def test_optimiser_improves_a_poor_start_and_respects_the_constraints(tmp_path):
    start = tmp_path / "poor.json"
    start.write_text(json.dumps(POOR))
    weights = tmp_path / "weights.toml"
    weights.write_text("[weights]\nposition = 2.0\nsteady = 100.0\n")
    data, out = _run_small(tmp_path, "--start-gains", str(start), "--c-max", "8", "--alpha-max", "2.6",
                           "--weights", str(weights), "--w-heading", "0.1")
    gains = load_gains(out).gains
    assert data["start_gains"] == pytest.approx(POOR) and data["gains_file"] == out.name
    assert data["weights"] == {**Weights().as_dict(), "position": 2.0, "steady": 100.0, "heading": 0.1}
    # Improvement on the smoothed model and, independently, on the exact unsmoothed law.
    assert data["solver"]["model_cost"] < 0.5 * data["solver"]["model_cost_start"]
    assert data["cost_exact"]["after"] < 0.5 * data["cost_exact"]["before"]
    for name, entry in data["scenarios"].items():
        assert entry["after"]["cost"] < entry["before"]["cost"], name
        assert entry["after"]["singular_steps"] == 0
    # The paper's constraints (checked by load_gains) and the user's bounds hold.
    assert 1 + EXPONENT_EPS - 1e-12 <= gains.alpha <= 2.6 + 1e-9
    assert EXPONENT_EPS - 1e-12 <= gains.beta <= 1 - EXPONENT_EPS + 1e-12
    box = TuningSettings()  # the default bounds, except those the run set
    assert box.c_min * (1 - 1e-9) <= gains.c <= 8 + 1e-9
    for name in ("xi1", "xi2", "k1", "k2"):
        assert box.gain_min * (1 - 1e-9) <= getattr(gains, name) <= box.gain_max * (1 + 1e-9)
    for path in (out, record_path(out)):  # both files in their canonical, deterministic form
        assert dumps(json.loads(path.read_text())) == path.read_text()


def _cli(capsys, *args):
    """(exit code, stderr) of ``python tuning/optimize.py --quiet ARGS``, run in this process (`run_main`)."""
    code, _, err = run_main(optimize.main, ["--quiet", *args], capsys)
    return code, err


@pytest.mark.parametrize("args, message", [
    (["--scenarios", "no/such/file.toml"], "no such scenario file"),
    (["--alpha-max", "0.9"], "argument --alpha-max: must be > 1"),
    (["--gain-min", "5", "--gain-max", "1"], "infeasible bounds --gain-min"),
    (["--variant", "nonsense"], "unknown law variant"),
    (["--weights", "no/such/weights.toml"], "cannot read"),
    (["--w-effort", "-1"], "argument --w-effort: must be >= 0"),
    (["--lambda-sigma", "0.99", "0.9"], "infeasible bounds --lambda-sigma"),
    (["--lambda-p", "0.9", "1.5"], "argument --lambda-p: must be > 0 and < 1"),
    (["--figures", "{tmp}/gains.json/figures"], "cannot write there"),  # parent is a file
])
def test_bad_input_is_one_line_and_leaves_gains_untouched(tmp_path, args, message, capsys):
    """In this process each case costs milliseconds (the script as a real process: test_user_workflow.py)."""
    out = tmp_path / "gains.json"
    out.write_bytes(b'{"previous": "run"}\n')
    code, err = _cli(capsys, *[a.replace("{tmp}", str(tmp_path)) for a in args], "--out", str(out))
    assert code == 2
    assert err.count("\n") == 1 and err.startswith("error: ") and message in err
    assert out.read_bytes() == b'{"previous": "run"}\n'


@pytest.mark.slow  # long: `make verify` runs it, `make test` keeps a faster sample of the same check
def test_solver_failure_leaves_gains_untouched(tmp_path, capsys):
    out = tmp_path / "gains.json"
    out.write_bytes(b'{"previous": "run"}\n')
    code, err = _cli(capsys, "--scenarios", str(TUNE / "circle_noslip.toml"), "--heldout", "--targets", "--horizon",
                     "1", "--starts", "2", "--max-seconds", "1e-6", "--no-figures", "--no-jit", "--objective",
                     "weights", "--out", str(out))
    assert code == 2, err
    assert err.startswith("error: IPOPT failed from every start") and err.count("\n") == 1
    assert out.read_bytes() == b'{"previous": "run"}\n'
    assert not list(tmp_path.glob(".gains.json.*"))  # no temporary left behind


REQUIREMENTS = """
[[requirement]]
metric = "steady_peak"
scenario = "circle_sigma5deg_noisy_online"
bound = 0.004
kind = "soft"

[[requirement]]
metric = "chattering"
scenario = "circle_sigma5deg_noisy_online"
bound = 13.8
kind = "soft"
"""


@pytest.mark.slow  # a small tuner run (~10 s): `make verify`
def test_tuner_searches_the_estimator_with_the_gains_and_codegen_writes_it(tmp_path):
    from codegen.gains_header import load_gains_file
    from tuning.gains_file import load_record, record_path

    req = tmp_path / "req.toml"
    req.write_text(REQUIREMENTS)
    out = tmp_path / "gains.json"
    argv = ["--quiet", "--scenarios", str(TUNE / "circle_sigma5deg_noisy_online.toml"), "--heldout", "--targets",
            "--horizon", "4", "--requirements", str(req), "--population", "24", "--polish", "1", "--max-iter", "8",
            "--audit", "0", "--no-physical-limit", "--no-figures", "--out", str(out)]
    assert optimize.main(argv) == 0
    data = load_record(record_path(out))
    gains_file, source = load_gains_file(out)
    est = {**data["estimator"], "params": gains_file.estimator.as_dict()}
    assert est["tuned"] == list(ESTIMATOR_TUNABLE)
    assert 0.8 <= est["params"]["lambda_sigma"] <= 0.9995 and 0.95 <= est["params"]["lambda_p"] <= 0.9999
    assert data["requirement_score"]["after"] <= data["requirement_score"]["before"]
    # the recorded values are those of the exact law with the recorded gains *and* estimator
    s = load_set([TUNE / "circle_sigma5deg_noisy_online.toml"], horizon=4.0)
    reqs = R.load_requirements(req)
    g = np.array([gains_file.gains.as_tuple()])
    again = R.evaluate(reqs, s, g, estimator=[{k: est["params"][k] for k in est["tuned"]}])[0]
    np.testing.assert_allclose(again, [q["after"] for q in data["requirements"]], rtol=1e-6)
    line = _estimator_macro(gains_file, source)
    assert f"ASMC_LITERAL({est['params']['lambda_sigma']!r})" in line
