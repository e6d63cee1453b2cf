"""Slip identification (tuning/identify.py, tuning/slip_identification.py) on simulated logs."""

import numpy as np
import pytest

from tests.conftest import run_main
from tuning import identify
from tuning.identify import read_log, simulate_example_log
from tuning.slip_identification import identify_slip
from verify.sim.scenario import load_scenario

VEHICLE = ["--wheel-radius", "0.3", "--track-width", "1.0"]
"""The vehicle of the simulated logs (the scenario defaults), for the command line."""
CONSTANT = {"sigma": {"kind": "constant", "value": 0.0875}, "i_L": {"kind": "constant", "value": 0.10},
            "i_R": {"kind": "constant", "value": 0.04}}


def _identify(path, **kw):
    d = read_log(path)
    return identify_slip(d["t"], d["x"], d["y"], d["theta"], d["omega_L"], d["omega_R"], **kw)


def test_noise_free_log_is_identified_exactly(tmp_path):
    """Without noise the lifted least squares is exact (chord-corrected ZOH model)."""
    log = tmp_path / "log.csv"
    simulate_example_log(log, slip=CONSTANT, duration=8.0, noise=(0.0, 0.0, 0.0))
    w = _identify(log, bootstrap=0).windows[0]
    assert abs(w.sigma - 0.0875) < 1e-6 and abs(w.i_L - 0.10) < 1e-6 and abs(w.i_R - 0.04) < 1e-6


def test_noisy_log_recovers_known_slip_to_stated_accuracy(tmp_path):
    """2 mm / 0.2 deg pose noise, 20 s figure-eight: sigma within 0.003, i within 0.005, and the
    bootstrap standard errors cover the truth (within 4 standard errors)."""
    log = tmp_path / "log.csv"
    simulate_example_log(log, slip=CONSTANT, duration=20.0, seed=3)
    w = _identify(log, bootstrap=60, seed=1).windows[0]
    for name, truth in (("sigma", 0.0875), ("i_L", 0.10), ("i_R", 0.04)):
        est, se = getattr(w, name), getattr(w, f"{name}_se")
        assert abs(est - truth) < (0.003 if name == "sigma" else 0.005), name
        assert 0 < se < 0.01 and abs(est - truth) < 4 * se + 1e-4, name


@pytest.mark.slow  # long: `make verify` runs it, `make test` keeps a faster sample of the same check
def test_piecewise_windows_and_scenario_output(tmp_path, capsys):
    """The example (sigma steps 0.05 -> 0.10 at 15 s) with two windows; the scenario it writes
    loads with a step profile at the window boundary."""
    log = tmp_path / "run.csv"
    out = tmp_path / "identified.toml"
    simulate_example_log(log, seed=2)
    argv = [str(log), "--windows", "2", "--bootstrap", "10", "--out", str(out), *VEHICLE]
    code, _, err = run_main(identify.main, argv, capsys)
    assert code == 0, err
    s = load_scenario(out)
    sig = s.slip["sigma"]
    assert sig.kind == "step" and sig.params["time"] == pytest.approx(15.0)
    assert sig.params["before"] == pytest.approx(0.05, abs=0.004)
    assert sig.params["after"] == pytest.approx(0.10, abs=0.004)
    assert s.slip["i_L"].params["before"] == pytest.approx(0.08, abs=0.006)
    assert s.estimate.mode == "exact"


GOOD = "t,x,y,theta,omega_L,omega_R\n" + "".join(f"{0.01 * k},{0.01 * k},0,0,3,3\n" for k in range(30))


@pytest.mark.parametrize("content, message", [
    pytest.param(None, "cannot read", marks=pytest.mark.slow),
    pytest.param("t,x,y,theta,omega_L\n1,2,3,4,5\n", "column 'omega_R' missing", marks=pytest.mark.slow),
    pytest.param(GOOD.replace("0.05,0.05", "0.01,0.05", 1), "time not strictly increasing", marks=pytest.mark.slow),
    (GOOD.replace("0.1,0.1,0", "0.1,nan,0", 1), "not a finite number"),
    pytest.param(GOOD.replace("0.1,0.1,0", "0.1,abc,0", 1), "not a number", marks=pytest.mark.slow),
    pytest.param("t,x,y,theta,omega_L,omega_R\n0,0,0,0,1,1\n", "need at least 20", marks=pytest.mark.slow),
])
def test_bad_log_is_one_line_error_exit_2(tmp_path, content, message, capsys):
    log = tmp_path / "log.csv"
    if content is not None:
        log.write_text(content)
    out = tmp_path / "out.toml"
    code, _, err = run_main(identify.main, [str(log), "--out", str(out), *VEHICLE], capsys)
    assert code == 2
    assert err.startswith("error: ") and err.count("\n") == 1 and message in err, err
    assert not out.exists()


def test_read_log_accepts_unicode_column_names(tmp_path):
    log = tmp_path / "log.csv"
    log.write_text(GOOD.replace("theta,omega_L,omega_R", "θ,ω_L,ω_R"))
    d = read_log(log)
    assert d["omega_R"][0] == 3.0 and len(d["t"]) == 30
    assert np.all(np.diff(d["t"]) > 0)
