"""The MuJoCo plant: the model behaves (flat straight run, slope creep, effective track), the
generated C closes the loop on it, scenario fields and CLI errors, and the committed report."""
import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from common.errors import UserError
from verify.sim.scenario import dump_scenario, load_scenario, parse_scenario

mujoco = pytest.importorskip("mujoco", reason="mujoco is not installed: pip install -e '.[physics]' (make does)")

from verify.physics import checks  # noqa: E402 (after the skip)
from verify.physics.closed_loop import run  # noqa: E402
from verify.physics.model import mjcf  # noqa: E402
from verify.physics.report import GENERATED, SCENARIOS, base_scenario, off_path  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
CREEP_STATED = {0.5: 0.057, 1.0: 0.028, 1.5: 0.019}
"""sigma on the contour line of a 10 deg slope, as stated in verify/physics/checks.py and docs/physics.md."""


def test_flat_straight_run_does_not_slip():
    i, sigma = checks.straight(1.0, 0.0, 0.001)
    assert abs(i) < 0.005  # nothing resists rolling: the servo's tracking error only
    assert abs(sigma) < 1e-6


@pytest.mark.parametrize("speed", sorted(CREEP_STATED))
def test_slope_creep_matches_the_stated_sigma(speed):
    i, sigma = checks.straight(speed, checks.CREEP_SLOPE, 0.001)
    assert sigma == pytest.approx(CREEP_STATED[speed], rel=0.08)
    assert abs(i) < 0.005


def test_creep_is_a_speed_and_independent_of_the_timestep():
    sig = {dt: checks.straight(1.0, checks.CREEP_SLOPE, dt)[1] for dt in checks.TIMESTEPS}
    assert sig[checks.TIMESTEPS[0]] == pytest.approx(sig[checks.TIMESTEPS[1]], rel=0.01)
    slow = checks.straight(0.5, checks.CREEP_SLOPE, 0.001)[1]
    assert 0.5 * slow == pytest.approx(1.0 * sig[checks.TIMESTEPS[0]], rel=0.05)  # sigma v constant


def test_skid_steer_turns_with_twice_the_track():
    from verify.sim.plant import DEFAULT_VEHICLE

    skid, _ = checks.effective_track(0.001)
    diff, _ = checks.effective_track(0.001, DEFAULT_VEHICLE.replaced(drive="differential"))
    assert skid == pytest.approx(2.0, rel=0.05)  # b (1 + L^2 / b^2) for L = b = 1 m
    assert diff == pytest.approx(1.0, rel=0.05)


def test_mjcf_is_deterministic_and_follows_the_vehicle():
    from verify.sim.plant import DEFAULT_VEHICLE
    from verify.sim.scenario import Ground, PhysicsSettings

    a = mjcf(DEFAULT_VEHICLE, Ground(10.0), PhysicsSettings())
    assert a == mjcf(DEFAULT_VEHICLE, Ground(10.0), PhysicsSettings())
    model = mujoco.MjModel.from_xml_string(a)
    assert sum(model.body_mass) == pytest.approx(DEFAULT_VEHICLE.mass)
    assert np.linalg.norm(model.opt.gravity) == pytest.approx(9.81)
    assert math.degrees(math.acos(-model.opt.gravity[2] / 9.81)) == pytest.approx(10.0)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    com = data.subtree_com[model.body("chassis").id]
    assert com[2] == pytest.approx(DEFAULT_VEHICLE.com_height, abs=1e-9)


@pytest.fixture(scope="module")
def build_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("physics_build")


def test_slow_start_body_follows_its_wheels_at_either_timestep():
    """A wheel ramp from rest on flat ground, fast or slow: the body follows its wheels, a little behind
    (longitudinal slip), the same at both timesteps. Before the drive became a PI loop on MuJoCo's
    Euler step, the stiff servo under the implicit integrator moved the body 2.8x (1 ms) and 1.9x
    (0.5 ms) faster than its wheels on the slow ramp: this test fails on that model."""
    body, wheel = checks.slow_start(accel=5.0)
    assert abs(wheel - 1.0) < 0.01 and abs(body - wheel) < 0.05
    slow = {dt: checks.slow_start(dt) for dt in checks.TIMESTEPS}
    ratios = [b / w for b, w in slow.values()]
    assert all(abs(w - checks.SLOW_RAMP) < 0.01 for _, w in slow.values())
    assert all(0.95 < r <= 1.0 for r in ratios), ratios
    assert abs(ratios[0] - ratios[1]) < 0.005, ratios


