"""The tuner with the online slip estimator: its CasADi loop runs the estimator the generated C is
made from and reproduces verify.sim.simulate; the estimator's forgetting factors are searched with
the gains, recorded in gains.json and written by codegen as ASMC_TUNED_ESTIMATOR_PARAMS."""
import json
from pathlib import Path

import numpy as np
import pytest

from derivations.gains import Gains
from tuning import optimize
from tuning import requirements as R
from tuning.audit import bound_flags
from tuning.closed_loop import ONLINE_STAGE_NAMES, STAGE_NAMES, signals_function
from tuning.decisions import decisions
from tuning.objective import (
    ESTIMATOR_TUNABLE,
    estimator_vector,
    gains_from_z,
    scenario_data,
    z_from_estimator,
    z_from_gains,
)
from tuning.problem import bounds, estimator_bounds, load_set
from tuning.settings import TuningSettings
from tuning.smoothing import Smoothing
from verify.sim.scenario import SCENARIO_DIR, load_scenario

ROOT = Path(__file__).resolve().parents[1]
TUNE = ROOT / "tuning" / "scenarios" / "tune"
GAINS = Gains(1.5, 1.5, 3.0, 3.0, 1.5, 0.5, 2.0)
EXACT = Smoothing(abs_eps=0.0, den_eps=0.0, sat_eps=0.0)  # smoothing off: the exact law's expressions


def _noisy():
    return load_scenario(TUNE / "circle_sigma5deg_noisy_online.toml").with_(duration=3.0)


def _outlier():
    s = load_scenario(SCENARIO_DIR / "online_circle_outlier.toml").with_(duration=3.0)
    return s.with_(simulation={"outlier": {"time": 1.5}})


def _loop(s, estimator):
    """Per-step stage of the CasADi loop (scenario's substeps) with the estimator's tuned parameters."""
    d = scenario_data(s, s.simulation.substeps)
    f = signals_function(d.steps, "exact", "tanh", s.simulation.substeps, EXACT, False, True)
    z = np.r_[z_from_gains(GAINS.as_tuple()), z_from_estimator(estimator)]
    return d, np.array(f(gains_from_z(z), d.x0, d.data, d.vehicle, d.period, estimator_vector(d, z)))


@pytest.mark.parametrize("make, lam", [(_noisy, (0.95, 0.998)), (_outlier, (0.9, 0.99))])
def test_casadi_loop_with_the_online_estimator_is_the_simulation(make, lam):
    """Same run step by step (pose noise, a 0.5 m outlier, non-default forgetting): position error,
    applied wheel speeds and the estimate agree to 1e-9."""
    from verify.sim.simulate import simulate

    estimator = dict(zip(ESTIMATOR_TUNABLE, lam))
    s = R.with_estimator(make(), estimator)
    assert s.estimate.online.lambda_sigma == lam[0]
    d, stage = _loop(s, estimator)
    [(b, j)] = simulate([s], gains=np.array([GAINS.as_tuple()]))
    n = d.steps
    rows = {name: stage[i] for i, name in enumerate(STAGE_NAMES + ONLINE_STAGE_NAMES[:1])}
    e = np.hypot(b.xd[j] - b.x[j], b.yd[j] - b.y[j])[:n]
    np.testing.assert_allclose(np.sqrt(rows["position"] / d.period), e, rtol=0, atol=1e-9)
    r = s.vehicle.wheel_radius
    np.testing.assert_allclose(rows["u_left"], r * b.wl[j][:n], rtol=0, atol=1e-9)
    np.testing.assert_allclose(rows["u_right"], r * b.wr[j][:n], rtol=0, atol=1e-9)
    for row, signal in zip(stage[len(STAGE_NAMES):], ("sigma_est", "i_L_est", "i_R_est")):
        np.testing.assert_allclose(row, getattr(b, signal)[j][:n], rtol=0, atol=1e-9)
    assert abs(b.sigma_est[j][n - 1]) > 0.05  # the estimate really moved off zero (true tan 5 deg = 0.087)


