"""Gain tuning (tuning/): the smoothed CasADi loop against the exact NumPy loop, the optimiser on a
small problem, the gains file and its tuning record, and bad input leaving a previous gains.json untouched."""
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from common.errors import UserError
from derivations import numeric
from derivations.gains import Gains, load_gains
from tuning import optimize
from tuning.closed_loop import law_function
from tuning.gains_file import SHIPPED_GAINS, dumps, load_record, record_path, split, validate_record
from tuning.objective import Weights, build_objective, exact_costs, scenario_data, z_from_gains
from tuning.problem import EXPONENT_EPS, load_set
from tuning.settings import TuningSettings
from tuning.smoothing import Smoothing

ROOT = Path(__file__).resolve().parents[1]
TUNE = ROOT / "tuning" / "scenarios" / "tune"
POOR = {"xi1": 0.05, "xi2": 0.05, "k1": 0.1, "k2": 0.1, "alpha": 2.5, "beta": 0.9, "c": 0.2}


def test_smoothed_law_is_the_symbolic_law_away_from_its_kinks():
    """The tuning copy is the SymPy law with |.|, sgn and 1/D smoothed: with tiny widths it
    equals derivations.numeric at random states (the law is never retyped)."""
    rng = np.random.default_rng(0)
    n = 60
    pose = rng.normal(size=(n, 3)) * [0.5, 0.5, 1.0]
    ref = np.column_stack([rng.normal(size=(n, 3)) * [0.5, 0.5, 1.0], rng.uniform(0.2, 2, n), rng.normal(size=n)])
    sigma = rng.uniform(-0.2, 0.2, n)
    gains = Gains(1.3, 0.7, 2.1, 1.7, 1.6, 0.4, 0.8)
    for reaching in ("tanh", "sgn"):
        f = law_function("exact", reaching, Smoothing(abs_eps=1e-12, den_eps=1e-12, sat_eps=1e-12))
        v_ref, w_ref, d_ref = numeric.control(pose, ref, sigma, gains, "exact", reaching)
        ok = np.abs(d_ref) > 0.05
        out = [np.array(f(pose[i], ref[i], sigma[i], gains.as_tuple())).astype(float).ravel() for i in range(n)]
        out = np.array(out)
        np.testing.assert_allclose(out[ok, 0], v_ref[ok], rtol=1e-8, atol=1e-9)
        np.testing.assert_allclose(out[ok, 1], w_ref[ok], rtol=1e-8, atol=1e-9)


def test_tuning_scenario_with_the_traction_limit_is_a_one_line_error_and_the_other_limits_are_tuned():
    """The tuner's CasADi loop has the ramp, the turn limit and the drive (tests/test_actuator.py) but no
    traction limit: such a scenario is refused, naming the field and the stand-in (actuator.accel), instead
    of being tuned as another loop than the one it would be checked on."""
    base = load_set([TUNE / "circle_longitudinal.toml"], horizon=1.0)[0]
    with pytest.raises(UserError, match="vehicle.traction_accel = 2.8: the tuner's loop does not model it; give "
                                        "the limit as actuator.accel"):
        scenario_data(base.with_(vehicle={"traction_accel": 2.8}), 1)
    assert not scenario_data(base, 1).actuated
    for change in ({"controller": {"accel_limit": 2.0}}, {"controller": {"turn_limit": 0.0}},
                   {"actuator": {"delay": 1}}):
        assert scenario_data(base.with_(**change), 1).actuated


@pytest.mark.parametrize("path", [TUNE / "circle_longitudinal.toml", TUNE / "figure8_sigma_step.toml",
                                  ROOT / "tuning" / "scenarios" / "heldout" / "circle_large_noisy.toml"])
def test_casadi_loop_matches_the_exact_simulation(path):
    """The CasADi closed loop (same substeps, tiny smoothing) reproduces verify.sim.simulate's run,
    with longitudinal slip, a slip step with saturation, and pose noise: every objective term
    agrees to 1e-6 relative, so the tuner optimises the plant it reports on."""
    from verify.sim.simulate import simulate

    s = load_set([path], horizon=5.0)[0]
    data = scenario_data(s, s.simulation.substeps)
    sm = Smoothing(abs_eps=1e-9, den_eps=1e-9, sat_eps=1e-9)
    f = build_objective([data], Weights(), substeps=s.simulation.substeps, smoothing=sm, parallel=False, jit=False)
    gains = Gains(1.5, 1.5, 3.0, 3.0, 1.5, 0.5, 2.0)
    _, _, comps = f(z_from_gains(gains.as_tuple()))
    model = np.array(comps).ravel()
    [(batch, j)] = simulate([s], gains=np.array([gains.as_tuple()]))
    exact = exact_costs(batch, j, s)
    for idx, name in enumerate(("position", "heading", "effort", "chattering", "excess", "steady")):
        assert model[idx] == pytest.approx(exact[name], rel=1e-6, abs=1e-12), name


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


