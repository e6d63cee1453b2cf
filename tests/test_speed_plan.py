"""The convex speed plan (verify.sim.speed_plan) against an independent forward-backward integration
(tests/forward_backward.py, on its own dense path), and every row of the CSV its CLI (tuning.speed_plan)
writes against every limit of the model, recomputed here from the model as the module docstring states it.
"""
import ast
import csv
import math
from pathlib import Path

import numpy as np
import pytest

from common.errors import UserError
from tests.forward_backward import dense_path, forward_backward_time
from tuning.speed_plan import main as plan_cli
from verify.sim import speed_plan
from verify.sim.scenario import load_scenario, parse_scenario
from verify.sim.speed_path import PlanPath

ROOT = Path(__file__).resolve().parents[1]
G = 9.81
STANDING_START = ROOT / "verify" / "physics" / "scenarios" / "standing_start_15deg_mu04_uncompensated.toml"


def scenario(trajectory, duration, slope=10.0, friction=0.5, vehicle=None):
    table = {"name": "plan", "duration": duration, "trajectory": trajectory,
             "initial_pose": {"x": 0.0, "y": 0.0, "theta_deg": 0.0}, "controller": {"variant": "exact"},
             "ground": {"slope_deg": slope, "friction": friction, "downhill_deg": -90.0}}
    if vehicle:
        table["vehicle"] = vehicle
    return parse_scenario(table)


CIRCLE = scenario({"kind": "circle", "radius": 2.0, "omega": 1.2}, 20.0)
FIGURE_EIGHT = scenario({"kind": "figure_eight", "size": 4.0, "omega": 0.45}, 30.0, friction=0.4)
ROLLOVER = scenario({"kind": "circle", "radius": 1.0, "omega": 1.5}, 10.0, friction=0.9, vehicle={"com_height": 0.9})


@pytest.mark.parametrize("case, start", [("circle", None), ("figure_eight", None), ("standing_start", 0.0),
                                         ("traction_start", 0.0)])
def test_plan_is_within_one_percent_of_forward_backward(case, start):
    sc = {"circle": CIRCLE, "figure_eight": FIGURE_EIGHT}.get(case) or load_scenario(STANDING_START)
    # a drive limit growing with speed, at the slower end of each segment: 2,000 points (20 mm) to be within 1 %
    drive = {"accel_limit": 0.15, "accel_per_speed": 2.5, "n_points": 2000} if case == "traction_start" else {}
    plan = speed_plan.plan_scenario(sc, speed_plan.PlanSettings(**drive))
    reference = forward_backward_time(*dense_path(sc), sc.vehicle, sc.ground, start,
                                      accel=drive.get("accel_limit", math.inf),
                                      accel_per_speed=drive.get("accel_per_speed", 0.0))
    assert plan.settings.start_speed == start
    assert abs(plan.time - reference) <= 0.01 * reference, (plan.time, reference)
    assert plan.time > sc.duration * (1.005 if case != "standing_start" else 1.0)  # a limit slowed it down
    active = {k for k in speed_plan.LIMITS if plan.active[k].any()}
    assert {"circle": {"wheel", "friction"}, "figure_eight": {"wheel", "friction", "speed"},
            "standing_start": {"friction", "speed"}, "traction_start": {"drive", "friction", "speed"}}[case] <= active


