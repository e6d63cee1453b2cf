"""verify/sim/ground_slip.py and tuning/slope_identification.py: a sloped ground drives the kinematic plant through
the slip model of derivations/slope_model.py, and identify fits that model back from a log."""
import math
import tomllib

import numpy as np
import pytest

from common.errors import UserError
from derivations.slope_model import COEFFICIENT_NAMES, plane_gravity_numeric, plant_rates_numeric
from tuning.slope_identification import identify_slope
from verify.sim.ground_slip import KINEMATIC_PRIOR, PLANE_TERMS
from verify.sim.plant import rk4
from verify.sim.run_log import read_log, write_log
from verify.sim.scenario import SCENARIO_DIR, dump_scenario, load_scenario, parse_scenario
from verify.sim.simulate import simulate

TRUTH = {"sigma_0": 0.01, "a_s": 0.0, "a_g": 0.12, "k_0": 0.6, "i_0": 0.02}


def racetrack(duration=6.0, **slip_model):
    return load_scenario(SCENARIO_DIR / "line_arc_racetrack.toml").with_(
        duration=duration, controller={"rate_hz": 20.0}, ground={"slope_deg": 12.0, "downhill_deg": -60.0},
        vehicle={"wheel_radius": 0.15, "track_width": 0.55},
        slip={"sigma": {"kind": "constant", "value": 0.0}, "i_R": {"kind": "constant", "value": 0.0},
              "model": slip_model})


def test_the_kinematic_plant_is_the_slope_model_on_the_plane():
    """The simulator's poses = RK4 of derivations.slope_model's own plant (gravity at each stage's heading)
    driven by the wheel speeds the simulator applied."""
    s = racetrack(**(TRUTH | {"a_s": 0.04}))
    [(batch, j)] = simulate([s])
    coef = s.ground_model.as_tuple()
    slope, down = math.radians(12.0), math.radians(-60.0)
    f, h, n = plant_rates_numeric(), 1 / 20.0 / s.simulation.substeps, s.simulation.substeps
    pose = np.array(s.initial_pose, dtype=float)
    worst = 0.0
    for k in range(len(batch.t) - 1):
        wl, wr = batch.wl[j, k], batch.wr[j, k]

        def rate(p, _, wl=wl, wr=wr):
            gx, gy, _ = plane_gravity_numeric()(slope, down, p[2])
            return np.array([float(np.asarray(e)) for e in f(p[2], wl, wr, gx, gy, 0.15, 0.55, *coef, 0.05)])

        pose = rk4(rate, pose, lambda i: None, h, n)
        worst = max(worst, float(np.max(np.abs(pose - [batch.x[j, k + 1], batch.y[j, k + 1], batch.theta[j, k + 1]]))))
    assert worst < 1e-9


def test_an_empty_model_table_is_the_prior_and_the_file_round_trips():
    s = racetrack()
    assert s.ground_model.as_tuple() == tuple(KINEMATIC_PRIOR[k] for k in COEFFICIENT_NAMES)
    assert s.true_icr_expansion == pytest.approx(1 / KINEMATIC_PRIOR["k_0"]) == s.believed_icr_expansion
    assert parse_scenario(tomllib.loads(dump_scenario(s, defaults=False))) == s
    flat = s.with_(slip={"model": None})
    assert flat.ground_slip is None and flat.true_icr_expansion == 1.0  # the ground then shapes the plan only


@pytest.mark.parametrize("changes, words", [
    ({"slip": {"model": {"a_c": 0.1}}}, ("slip.model", "a_c = 0.1", "kinematic plant steps")),
    ({"vehicle": {"icr_expansion": 2.0}}, ("vehicle.icr_expansion", "1 / slip.model.k_0")),
    ({"slip": {"model": {"k_0": 5.0}}}, ("slip.model.k_0", "must be")),
])
def test_what_the_kinematic_plant_cannot_step_is_one_line(changes, words):
    table = {"name": "x", "duration": 1.0, "trajectory": {"kind": "circle"}, "controller": {"variant": "exact"},
             "initial_pose": {"x": 0, "y": 0, "theta_deg": 0}, "ground": {"slope_deg": 12.0},
             "slip": {"model": {}}}
    for key, value in changes.items():
        table[key] = {**table.get(key, {}), **value}
    with pytest.raises(UserError) as err:
        parse_scenario(table)
    assert "\n" not in str(err.value) and all(w in str(err.value) for w in words), str(err.value)