def test_wheel_speed_loop_has_no_steady_error_in_a_turn():
    """The PI drive: in the skid-steer turn (about 176 N m per wheel) the wheels turn at the commanded
    speeds, so the effective track from the commanded speeds is the one from the actual speeds."""
    actual, commanded = checks.effective_track(0.001)
    assert commanded == pytest.approx(actual, rel=0.002)


def test_timestep_above_the_drive_stability_bound_is_a_one_line_error():
    from verify.physics.model import MAX_TIMESTEP
    from verify.sim.plant import DEFAULT_VEHICLE
    from verify.sim.scenario import Ground, PhysicsSettings

    mjcf(DEFAULT_VEHICLE, Ground(), PhysicsSettings(timestep=MAX_TIMESTEP))
    with pytest.raises(UserError, match=re.escape("physics.timestep: 0.003 s is above 0.002 s")):
        mjcf(DEFAULT_VEHICLE, Ground(), PhysicsSettings(timestep=0.003))


def test_short_closed_loop_with_the_generated_c(build_dir):
    """6 s on the 10 deg contour line: the C law runs, and knowing sigma removes most of the offset."""
    base = base_scenario("contour_10deg").with_(duration=6.0)
    plain = run(base, build_dir=build_dir)
    assert plain.x.shape == (1, 601) and not plain.singular.any()
    sigma = float(np.mean(plain.sigma[0, 300:]))  # measured on the plant
    assert 0.02 < sigma < 0.04
    from verify.sim.slip_profiles import Profile

    known = run(base.with_(slip={"sigma": Profile("constant", {"value": sigma})}, estimate={"mode": "exact"}),
                build_dir=build_dir)
    e_plain, e_known = abs(off_path(plain)[-1]), abs(off_path(known)[-1])
    assert e_plain > 0.005
    assert e_known < e_plain / 3
    assert np.all(known.sigma_est[0] == sigma)


def test_believed_heading_terms_reach_the_controller_at_the_measured_heading(build_dir):
    """A [slip] heading term the controller is told (e.g. identified from a log) is evaluated at the
    measured heading each period, as in the kinematic simulator."""
    from verify.sim.slip_profiles import Profile, parse_heading

    s = base_scenario("circle5m_flat").with_(duration=2.0, slip={"sigma": Profile("constant", {"value": 0.01})},
                                               slip_heading=parse_heading({"sigma_sin": 0.05}),
                                               estimate={"mode": "exact"})
    r = run(s, build_dir=build_dir)
    assert np.allclose(r.sigma_est[0], 0.01 + 0.05 * np.sin(r.theta[0]), atol=1e-12)
    assert np.ptp(r.sigma_est[0]) > 0.01  # the robot turned: the belief changed with the heading


def test_online_c_estimator_in_the_loop_follows_the_measured_sigma(build_dir):
    """8 s on the 10 deg contour line with sigma not given: the generated C estimator runs each period,
    its sigma moves from its prior 0 to the sigma the plant shows, and it is exactly the estimator fed
    the pose measured at each tick and the wheel speeds applied over the period before it."""
    from codegen.binding import OnlineEstimator
    from derivations.estimator_numeric import DEFAULT_ESTIMATOR
    from verify.physics.closed_loop import controller_library

    s = base_scenario("contour_10deg", variant="online").with_(duration=8.0)
    assert s.estimate.mode == "online" and s.estimate.online != DEFAULT_ESTIMATOR
    log = {}
    r = run(s, build_dir=build_dir, log=log)
    assert np.all(log["estimator_codes"] == 0)
    measured = float(np.mean(r.sigma[0, -200:]))
    assert 0.02 < measured < 0.04
    assert r.sigma_est[0, 0] == 0.0
    assert abs(r.sigma_est[0, -1] - measured) < 0.2 * measured
    assert np.all(np.abs(log["i_est"]) < 1e-3)  # the file holds the i prior
    # The contract: replayed offline through the same C, the estimate is identical.
    veh = s.vehicle
    est = OnlineEstimator(controller_library(build_dir), s.estimate.online,
                          (veh.wheel_radius, veh.track_width * s.estimate.icr_expansion))
    replay = [est.update((r.x[0, k], r.y[0, k], r.theta[0, k]),
                         (r.wl[0, k - 1], r.wr[0, k - 1]) if k else (0.0, 0.0), 0.01)[1][0] for k in range(len(r.t))]
    np.testing.assert_array_equal(replay, r.sigma_est[0])