def read_rows(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    assert rows[0] == ["t", "s", "x", "y", "theta", "v", "omega"]
    return np.array(rows[1:], dtype=float)


def check_rows(table, sc, eta=0.7, ltr_max=0.6, accel=math.inf, chi=1.0, wheel_use=1.0, start=None, tol=1e-6,
               accel_per_speed=0.0):
    """Every limit of the model at every row of the table, from the table's own columns."""
    t, s, x, y, theta, v, omega = table.T
    veh, gr = sc.vehicle, sc.ground
    phi, psi = math.radians(gr.slope_deg), math.radians(gr.downhill_deg)
    g_par = G * math.sin(phi) * np.array([math.cos(psi), math.sin(psi)])
    T = np.stack([np.cos(theta), np.sin(theta)], axis=1)
    N = np.stack([-np.sin(theta), np.cos(theta)], axis=1)
    a_seg = np.diff(v ** 2) / (2 * np.diff(s))
    centripetal = (v * omega)[:, None] * N  # v^2 kappa N
    for a in (np.append(a_seg, a_seg[-1]), np.insert(a_seg, 0, a_seg[0])):  # the segment after, before
        force = a[:, None] * T + centripetal - g_par
        assert np.max(np.linalg.norm(force, axis=1) - eta * gr.friction * G * math.cos(phi)) <= tol
    assert np.max(np.abs(a_seg) - accel - accel_per_speed * np.minimum(v[:-1], v[1:])) <= tol  # at the slower end
    lateral = np.einsum("ij,ij->i", centripetal - g_par, N)
    assert np.max(np.abs(lateral) - ltr_max * veh.track_width / (2 * veh.com_height) * G * math.cos(phi)) <= tol
    half = omega * chi * veh.track_width / 2
    assert np.max(np.maximum(np.abs(v + half), np.abs(v - half)) - wheel_use * veh.wheel_speed_limit) <= tol
    ds, _, _, v_nom = dense_path(sc)[:4]
    assert np.max(v - np.interp(s, np.concatenate([[0.0], np.cumsum(ds)]), v_nom)) <= tol
    if start is not None:
        assert abs(v[0] - start) <= tol
    # the table is a consistent time table: t from v over the segments, omega = kappa v
    assert np.allclose(np.diff(t), 2 * np.diff(s) / (v[:-1] + v[1:]), rtol=1e-9)


@pytest.mark.parametrize("case, options", [
    ("rollover", []), ("figure_eight", ["--accel-limit", "0.3", "--chi", "2", "--eta", "0.5", "--wheel-use", "0.9"]),
    ("figure_eight", ["--accel-limit", "0.3", "--chi", "2", "--eta", "0.5", "--wheel-use", "0.9",
                      "--accel-per-speed", "1.5"])])
def test_every_row_of_the_csv_meets_every_limit(tmp_path, case, options, capsys):
    sc = {"rollover": ROLLOVER, "figure_eight": FIGURE_EIGHT}[case]
    path = tmp_path / "sc.toml"
    from verify.sim.scenario import dump_scenario

    path.write_text(dump_scenario(sc))
    out = tmp_path / "plan.csv"
    assert plan_cli([str(path), "--out", str(out), "--start-speed", "0", *options]) == 0
    printed = capsys.readouterr().out
    assert "traversal" in printed and "rollover" in printed
    table = read_rows(out)
    assert len(table) == speed_plan.PlanSettings().n_points
    kw = {"accel": 0.3, "chi": 2.0, "eta": 0.5, "wheel_use": 0.9} if options else {}
    if "--accel-per-speed" in options:
        kw["accel_per_speed"] = 1.5
        assert "drive     active: s" in printed
    check_rows(table, sc, start=0.0, **kw)
    if case == "rollover":  # the nominal 1.5 m/s overturns downhill; the plan is slower there
        assert "rollover  active: s" in printed
        assert table[:, 5].min() < 1.4


def test_infeasible_cases_name_the_limit_and_the_place():
    steep = scenario({"kind": "line", "speed": 1.0}, 10.0, slope=20.0, friction=0.4)
    with pytest.raises(UserError, match=r"cannot hold the slope at all: tan\(slope\) = 0.364 > eta mu = 0.280"):
        speed_plan.plan_scenario(steep)
    tipping = scenario({"kind": "line", "speed": 1.0}, 10.0, slope=25.0, friction=1.0)
    with pytest.raises(UserError, match=r"rollover limit: standing at s = 0 m \(x 0.00, y 0.00\)"):
        speed_plan.plan_scenario(tipping)
    s = np.linspace(0.0, 4.0, 9)
    kappa = np.where(s == 2.0, np.inf, 0.0)  # a cusp: the nominal speed is zero at s = 2 m
    with pytest.raises(UserError, match=r"wheel limit: the curvature at s = 2 m .* is infinite"):
        speed_plan.plan_speed(PlanPath(s, s, 0 * s, 0 * s, kappa, np.ones_like(s)))
    fast = scenario({"kind": "circle", "radius": 1.0, "omega": 2.0}, 5.0, slope=0.0)
    with pytest.raises(UserError, match=r"wheel limit: the start speed 2 m/s exceeds the 1.667 m/s"):
        speed_plan.plan_scenario(fast, speed_plan.PlanSettings(start_speed=2.0))


def test_cli_errors_are_one_line(tmp_path, capsys):
    from common.cli import run

    path = tmp_path / "sc.toml"
    from verify.sim.scenario import dump_scenario

    path.write_text(dump_scenario(scenario({"kind": "line", "speed": 1.0}, 10.0, slope=20.0, friction=0.4)))
    for argv, expected in ((["--out", str(tmp_path / "p.csv")], "cannot hold the slope"),
                           (["--out", str(tmp_path / "p.csv"), "--eta", "1.5"], "argument --eta: must be"),
                           (["--out", str(tmp_path / "p.csv"), "--points", "2"], "argument --points: must be")):
        assert run(plan_cli, [str(path), *argv]) == 2
        err = capsys.readouterr().err
        assert err.startswith("error: ") and expected in err and err.count("\n") == 1
    assert not (tmp_path / "p.csv").exists()


def test_both_cvxpy_jobs_import_cvxpy():
    for module in ("verify/sim/speed_plan.py", "tuning/slip_identification.py"):
        tree = ast.parse((ROOT / module).read_text())
        names = {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
        assert "cvxpy" in names, module
