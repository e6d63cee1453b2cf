"""Identification of the slip model (signed i, chi, heading terms of sigma) and the scenario it writes."""
import math

import numpy as np
import pytest

from tests.conftest import run_main
from tuning import identify
from tuning.identify import read_log, simulate_example_log, skip_start
from tuning.log_path import fit_path
from tuning.slip_identification import identify_slip
from verify.sim.scenario import load_scenario

SLOPE = {"sigma": {"kind": "constant", "value": 0.03}, "i_L": {"kind": "constant", "value": 0.06},
         "i_R": {"kind": "constant", "value": -0.12}, "heading": {"sigma_cos": 0.05, "sigma_sin": -0.08}}
CIRCLE = {"trajectory": {"kind": "circle", "radius": 5.0, "omega": 0.2},
          "initial_pose": {"x": 0.0, "y": 5.0, "theta_deg": 0.0}}


def _identify(path, **kw):
    d = read_log(path)
    return identify_slip(d["t"], d["x"], d["y"], d["theta"], d["omega_L"], d["omega_R"], **kw)


@pytest.fixture(scope="module")
def slope_log(tmp_path_factory):
    """20 s figure-eight, 2 mm / 0.2 deg pose noise, skid-steer chi = 1.8, inner-wheel-like i_R < 0,
    sigma = 0.03 + 0.05 cos(theta) - 0.08 sin(theta)."""
    path = tmp_path_factory.mktemp("slope") / "log.csv"
    simulate_example_log(path, slip=SLOPE, duration=20.0, seed=3, vehicle={"icr_expansion": 1.8},
                         estimate={"mode": "exact", "icr_expansion": 1.8})
    return path


def test_noisy_log_recovers_signed_slip_chi_and_heading_terms(slope_log):
    """Tolerances: i within 0.006, chi within 0.02, sigma and its heading terms within 0.006;
    every error within 4 bootstrap standard errors, none on a bound."""
    ident = _identify(slope_log, sigma_model="heading", bootstrap=20, seed=1)
    w = ident.windows[0]
    truth = {"i_L": 0.06, "i_R": -0.12, "chi": 1.8, "sigma": 0.03, "sigma_cos": 0.05, "sigma_sin": -0.08}
    tol = {"i_L": 0.006, "i_R": 0.006, "chi": 0.02, "sigma": 0.006, "sigma_cos": 0.006, "sigma_sin": 0.006}
    assert set(ident.fitted) == set(truth) and w.at_bound == ()
    for name, value in truth.items():
        err = w.value(name) - value
        assert abs(err) < tol[name], (name, w.value(name))
        assert 0 < w.se(name) and abs(err) < 4 * w.se(name) + 1e-4, (name, err, w.se(name))


def test_noise_free_slope_log_is_identified_exactly(tmp_path):
    log = tmp_path / "log.csv"
    simulate_example_log(log, slip=SLOPE, duration=8.0, noise=(0.0, 0.0, 0.0), vehicle={"icr_expansion": 1.8})
    w = _identify(log, sigma_model="heading", bootstrap=0).windows[0]
    for name, value in {"i_L": 0.06, "i_R": -0.12, "chi": 1.8, "sigma": 0.03, "sigma_cos": 0.05,
                        "sigma_sin": -0.08}.items():
        assert abs(w.value(name) - value) < 1e-4, (name, w.value(name))


def test_negative_inner_wheel_slip_is_not_a_false_zero(tmp_path):
    """Clockwise 5 m circle, the right (inner) wheel at i_R = -0.139, chi held at the true 2.0:
    the fit returns the negative slip with a non-zero standard error, away from any bound (the old
    0 <= i bound returned 0.0000 +- 0.0000 here)."""
    log = tmp_path / "circle.csv"
    slip = {"sigma": {"kind": "constant", "value": 0.03}, "i_L": {"kind": "constant", "value": 0.07},
            "i_R": {"kind": "constant", "value": -0.139}}
    simulate_example_log(log, slip=slip, duration=20.0, seed=5, vehicle={"icr_expansion": 2.0},
                         estimate={"mode": "exact", "icr_expansion": 2.0}, **CIRCLE)
    w = _identify(log, sigma_model="constant", icr_expansion=2.0, bootstrap=20, seed=1).windows[0]
    assert w.i_R == pytest.approx(-0.139, abs=0.006) and w.i_L == pytest.approx(0.07, abs=0.006)
    assert 1e-4 < w.i_R_se < 0.01 and "i_R" not in w.at_bound
    # chi free on one circle: i and chi are not separable, and the error bars say so.
    free = _identify(log, sigma_model="constant", bootstrap=10, seed=1).windows[0]
    assert free.chi_se > 10 * w.i_R_se


