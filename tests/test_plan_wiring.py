"""Scenario files with a planned reference (``trajectory.speed_plan`` = a table, ``[trajectory.plan]`` =
plan on load): both forms give the same reference, the kinematic simulator, the tuner's CasADi loop and
the physics plant run them, and a bad plan is a one-line error naming the field."""
import numpy as np
import pytest

from common.cli import run
from common.errors import UserError
from tuning.speed_plan import main as plan_cli
from verify.sim.planned_reference import PlannedReference
from verify.sim.scenario import dump_scenario, load_scenario, parse_scenario
from verify.sim.simulate import simulate

FIGURE_EIGHT = {"kind": "figure_eight", "size": 4.0, "omega": 0.45}


def table(trajectory=FIGURE_EIGHT, duration=10.0, **extra):
    return {"name": "planned", "duration": duration, "trajectory": trajectory,
            "initial_pose": {"x": 0.0, "y": 0.0, "theta_deg": 48.0}, "controller": {"variant": "exact"},
            "ground": {"slope_deg": 10.0, "friction": 0.4}, **extra}


def write(path, data):
    path.write_text(dump_scenario(parse_scenario(data)))
    return path


@pytest.fixture(scope="module")
def both_forms(tmp_path_factory):
    """The same plan as a table beside the scenario file (relative path) and planned on load."""
    tmp = tmp_path_factory.mktemp("plans")
    on_load = write(tmp / "on_load.toml", table({**FIGURE_EIGHT, "plan": {"wheel_use": 0.9, "n_points": 200}}))
    assert plan_cli([str(on_load), "--out", str(tmp / "plan.csv")]) == 0
    text = on_load.read_text().replace("[trajectory.plan]\n", "[trajectory.unused]\n")
    text = text.replace('kind = "figure_eight"', 'kind = "figure_eight"\nspeed_plan = "plan.csv"')
    text = text.split("[trajectory.unused]")[0] + "[initial_pose]" + text.split("[initial_pose]")[1]
    (tmp / "from_table.toml").write_text(text)
    return load_scenario(on_load), load_scenario(tmp / "from_table.toml")


def test_both_forms_give_the_plan_and_the_simulator_runs_them(both_forms):
    on_load, from_table = both_forms
    assert on_load.trajectory.speed_plan is None and from_table.trajectory.plan is None
    ref, ref_file = on_load.reference, from_table.reference
    assert isinstance(ref, PlannedReference) and isinstance(ref_file, PlannedReference)
    t = np.linspace(0.0, 12.0, 241)  # past the plan's end: it goes on at the last speed and curvature
    assert np.allclose(ref.reference(t), ref_file.reference(t), atol=1e-9)  # the CSV's 17 digits
    nominal = on_load.trajectory.reference(t)
    assert np.max(ref.reference(t)[:, 3]) < 0.99 * np.max(nominal[:, 3])  # the plan's own, slower timing
    (a, i), (b, j) = simulate([on_load, from_table])
    assert np.allclose(a.x[i], b.x[j], atol=1e-9) and np.allclose(a.vd[i], ref.reference(a.t)[:, 3])
    assert not a.saturated[i].any()  # the plan left the law 10 % of the wheel limit


def test_plans_of_one_path_on_two_grounds_stay_apart_in_one_batch():
    flat = parse_scenario(table({**FIGURE_EIGHT, "plan": {"n_points": 100}}, ground={"friction": 0.4}))
    slope = parse_scenario(table({**FIGURE_EIGHT, "plan": {"n_points": 100}}))
    (a, i), (b, j) = simulate([flat, slope])
    assert not np.allclose(a.vd[i], b.vd[j])  # the sampler keys the reference by the plan, not the table
    assert np.allclose(b.vd[j], slope.reference.reference(b.t)[:, 3])


def test_scenario_round_trips_and_with_keeps_the_plan(tmp_path):
    sc = parse_scenario(table({**FIGURE_EIGHT, "plan": {"eta": 0.6, "path_duration": 8.0}}))
    back = load_scenario(write(tmp_path / "sc.toml", sc.table()))
    assert back == sc and back.trajectory.plan.eta == 0.6
    assert np.array_equal(back.reference.table["v"], sc.reference.table["v"])
    steeper = sc.with_(ground={"slope_deg": 13.0})  # re-planned for its own ground
    assert steeper.reference.end_time > sc.reference.end_time


FILE = """name = "x"
duration = 10.0
[initial_pose]
x = 0.0
y = 0.0
theta_deg = 0.0
[controller]
variant = "exact"
[ground]
slope_deg = {slope}
friction = 0.4
[trajectory]
{trajectory}
"""
EIGHT = 'kind = "figure_eight"\nsize = 4.0\nomega = 0.45\n'