def test_recovery_steps_are_counted_in_the_physics_loop(build_dir):
    """Started 1 m ahead of the reference (1 + c X_e < 0): the hard stop gives zero commands, the
    recovery blend (asmc_control_recover) none, and counts its recovering steps."""
    base = base_scenario("contour_10deg").with_(duration=3.0, initial_pose=(1.0, 0.0, 0.0))
    stop = run(base, build_dir=build_dir)
    blend = run(base.with_(controller={"recovery": {"mode": "blend"}}), build_dir=build_dir)
    assert stop.singular[0, 0] and stop.singular.sum() > 10 and not stop.recovering.any()
    assert not blend.singular.any()
    assert blend.recovering[0, 0] and 10 < blend.recovering.sum() < len(blend.t)
    assert np.all(blend.blend[0][blend.recovering[0]] == 0.0)


def test_ramp_limits_the_wheel_commands_in_the_physics_loop(build_dir):
    """Standing start with the aids but a reference leaving at full speed, 3 s: asmc_ramp is active, and
    no wheel command changes by more than accel_limit * T at the surface from one period to the next."""
    s = load_scenario(SCENARIOS / "standing_start_15deg_mu04_aids.toml")
    s = s.with_(duration=3.0, trajectory=s.trajectory.inner)  # the file's soft start leaves the ramp idle
    log = {}
    r = run(s, build_dir=build_dir, log=log)
    accel, R = s.controller.accel_limit, s.vehicle.wheel_radius
    assert np.isfinite(accel) and r.ramped.sum() > 10
    wheels = np.vstack([[0.0, 0.0], np.stack([r.wl[0], r.wr[0]], 1)])
    change = R * np.abs(np.diff(wheels, axis=0)).max(axis=1)
    assert np.all(change <= accel / s.controller.rate_hz * (1 + 1e-9))
    assert set(np.unique(log["ramp_codes"])) <= {0, 2}  # ASMC_OK, ASMC_RAMPED


def test_turn_limit_keeps_the_standing_start_on_15_deg_on_its_path(build_dir):
    """Standing start on 15 deg, friction 0.4, 15 s, shipped gains: with the file's aids (asmc_turn_limit among them)
    the robot stays within 0.2 m of the path and no wheel slips more than 10 %; the same aids without
    the turn limit let the law answer the first creep with a turn on the spot that slides the robot
    off the path (the report runs the full 40 s)."""
    from verify.physics.report import shipped_gains, summary

    s = load_scenario(SCENARIOS / "standing_start_15deg_mu04_aids.toml").with_(
        duration=15.0, controller={"gains": shipped_gains()})  # as the report runs it
    assert math.isfinite(s.controller.turn_limit)
    out = {}
    for label, case in (("aids", s), ("no turn limit", s.with_(controller={"turn_limit": math.inf}))):
        log = {}
        r = run(case, build_dir=build_dir, log=log)
        out[label] = summary(r, log), log
    aids, log = out["aids"]
    assert aids["max_offpath"] <= 0.2 and aids["max_wheel_slip"] <= 0.10 and aids["max_side_spin"] <= 0.10
    assert log["turn_limited"].sum() > 10
    assert out["no turn limit"][0]["max_offpath"] > 0.5
    assert not out["no turn limit"][1]["turn_limited"].any()


def test_campaign_metrics_are_the_simulators_metrics(build_dir):
    from verify.physics import campaign_metrics
    from verify.sim.metrics import METRICS

    s = base_scenario("circle5m_flat").with_(duration=1.0)
    [row] = campaign_metrics([s], build_dir=build_dir)
    assert set(METRICS) <= set(row) and {"final_err", "max_off_path"} <= set(row)
    assert all(isinstance(v, float) for v in row.values())
    assert 0 <= row["final_err"] <= row["max_off_path"] < 0.05


