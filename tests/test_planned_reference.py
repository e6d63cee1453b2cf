"""The planned reference (verify.sim.planned_reference): kinematically consistent, on the planned
path, refused with the line when a table is not a plan, and tracked by the kinematic simulator."""
import numpy as np
import pytest

from common.errors import UserError
from verify.sim import speed_plan
from verify.sim.metrics import position_error
from verify.sim.planned_reference import PLAN_COLUMNS, PlannedReference
from verify.sim.scenario import parse_scenario
from verify.sim.simulate import simulate


def fast_scenario(kind):
    """Paths whose nominal speed asks the 2.5 m/s wheels for more than they have."""
    trajectory = {"figure_eight": {"kind": "figure_eight", "size": 4.0, "omega": 0.45},
                  "circle": {"kind": "circle", "radius": 2.0, "omega": 1.2}}[kind]
    return parse_scenario({"name": kind, "duration": 30.0, "trajectory": trajectory,
                           "initial_pose": {"x": 0.0, "y": 0.0, "theta_deg": 0.0},
                           "controller": {"variant": "exact"}, "ground": {"friction": 0.4, "slope_deg": 10.0}})


def planned(sc, wheel_use=0.9):
    plan = speed_plan.plan_scenario(sc, speed_plan.PlanSettings(wheel_use=wheel_use))
    return plan, PlannedReference(dict(zip(PLAN_COLUMNS, plan.columns())), path_params=sc.trajectory.params())


def test_reference_is_kinematically_consistent_and_on_the_path():
    sc = fast_scenario("figure_eight")
    plan, ref = planned(sc)
    rows = ref.reference(plan.t)
    assert np.allclose(rows[:, 2], plan.path.theta, atol=1e-12) and np.allclose(rows[:, 4], plan.omega, atol=1e-12)
    # x, y integrated from v and the heading meet the rows to the arc-length quadrature of the path (um)
    assert np.max(np.hypot(rows[:, 0] - plan.path.x, rows[:, 1] - plan.path.y)) < 1e-4
    t = np.union1d(np.linspace(0.0, plan.time, 200_001), plan.t)  # row times included: omega jumps there
    x, y, theta, _, _ = ref.reference(t).T
    _, _, theta_m, v_m, omega_m = ref.reference((t[1:] + t[:-1]) / 2).T  # midpoints: never on a row

    def integral(rate):  # midpoint rule from t = 0
        return np.concatenate([[0.0], np.cumsum(rate * np.diff(t))])

    assert np.max(np.abs(integral(omega_m) - (theta - theta[0]))) < 1e-7  # rad (the quadrature's own O(dt^2))
    drift = np.hypot(integral(v_m * np.cos(theta_m)) - (x - x[0]), integral(v_m * np.sin(theta_m)) - (y - y[0]))
    assert np.max(drift) < 1e-6  # m over 73 m
    nominal = sc.trajectory.reference(np.linspace(0.0, sc.duration, 20_001))
    near = [np.min(np.hypot(nominal[:, 0] - px, nominal[:, 1] - py)) for px, py in zip(x[::1000], y[::1000])]
    assert max(near) < 2e-3  # the planned reference runs on the nominal path (its samples are 2 mm apart)
    assert ref.params() == {**sc.trajectory.params(), "speed_plan": ref.params()["speed_plan"]}
    assert ref.params()["speed_plan"].startswith("<table ")


@pytest.mark.parametrize("kind", ["figure_eight", "circle"])
def test_kinematic_simulator_tracks_the_planned_reference(kind):
    sc = fast_scenario(kind)
    plan, ref = planned(sc)
    start = tuple(sc.trajectory.reference(np.array(0.0))[:3])
    # the same plan, on load: the stretch of path of the nominal 30 s, run for the plan's whole traversal
    on_plan = sc.with_(duration=plan.time, initial_pose=start,
                       trajectory=sc.trajectory.replaced(plan={"wheel_use": 0.9, "path_duration": sc.duration}))
    assert np.array_equal(on_plan.reference.table["v"], ref.table["v"])
    runs = [sc.with_(duration=plan.time, initial_pose=start), on_plan]  # one duration: one vectorised batch
    (nominal, i), (tracked, j) = simulate(runs)
    e_nominal, e_planned = position_error(nominal)[i], position_error(tracked)[j]
    assert nominal.saturated[i].any() and not tracked.saturated[j].any()
    peak = np.max(np.maximum(np.abs(tracked.wl[j]), np.abs(tracked.wr[j]))) * tracked.wheel_radius[j]
    assert peak < 2.5  # the law's corrections stay inside the headroom the plan left
    assert e_planned.max() < {"figure_eight": 0.01, "circle": 0.005}[kind] < e_nominal.max()


def write_plan(path, rows):
    path.write_text(",".join(PLAN_COLUMNS) + "\n" + "\n".join(",".join(map(str, r)) for r in rows) + "\n")


def test_a_table_that_is_not_a_plan_is_refused_with_its_line(tmp_path):
    good = [[0, 0, 0, 0, 0, 0, 0], [1, 0.5, 0.5, 0, 0, 1, 0], [2, 1.5, 1.5, 0, 0, 1, 0]]
    assert PlannedReference.from_csv(_file(tmp_path, good)).end_time == 2.0
    cases = [([[0, 0, 0, 0, 0, 0, 0], [1, 0.7, 0.5, 0, 0, 1, 0], [2, 1.7, 1.5, 0, 0, 1, 0]],
              r"line 3, column s: s does not follow from t and v"),
             ([[0, 0, 0, 0, 0, 0, 0], [1, 0.5, 0.5, 0, 0, 1, 0], [1, 1.5, 1.5, 0, 0, 1, 0]],
              r"line 4, column t: time not strictly increasing"),
             ([[0, 0, 0, 0, 0, 0, 0], [1, 0.5, 0.5, 0, 0, 1, 0], [2, 1.5, 1.5, 0.3, 0, 1, 0]],
              r"line 4, column x: x, y more than 0.01 m from the pose"),
             ([[0, 0, 0, 0, 0, 0, 0], [1, 0.5, 0.5, 0, 0, -1, 0], [2, 1.5, 1.5, 0, 0, 1, 0]],
              r"line 3, column v: negative speed")]
    for rows, message in cases:
        with pytest.raises(UserError, match=message):
            PlannedReference.from_csv(_file(tmp_path, rows))
    (tmp_path / "bad.csv").write_text("t,s,x,y,theta,v\n0,0,0,0,0,0\n")
    with pytest.raises(UserError, match=r"column 'omega' missing"):
        PlannedReference.from_csv(tmp_path / "bad.csv")


def _file(tmp_path, rows):
    path = tmp_path / "plan.csv"
    write_plan(path, rows)
    return path


def test_cli_plan_reads_back_as_a_reference(tmp_path):
    from tuning.speed_plan import main as plan_cli
    from verify.sim.scenario import dump_scenario

    sc = fast_scenario("circle")
    (tmp_path / "sc.toml").write_text(dump_scenario(sc))
    out = tmp_path / "plan.csv"
    assert plan_cli([str(tmp_path / "sc.toml"), "--out", str(out), "--points", "50"]) == 0
    ref = PlannedReference.from_csv(out, sc.trajectory.params())
    assert ref.params() == {**sc.trajectory.params(), "speed_plan": str(out)}
    assert ref.reference(np.array([0.0]))[0, 3] == pytest.approx(2.0)  # the wheel limit's speed on R = 2 m
