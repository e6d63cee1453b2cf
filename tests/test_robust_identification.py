"""Robust slip identification (Huber regression in cvxpy, tuning.slip_identification fit="robust"):
2 % of a 30 s log's poses replaced by 0.5 m outliers leave sigma, i_L, i_R within 2 standard
errors of the clean log's fit; plain least squares beside it is moved."""
import numpy as np
import pytest

from tuning import identify
from tuning.slip_identification import FITS, _Lift, _Model, _samples, identify_slip
from verify.sim.run_log import read_log

SLIP = {"sigma": {"kind": "constant", "value": 0.08}, "i_L": {"kind": "constant", "value": 0.08},
        "i_R": {"kind": "constant", "value": 0.05}}


@pytest.fixture(scope="module")
def logs(tmp_path_factory):
    path = tmp_path_factory.mktemp("robust") / "log.csv"
    identify.simulate_example_log(path, slip=SLIP, duration=30.0)  # figure-eight, 2 mm / 0.2 deg noise
    clean = read_log(path)
    rng = np.random.default_rng(7)
    hit = rng.choice(clean["t"].size, size=round(0.02 * clean["t"].size), replace=False)
    angle = rng.uniform(0.0, 2 * np.pi, hit.size)
    dirty = {k: v.copy() for k, v in clean.items()}
    dirty["x"][hit] += 0.5 * np.cos(angle)  # a GNSS fix 0.5 m off: the position only
    dirty["y"][hit] += 0.5 * np.sin(angle)
    return clean, dirty


def fit(data, how, bootstrap=0):
    model, fit_chi = identify.choose_sigma_model(data, 0.3)  # what the CLI picks: "full", chi fitted
    return identify_slip(data["t"], data["x"], data["y"], data["theta"], data["omega_L"], data["omega_R"],
                         sigma_model=model, icr_expansion=None if fit_chi else 1.0, bootstrap=bootstrap,
                         fit=how).windows[0]


def test_outliers_do_not_move_the_robust_fit(logs):
    clean, dirty = logs
    robust_clean, robust_dirty = fit(clean, "robust", bootstrap=40), fit(dirty, "robust")
    ls_clean, ls_dirty = fit(clean, "least_squares", bootstrap=40), fit(dirty, "least_squares")
    for name in ("sigma", "i_L", "i_R"):
        assert abs(robust_dirty.value(name) - robust_clean.value(name)) <= 2 * robust_clean.se(name), name
        assert abs(robust_dirty.value(name) - ls_clean.value(name)) <= 2 * ls_clean.se(name), name
        assert abs(robust_clean.value(name) - SLIP[name]["value"]) <= 3 * robust_clean.se(name), name
    shift = max(abs(ls_dirty.value(n) - ls_clean.value(n)) / ls_clean.se(n) for n in ("sigma", "i_L", "i_R"))
    assert shift > 2  # least squares is moved by the same outliers


def test_the_lift_reproduces_the_model(logs):
    """A z of the lifted columns equals the model's own prediction for any parameter set."""
    clean, _ = logs
    theta = np.unwrap(clean["theta"])
    s, _ = _samples(clean["t"], theta, clean["omega_L"], clean["omega_R"], 10)
    free = ["i_L", "i_R", "chi", "sigma", "sigma_cos", "sigma_sin", "creep_cos", "creep_sin"]
    model = _Model(0.3, 1.0, free, {}, 0.05)
    lift = _Lift(model, s, np.zeros((s["dt"].shape[0], 3)))
    p = dict(zip(free, (0.07, -0.12, 1.8, 0.05, -0.02, 0.03, 0.01, -0.02)))
    aL, aR, chi = 1 - p["i_L"], 1 - p["i_R"], p["chi"]
    beta = [p[k] for k in ("sigma", "sigma_cos", "sigma_sin")]
    z = np.array([aL, *(aL * b for b in beta), aL / chi, aR, *(aR * b for b in beta), aR / chi,
                  p["creep_cos"], p["creep_sin"]])
    predicted = model.predict(np.array([p[k] for k in free]), s) * model.weights
    assert np.allclose(lift.matrix(p["i_L"], p["i_R"]) @ z, predicted.ravel(), rtol=1e-10, atol=1e-13)
    assert np.allclose(lift.parameters(z), [p[k] for k in free])


def test_identify_cli_fits_robustly_by_default():
    assert identify.parse_args(["log.csv"]).fit == "robust"
    assert set(FITS) == {"robust", "least_squares"}