def test_shipped_physics_scenarios_load_and_round_trip(tmp_path):
    paths = sorted(SCENARIOS.glob("*.toml"))
    assert len(paths) == 23  # 8 uncompensated, 5 online, 7 field loop (imu), the standing start with aids, rollover x2
    for p in paths:
        s = load_scenario(p)
        assert s.plant == "physics" and s.name == p.stem
        out = tmp_path / p.name
        out.write_text(dump_scenario(s))
        assert load_scenario(out) == s or dump_scenario(load_scenario(out)) == dump_scenario(s)


BASE = {"name": "t", "duration": 1.0, "plant": "physics",
        "trajectory": {"kind": "circle"}, "initial_pose": {"x": 0.0, "y": 1.0, "theta_deg": 0.0},
        "controller": {"variant": "exact"}}


@pytest.mark.parametrize("change, message", [
    ({"plant": "rigid"}, "plant: unknown plant 'rigid'"),
    ({"ground": {"slope_deg": 80.0}}, "ground.slope_deg: must be"),
    ({"ground": {"friction": 0.0}}, "ground.friction: must be > 0"),
    ({"ground": {"tilt": 1.0}}, "ground.tilt: unknown key"),
    ({"physics": {"timestep": 0.006}}, "physics.timestep: 0.006 s leaves fewer than 2 steps"),
    ({"physics": {"rolling_start": 1}}, "physics.rolling_start: expected true or false"),
    ({"vehicle": {"drive": "tracks"}}, "vehicle.drive: unknown drive 'tracks'"),
    ({"vehicle": {"mass": -1.0}}, "vehicle.mass: must be > 0"),
])
def test_bad_physics_fields_are_one_line_errors(change, message):
    with pytest.raises(UserError, match=re.escape(message)):
        parse_scenario({**BASE, **change})