def test_forgetting_factors_change_the_loop_and_only_the_online_runs():
    """lambda_sigma reaches the CasADi loop and the exact evaluation; a known-slip run ignores it."""
    s = _noisy()
    _, short = _loop(s, {"lambda_sigma": 0.8, "lambda_p": 0.998})
    _, long = _loop(s, {"lambda_sigma": 0.999, "lambda_p": 0.998})
    k = len(STAGE_NAMES)
    assert np.std(np.diff(short[k, 150:])) > 2 * np.std(np.diff(long[k, 150:]))  # short memory: noisier sigma-hat
    known = load_scenario(TUNE / "circle_sigma5deg_noisy.toml").with_(duration=3.0)
    reqs = [R.Requirement("chattering", 13.8, scenario=n) for n in (s.name, known.name)]
    g = np.tile(GAINS.as_tuple(), (2, 1))
    v = R.evaluate(reqs, [s, known], g, estimator=[{"lambda_sigma": 0.8}, {"lambda_sigma": 0.999}])
    assert v[0, 0] != v[1, 0] and v[0, 1] == v[1, 1]


def test_estimator_bound_flags_and_decisions():
    settings = TuningSettings()
    lo, hi = (np.r_[a, b] for a, b in zip(bounds(settings), estimator_bounds(settings)))
    z = np.r_[z_from_gains([2, 2, 2, 2, 2.0, 0.5, 2]), z_from_estimator({"lambda_sigma": 0.9995, "lambda_p": 0.99})]
    flags = bound_flags(z, lo, hi, names=ESTIMATOR_TUNABLE)
    assert [(f["gain"], f["side"]) for f in flags] == [("lambda_sigma", "upper")]
    gains, est = decisions(z, ESTIMATOR_TUNABLE)
    assert est[0]["lambda_p"] == pytest.approx(0.99, abs=1e-12) and gains[0][4] == 2.0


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


def _estimator_macro(gains_file, source):
    from codegen.gains_header import gains_header

    return next(x for x in gains_header(gains_file, source).splitlines()
                if x.startswith("#define ASMC_TUNED_ESTIMATOR_PARAMS"))


def test_codegen_writes_the_gains_files_estimator(tmp_path):
    """ASMC_TUNED_ESTIMATOR_PARAMS comes from the gains file's ``estimator``; a bad one is a one-line
    error; a file without one falls back to DEFAULT_ESTIMATOR and says so."""
    from codegen.gains_header import estimator_source, load_gains_file
    from common.errors import UserError
    from derivations.estimator_numeric import DEFAULT_ESTIMATOR

    data = json.loads((ROOT / "tuning" / "gains.json").read_text())
    data.pop("estimator", None)
    path = tmp_path / "gains.json"
    path.write_text(json.dumps(data))
    gains_file, source = load_gains_file(path)
    assert gains_file.estimator_params() == DEFAULT_ESTIMATOR
    assert estimator_source(gains_file, source) == "derivations.estimator_numeric.DEFAULT_ESTIMATOR"
    params = {**DEFAULT_ESTIMATOR.as_dict(), "lambda_sigma": 0.9731, "P0_sigma": 0.1}
    path.write_text(json.dumps({**data, "estimator": params}))
    gains_file, source = load_gains_file(path)
    est = gains_file.estimator_params()
    assert (est.lambda_sigma, est.P0_sigma) == (0.9731, 0.1)
    assert estimator_source(gains_file, source) == 'gains.json "estimator"; how they were chosen: tuning_record.json'
    line = _estimator_macro(gains_file, source)
    assert line.startswith("#define ASMC_TUNED_ESTIMATOR_PARAMS {ASMC_LITERAL(0.9731), ASMC_LITERAL(0.998),")
    path.write_text(json.dumps({**data, "estimator": {**params, "lambda_p": 1.2}}))
    with pytest.raises(UserError, match=r"gains.json: estimator.lambda_p: must be <= 1, got 1.2"):
        load_gains_file(path)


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