@pytest.fixture(scope="module")
def logs(tmp_path_factory):
    """A 20 s noisy log of the racetrack on the slope, with and without the IMU columns; the scenario."""
    s = racetrack(duration=20.0, **TRUTH)
    [(batch, j)] = simulate([s])
    rng = np.random.default_rng(0)
    pose = [p[j] + 0.002 * rng.standard_normal(len(batch.t)) for p in (batch.x, batch.y, batch.theta)]
    gravity = plane_gravity_numeric()(math.radians(12.0), math.radians(-60.0), batch.theta[j])
    folder = tmp_path_factory.mktemp("logs")
    write_log(folder / "imu.csv", batch.t, *pose, batch.wl[j], batch.wr[j],
              [np.broadcast_to(g, batch.t.shape) for g in gravity])
    write_log(folder / "plain.csv", batch.t, *pose, batch.wl[j], batch.wr[j])
    (folder / "robot.toml").write_text(dump_scenario(s.with_(slip={"model": None})))
    return folder


def test_identify_writes_the_model_on_the_ground_it_was_told(logs, tmp_path, capsys):
    from tuning.identify import main

    out = tmp_path / "slip.toml"
    main([str(logs / "plain.csv"), "--template", str(logs / "robot.toml"), "--slope-deg", "12", "--downhill-deg",
          "-60", "--keep-template-path", "--bootstrap", "5", "--out", str(out)])
    written = load_scenario(out)
    assert (written.ground.slope_deg, written.ground.downhill_deg) == (12.0, -60.0)
    assert written.ground_model.k_0 == pytest.approx(TRUTH["k_0"], abs=0.01) and written.ground_model.a_s == 0.0
    assert "gravity from the ground plane" in capsys.readouterr().out
    for option, value in (("--sigma-model", "constant"), ("--icr-expansion", "1.5")):  # refused, not ignored
        with pytest.raises(UserError, match=f"{option} {value}: the log is on a slope"):
            main([str(logs / "imu.csv"), "--template", str(logs / "robot.toml"), option, value, "--out", str(out)])
    with pytest.raises(UserError, match="a_q: not in the slip model"):
        main([str(logs / "plain.csv"), "--template", str(logs / "robot.toml"), "--slope-deg", "12",
              "--coefficients", "a_g,a_q", "--out", str(out)])

    assert written.estimate.mode == "exact"  # the kinematic controller believes the fitted model exactly


def test_identify_on_a_physics_template_writes_the_field_loop_with_the_model_as_its_prior(logs, tmp_path):
    """On the physics plant [slip.model] is what the controller believes: the written file runs the IMU field
    loop with the fitted model as the estimator's prior, and codegen puts that prior in the firmware."""
    from codegen.generate import sources
    from tuning.identify import main

    robot = load_scenario(logs / "robot.toml")
    template = tmp_path / "physics.toml"
    template.write_text(dump_scenario(robot.with_(plant="physics", estimate={"mode": "none"})))
    out = tmp_path / "slip.toml"
    main([str(logs / "imu.csv"), "--template", str(template), "--keep-template-path", "--bootstrap", "0",
          "--out", str(out)])
    written = load_scenario(out)
    assert (written.plant, written.estimate.mode, written.estimate.prior) == ("physics", "imu", "model")
    assert written.slip.model.k_0 == pytest.approx(TRUTH["k_0"], abs=0.01)
    header = sources(slip_scenario=out)["antislip_smc_gains.h"]
    tuned = header[header.index("#define ASMC_TUNED_SLOPE_ESTIMATOR_PARAMS"):]
    assert f"ASMC_LITERAL({written.slip.model.k_0!r})" in tuned.split("}")[0]  # the prior means' block
    assert "slip.toml: its [slip.model] as the prior means" in header


def test_identify_fits_the_model_back_from_a_log_with_or_without_the_imu(logs):
    log = read_log(logs / "imu.csv")
    imu = np.stack([log["g_x"], log["g_y"], log["g_z"]], axis=1)
    args = (log["t"], log["x"], log["y"], log["theta"], log["omega_L"], log["omega_R"], 0.15, 0.55)
    fit = identify_slope(*args, gravity=imu, bootstrap=30, seed=1)
    plane = identify_slope(*args, slope=math.radians(12.0), downhill=math.radians(-60.0), bootstrap=0)
    assert set(fit.fitted) == set(PLANE_TERMS) - {"a_s"} and fit.held == ("a_s",)  # one speed: a_s is a_g
    for k in fit.fitted:
        assert abs(fit.values[k] - TRUTH[k]) <= 2 * fit.se[k], (k, fit.values[k], fit.se[k])
        assert abs(plane.values[k] - fit.values[k]) <= 0.2 * fit.se[k]  # the IMU saw the plane (at the true heading)
    with pytest.raises(UserError, match="a_q: not in the slip model"):
        identify_slope(*args, candidates=("a_q",), bootstrap=0)