def test_cli_errors_are_one_line(tmp_path, capsys):
    from common.cli import run as run_cli
    from verify.physics.__main__ import main

    bad = tmp_path / "bad.toml"
    bad.write_text('name = "b"\nduration = 1.0\nplant = "rigid"\n')
    for argv in (["run", str(tmp_path / "missing.toml")], ["run", str(bad)],
                 ["run", str(bad), "--json", str(bad / "x.json")]):
        assert run_cli(main, argv) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and err.startswith("error: "), err
    # The kinematic simulator's own CLI refuses a physics scenario in one line (a real process).
    proc = subprocess.run([sys.executable, "-m", "verify.sim.simulate",
                           str(SCENARIOS / "contour_10deg_uncompensated.toml")],
                          capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "python -m verify.physics run" in proc.stderr, proc.stderr


def test_committed_report_has_its_tables_and_figures():
    md = (GENERATED / "physics.md").read_text(encoding="utf-8")
    for heading in ("## Model checks", "## Closed loop, 40 s runs", "### Standing start", "### Timestep",
                    "### Where the paper's model departs", "### Online estimate and start-up aids",
                    "### Diagnostic: the previous gains", "### Sloped turns"):
        assert heading in md
    assert "| online estimate (C) |" in md and "| **with aids**, shipped gains |" in md
    figures = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", md)
    assert len(figures) == 5
    for name in figures:
        assert (GENERATED / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    field_loop = ["field_loop.md", "field_loop.json", "field_loop_circle.png"]  # verify.physics.field_loop_study's
    rollover = ["rollover.md", "rollover.json", "rollover.png"]  # verify.physics.rollover_study's
    yardstick = ["yardstick.md", "yardstick.json", "yardstick.png"]  # verify.physics.yardstick's
    assert sorted(p.name for p in GENERATED.iterdir()) == sorted(["physics.md", *figures, *field_loop, *rollover,
                                                                  *yardstick])
    from verify.campaign.plan import load_plan
    from verify.physics.report import PLAN

    cases = load_plan(PLAN).group("closed loop").cases
    for case in cases[:-1]:  # the last, the standing start, has its own section
        assert f"| {case} |" in md


@pytest.mark.slow
def test_committed_report_is_current(tmp_path, update):
    """Regenerates the whole report (about 2 min): byte-identical to the committed one."""
    import shutil

    from verify.physics.report import generate

    generate(tmp_path)
    if update:
        shutil.rmtree(GENERATED, ignore_errors=True)
        shutil.copytree(tmp_path, GENERATED)
        return
    for p in sorted(tmp_path.iterdir()):
        assert p.read_bytes() == (GENERATED / p.name).read_bytes(), \
            f"verify/physics/generated/{p.name} is stale: run pytest --update -m slow tests/test_physics.py"



@pytest.mark.slow
def test_committed_field_loop_study_is_current(tmp_path, update):
    """Reruns the field loop's targets (every case, about 30 s): byte-identical to the committed table, figure
    and JSON."""
    from verify.physics import field_loop_study

    assert field_loop_study.main(["--out", str(tmp_path)]) == 0
    for name in ("field_loop.md", "field_loop.json", "field_loop_circle.png"):
        if update:
            (GENERATED / name).write_bytes((tmp_path / name).read_bytes())
            continue
        assert (tmp_path / name).read_bytes() == (GENERATED / name).read_bytes(), \
            f"verify/physics/generated/{name} is stale: run pytest --update -m slow tests/test_physics.py"

def test_heading_belief_reaches_the_controller_as_the_scenario_heading_terms():
    """The plan's "sigma(theta) identified" run (`verify.campaign.plan.believe`): the identified sigma(theta), i
    and the effective track become the scenario's estimate; the off-path spectrum's peak is found at a known
    frequency."""
    from verify.campaign.plan import believe, load_plan
    from verify.physics import heading_study
    from verify.physics.report import PLAN
    from verify.sim.sampler import StepSampler
    from verify.sim.simulate import BatchResult

    plan = load_plan(PLAN)
    chi = plan.plan.identify["heading"].icr_expansion
    s = believe(plan.scenario(("circle5m_slope10deg", "shipped", "sigma(theta) identified")),
                {"sigma": -0.02, "i_L": 0.01, "i_R": -0.01, "sigma_cos": 0.04, "sigma_sin": 0.03}, chi)
    assert s.estimate.mode == "exact" and s.estimate.icr_expansion == chi == 2.0
    sampler = StepSampler([s])
    for theta in (0.0, 1.0, 2.5):
        believed = float(sampler.estimate(0)[0][0]) + float(sampler.heading_belief(0, np.array([theta]))[0])
        assert believed == pytest.approx(-0.02 + 0.04 * math.cos(theta) + 0.03 * math.sin(theta))
    assert heading_study.lap_time(s) == pytest.approx(2 * math.pi / 0.2)
    t = np.arange(0, 20, 0.01)
    wave = 0.01 * np.sin(2 * math.pi * 0.57 * t)[None, :]
    zero = np.zeros_like(wave)
    signals = {"x": zero, "y": wave, "xd": zero, "yd": zero, "thetad": zero}
    r = BatchResult([s], t, signals, zero > 0, zero > 0, np.array([0.3]))
    assert heading_study.dominant_frequency(r, t >= 0) == pytest.approx(0.57, abs=0.05)


@pytest.mark.slow
def test_sloped_circle_meets_5_mm_with_sigma_of_heading_identified_and_k2_halved(build_dir):
    """5 m circle on 10 deg, 40 s: sigma(theta) identified from the uncompensated run with k2 halved
    brings the steady peak off-path under 5 mm; the shipped k2 with the same method stays above it."""
    from verify.campaign.plan import believe, identify, load_plan
    from verify.physics.report import PLAN, summary

    plan = load_plan(PLAN)
    how = plan.plan.identify["heading"]
    out = {}
    for gains in ("k2 scaled", "shipped"):
        base = plan.scenario(("circle5m_slope10deg", gains, "uncompensated"))
        unc = run(base, build_dir=build_dir)
        slip = identify(unc, base, how)
        told = believe(plan.scenario(("circle5m_slope10deg", gains, "sigma(theta) identified")), slip,
                       how.icr_expansion)
        out[gains] = summary(run(told, build_dir=build_dir))["ss_offpath_peak"]
        assert abs(slip["sigma_cos"]) > 0.02  # the heading terms are what the slope shows
    assert plan.plan.gains["k2 scaled"].k2_scale == 0.5
    assert out["k2 scaled"] <= 5e-3 < out["shipped"]