@pytest.mark.slow  # long: `make verify` runs it, `make test` keeps a faster sample of the same check
def test_cli_skips_the_start_and_writes_the_logs_circle_and_vehicle(tmp_path, capsys):
    log = tmp_path / "circle.csv"
    out = tmp_path / "identified.toml"
    slip = {"sigma": {"kind": "constant", "value": 0.03}, "i_R": {"kind": "constant", "value": -0.1},
            "slope": {"downhill_deg": -90.0, "sigma_amplitude": 0.1}}
    start = dict(CIRCLE, initial_pose={"x": 0.3, "y": 4.6, "theta_deg": 20.0})  # approach first
    simulate_example_log(log, slip=slip, duration=25.0, seed=6, vehicle={"icr_expansion": 2.0},
                         estimate={"mode": "exact", "icr_expansion": 2.0}, **start)
    code, _, err = run_main(identify.main, [str(log), "--skip", "5", "--icr-expansion", "2.0", "--bootstrap", "5",
                                            "--out", str(out), "--wheel-radius", "0.3", "--track-width", "1"], capsys)
    assert code == 0, err
    s = load_scenario(out)
    d = skip_start(read_log(log), 5.0)
    assert s.initial_pose == pytest.approx((d["x"][0], d["y"][0], d["theta"][0]))
    assert s.trajectory.kind == "circle" and s.trajectory.radius == pytest.approx(5.0, abs=0.02)
    assert s.trajectory.omega == pytest.approx(0.2, rel=0.02) and s.duration == pytest.approx(20.0, abs=0.011)
    assert s.vehicle.icr_expansion == 2.0 and s.estimate.icr_expansion == 2.0
    assert s.slip["i_R"].params["value"] == pytest.approx(-0.1, abs=0.01)
    assert s.slip_heading.sigma_cos == pytest.approx(0.1, abs=0.01)  # 0.1 sin(theta + 90 deg) = 0.1 cos(theta)
    assert s.controller.rate_hz == 100.0
    ref = s.trajectory.reference(np.array([0.0]))[0]
    assert math.hypot(ref[0] - d["x"][0], ref[1] - d["y"][0]) < 0.05


@pytest.mark.parametrize("args, message", [
    pytest.param(["--skip", "-1"], "--skip -1: must be", marks=pytest.mark.slow),
    pytest.param(["--skip", "1000"], "--skip 1000: leaves 0 samples", marks=pytest.mark.slow),
    (["--sigma-model", "cubic"], "--sigma-model 'cubic'"),
    (["--icr-expansion", "9"], "--icr-expansion 9: must lie in"),
    (["--icr-expansion", "wide"], "--icr-expansion 'wide'"),
])
def test_bad_options_are_one_line_errors(tmp_path, args, message, capsys):
    log = tmp_path / "log.csv"
    log.write_text("t,x,y,theta,omega_L,omega_R\n" + "".join(f"{0.01 * k},{0.01 * k},0,0,3.3,3.3\n" for k in range(50)))
    out = tmp_path / "out.toml"
    code, _, err = run_main(identify.main, [str(log), "--out", str(out), "--wheel-radius", "0.3", "--track-width", "1",
                                            *args], capsys)
    assert code == 2 and err.count("\n") == 1 and message in err, err
    assert not out.exists()


def test_fit_path_line_circle_and_waypoints():
    t = np.linspace(0, 20, 401)
    line, _ = fit_path(t, 2 + 0.8 * t * math.cos(0.3), 1 + 0.8 * t * math.sin(0.3), 0 * t + 0.3)
    assert line.kind == "line" and line.params()["heading_deg"] == pytest.approx(math.degrees(0.3))
    a = 0.25 * t + 0.4
    circle, _ = fit_path(t, 1 + 4 * np.sin(a), -2 + 4 * np.cos(a), -a)
    assert circle.kind == "circle" and circle.radius == pytest.approx(4.0) and circle.omega == pytest.approx(0.25)
    assert circle.reference(np.array([0.0]))[0, :2] == pytest.approx([1 + 4 * math.sin(0.4), -2 + 4 * math.cos(0.4)])
    eight, _ = fit_path(t, 2 * np.sin(0.3 * t), np.sin(0.6 * t), 0 * t)
    assert eight.kind == "waypoints" and eight.closed is False