@pytest.mark.parametrize("slope, trajectory, message", [
    (10, EIGHT + "[trajectory.plan]\neta = 1.5", r"sc.toml: trajectory.plan.eta: must be <= 1, got 1.5"),
    (10, EIGHT + 'speed_plan = "p.csv"\n[trajectory.plan]\neta = 0.5', r"trajectory.plan: give speed_plan .* not both"),
    (10, EIGHT + 'speed_plan = "missing.csv"', r"sc.toml: trajectory.speed_plan: .*missing.csv: cannot read"),
    (10, EIGHT + "[trajectory.plan]\npoints = 5", r"trajectory.plan.points: unknown key \(expected one of: accel"),
    (25, 'kind = "line"\n[trajectory.plan]\neta = 0.7', r"sc.toml: trajectory.plan: speed plan infeasible: the robot "
     r"cannot hold the slope at all"),
])
def test_bad_plans_are_one_line_errors(tmp_path, slope, trajectory, message):
    path = tmp_path / "sc.toml"
    path.write_text(FILE.format(slope=slope, trajectory=trajectory))
    with pytest.raises(UserError, match=message):
        load_scenario(path)


def test_a_table_of_another_path_is_refused_with_its_line(tmp_path):
    other = write(tmp_path / "circle.toml", table({"kind": "circle", "radius": 3.0, "omega": 0.3}))
    assert plan_cli([str(other), "--out", str(tmp_path / "circle.csv"), "--points", "50"]) == 0
    text = other.read_text().replace('kind = "circle"\nradius = 3.0\nomega = 0.3',
                                     'kind = "circle"\nradius = 3.5\nomega = 0.3\nspeed_plan = "circle.csv"')
    (tmp_path / "wrong.toml").write_text(text)
    with pytest.raises(UserError, match=r"wrong.toml: trajectory.speed_plan: .*circle.csv: line 2: x, y = "
                                        r"\(0, 3\) is 0.5 m from the trajectory's path at s = 0 m"):
        load_scenario(tmp_path / "wrong.toml")
    assert run(plan_cli, [str(tmp_path / "wrong.toml"), "--out", str(tmp_path / "x.csv")]) == 2


def test_the_tuners_loop_runs_a_planned_reference():
    """The CasADi closed loop reads the reference through the sampler's tables: on a planned scenario
    it reproduces the simulator's run of the plan (every objective term to 1e-6)."""
    from derivations.gains import Gains
    from tuning.objective import Weights, build_objective, exact_costs, scenario_data, z_from_gains
    from tuning.smoothing import Smoothing

    s = parse_scenario(table({**FIGURE_EIGHT, "plan": {"wheel_use": 0.9, "n_points": 100}}, duration=3.0,
                             initial_pose={"x": 0.1, "y": -0.1, "theta_deg": 40.0}))
    data = scenario_data(s, s.simulation.substeps)
    assert np.allclose(data.data[:5, 10], s.reference.reference(np.array(0.1)))  # the plan, not the nominal
    assert data.data[3, 10] < 0.95 * s.trajectory.reference(np.array(0.1))[3]
    f = build_objective([data], Weights(), substeps=s.simulation.substeps,
                        smoothing=Smoothing(abs_eps=1e-9, den_eps=1e-9, sat_eps=1e-9), parallel=False, jit=False)
    gains = Gains(1.5, 1.5, 3.0, 3.0, 1.5, 0.5, 2.0)
    model = np.array(f(z_from_gains(gains.as_tuple()))[2]).ravel()
    [(batch, j)] = simulate([s], gains=np.array([gains.as_tuple()]))
    exact = exact_costs(batch, j, s)
    for idx, name in enumerate(("position", "heading", "effort", "chattering", "excess", "steady")):
        assert model[idx] == pytest.approx(exact[name], rel=1e-6, abs=1e-12), name


def test_the_physics_plant_runs_a_planned_standing_start(tmp_path, capsys):
    """``python -m verify.physics run`` on a file planned on load: the robot at rest, the reference leaving
    at the friction circle's tangential share (g sin 15 deg across the line, eta mu g cos phi in all)."""
    pytest.importorskip("mujoco")
    from verify.physics.__main__ import main as physics_main

    path = tmp_path / "start.toml"
    path.write_text(load_scenario_text("standing_start_15deg_mu04_uncompensated.toml")
                     .replace("duration = 40.0", "duration = 2.0")
                     .replace("closed = false", "closed = false\n\n[trajectory.plan]\neta = 0.7"))
    sc = load_scenario(path)
    v = sc.reference.table["v"]
    a = np.diff(v ** 2) / (2 * np.diff(sc.reference.table["s"]))
    phi = np.radians(15.0)
    assert v[0] == 0.0 and a[0] == pytest.approx(9.81 * np.sqrt((0.7 * 0.4 * np.cos(phi)) ** 2 - np.sin(phi) ** 2))
    assert physics_main(["run", str(path), "--json", str(tmp_path / "m.json")]) == 0
    import json

    metrics = json.loads((tmp_path / "m.json").read_text())["standing_start_15deg_mu04_uncompensated"]
    assert metrics["plant"] == "physics" and metrics["ss_peak"] < 0.1


def load_scenario_text(name):
    from verify.physics.report import SCENARIOS

    return (SCENARIOS / name).read_text()