def test_record_validator_rejects_a_record_without_what_the_tuner_records():
    good = {"solver": {"status": "Solve_Succeeded"}, "scenario_set": ["a"], "heldout_set": [], "weights": {},
            "settings": {}, "scenarios": {"a": {"before": {}, "after": {}}}, "heldout": {},
            "wheel_speed_limit_handling": "x", "singular_set_handling": "y"}
    assert validate_record(good) is good
    for change, word in [({"solver": {}}, "solver.status"), ({"scenario_set": []}, "scenario_set: empty"),
                         ({"scenarios": {}}, "scenarios.a"), ({"heldout_set": [1]}, "heldout_set")]:
        with pytest.raises(UserError, match=word):
            validate_record({**good, **change})
    with pytest.raises(UserError, match=r"missing keys \['weights'\]"):
        validate_record({k: v for k, v in good.items() if k != "weights"})


def test_the_tuners_result_splits_into_the_gains_file_and_its_record():
    """What the tuner writes: the firmware keys (and the estimator's parameters) in the gains file,
    everything else in the record, nothing in both but the names that link them."""
    result = {"law": "exact", "reaching": "tanh", "law_sha256": "h", "gains": dict(POOR), "tuned_for": {"x": 1},
              "estimator": {"params": {"lambda_p": 0.99}, "tuned": ["lambda_p"], "bounds": {}}, "solver": {"s": 1}}
    firmware, record = split(result, Path("robot/my_gains.json"))
    assert firmware == {"law": "exact", "reaching": "tanh", "law_sha256": "h", "gains": POOR, "tuned_for": {"x": 1},
                        "estimator": {"lambda_p": 0.99}, "tuning_record": "my_gains_tuning_record.json"}
    assert record == {"solver": {"s": 1}, "estimator": {"tuned": ["lambda_p"], "bounds": {}},
                      "gains_file": "my_gains.json"}


def test_committed_gains_file_validates():
    """By what the committed gains must satisfy, not by which scenario names they were tuned on:
    a full run of the shipped law with no singular step in any tuning scenario; tuned on
    requirements, every hard requirement met on the exact law and no random gain set of the
    audit better on every requirement; tuned on weights, every scenario's cost improved."""
    gains_file = load_gains(SHIPPED_GAINS)
    data = load_record(gains_file.record_path(SHIPPED_GAINS))
    assert (gains_file.law, gains_file.reaching) == ("exact", "tanh") and data["settings"]["quick"] is False
    assert math.isfinite(gains_file.gains.k1) and data["gains_file"] == "gains.json"
    for name in data["scenario_set"]:
        assert data["scenarios"][name]["after"]["singular_steps"] == 0, name
    if "requirements" in data:
        hard = [r for r in data["requirements"] if r["kind"] == "hard"]
        assert hard and all(r["met"] for r in hard), [r["requirement"] for r in hard if not r["met"]]
        assert data["audit"]["dominated"] is False
    else:
        for name in data["scenario_set"]:
            entry = data["scenarios"][name]
            assert entry["after"]["cost"] <= entry["before"]["cost"], name


def _cli(*args):
    return subprocess.run([sys.executable, str(ROOT / "tuning" / "optimize.py"), "--quiet", *args],
                          capture_output=True, text=True, cwd=ROOT, timeout=600)


@pytest.mark.parametrize("args, message", [
    (["--scenarios", "no/such/file.toml"], "no such scenario file"),
    pytest.param(["--alpha-max", "0.9"], "argument --alpha-max: must be > 1", marks=pytest.mark.slow),
    # each case is an interpreter start (~1.5 s): make test samples three, make verify runs all
    pytest.param(["--gain-min", "5", "--gain-max", "1"], "infeasible bounds --gain-min", marks=pytest.mark.slow),
    pytest.param(["--variant", "nonsense"], "unknown law variant", marks=pytest.mark.slow),
    pytest.param(["--weights", "no/such/weights.toml"], "cannot read", marks=pytest.mark.slow),
    pytest.param(["--w-effort", "-1"], "argument --w-effort: must be >= 0", marks=pytest.mark.slow),
    pytest.param(["--lambda-sigma", "0.99", "0.9"], "infeasible bounds --lambda-sigma", marks=pytest.mark.slow),
    pytest.param(["--lambda-p", "0.9", "1.5"], "argument --lambda-p: must be > 0 and < 1", marks=pytest.mark.slow),
    (["--figures", "{tmp}/gains.json/figures"], "cannot write there"),  # parent is a file
])
def test_bad_input_is_one_line_and_leaves_gains_untouched(tmp_path, args, message):
    out = tmp_path / "gains.json"
    out.write_bytes(b'{"previous": "run"}\n')
    proc = _cli(*[a.replace("{tmp}", str(tmp_path)) for a in args], "--out", str(out))
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and proc.stderr.startswith("error: ") and message in proc.stderr
    assert "Traceback" not in proc.stderr
    assert out.read_bytes() == b'{"previous": "run"}\n'


@pytest.mark.slow  # long: `make verify` runs it, `make test` keeps a faster sample of the same check
def test_solver_failure_leaves_gains_untouched(tmp_path):
    out = tmp_path / "gains.json"
    out.write_bytes(b'{"previous": "run"}\n')
    proc = _cli("--scenarios", str(TUNE / "circle_noslip.toml"), "--heldout", "--targets", "--horizon", "1",
                "--starts", "2", "--max-seconds", "1e-6", "--no-figures", "--no-jit", "--objective", "weights",
                "--out", str(out))
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.startswith("error: IPOPT failed from every start") and proc.stderr.count("\n") == 1
    assert out.read_bytes() == b'{"previous": "run"}\n'
    assert not list(tmp_path.glob(".gains.json.*"))  # no temporary left behind
