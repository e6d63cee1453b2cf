"""The speed plan's rollover limit on the physics plant (`verify.physics.rollover_study`): the point-mass
load-transfer ratio the plan bounds against one computed from the reference's own motion, where on the sloped
circle the plan slows, what the committed study states, and (slow) that it is current."""
import math

import numpy as np
import pytest

from common.files import read_json

pytest.importorskip("mujoco", reason="mujoco is not installed: pip install -e '.[physics]' (make does)")

from verify.physics import rollover_study as study
from verify.sim.speed_plan import point_mass_ltr

GRAVITY = 9.81


@pytest.fixture(scope="module")
def runs():
    nominal, planned = study.scenarios()
    plan, pm = study.point_mass(planned)
    return nominal, planned, plan, pm


def test_point_mass_ltr_is_the_references_lateral_specific_force_over_the_tipping_bound(runs):
    nominal, _, plan, pm = runs
    path, veh, ground = plan.path, nominal.vehicle, nominal.ground
    # from the nominal reference's positions alone: acceleration by central differences, gravity in the slope
    # plane towards the fall line, their difference across the heading (left), over (b/2h) g cos(slope)
    t, dt = path.s / path.v_nom, 1e-3
    x, y = (np.stack([nominal.trajectory.reference(t + k * dt)[:, i] for k in (-1, 0, 1)]) for i in (0, 1))
    accel = np.stack([(a[2] - 2 * a[1] + a[0]) / dt ** 2 for a in (x, y)])
    slope, fall = math.radians(ground.slope_deg), math.radians(ground.downhill_deg)
    g_plane = GRAVITY * math.sin(slope) * np.array([math.cos(fall), math.sin(fall)])[:, None]
    heading = nominal.trajectory.reference(t)[:, 2]
    left = np.stack([-np.sin(heading), np.cos(heading)])
    lateral = np.sum((accel - g_plane) * left, axis=0)
    expected = np.abs(lateral) / (veh.track_width / (2 * veh.com_height) * GRAVITY * math.cos(slope))
    assert np.allclose(pm["nominal"], expected, atol=1e-5)
    # at the bottom of the circle the turn's v^2 / R and the slope both push downhill
    r, v = nominal.trajectory.radius, path.v_nom[0]
    bottom = 2 * veh.com_height / veh.track_width * (v * v / r + GRAVITY * math.sin(slope))
    bottom /= GRAVITY * math.cos(slope)
    assert np.max(pm["nominal"]) == pytest.approx(bottom, rel=1e-4)
    assert np.array_equal(point_mass_ltr(path, veh, ground, path.v_nom), pm["nominal"])


def test_the_plan_slows_only_through_the_downhill_side_and_holds_its_bound(runs):
    _, planned, plan, pm = runs
    ltr_max = planned.trajectory.plan.ltr_max
    assert np.max(pm["nominal"]) > ltr_max + 0.05  # the nominal speed asks for more than the bound
    assert np.max(pm["planned"]) <= ltr_max + 1e-6
    slowed = plan.v < plan.path.v_nom - 1e-3
    assert slowed.any() and np.all(plan.path.y[plan.active["rollover"]] < 0)  # downhill is -Y
    assert np.all(pm["nominal"][slowed] > 0.2) and np.all(pm["nominal"][~slowed] <= ltr_max + 1e-6)


def test_committed_study_states_what_it_measured():
    data = read_json(study.OUT / "rollover.json")
    assert (study.OUT / "rollover.md").read_text(encoding="utf-8") == study.table(data)
    nominal, planned = data["results"]["nominal"], data["results"]["planned"]
    assert data["point_mass_peak"]["nominal"] > data["ltr_max"] >= data["point_mass_peak"]["planned"] - 1e-6
    assert nominal["ltr_window_peak"] > planned["ltr_window_peak"] > data["ltr_max"]  # the plant reads more
    assert planned["unloaded_periods"] <= nominal["unloaded_periods"]
    assert max(nominal["ss_offpath_peak"], planned["ss_offpath_peak"]) < 0.1  # both track the same path
    assert planned["path_covered"] == pytest.approx(nominal["path_covered"], abs=0.05)
    assert data["plan_time"] > data["nominal_time"]


@pytest.mark.slow
def test_committed_rollover_study_is_current(tmp_path, update):
    """Reruns both runs (about 15 s): byte-identical to the committed table, figure and JSON."""
    assert study.main(["--out", str(tmp_path)]) == 0
    for name in ("rollover.md", "rollover.json", "rollover.png"):
        if update:
            (study.OUT / name).write_bytes((tmp_path / name).read_bytes())
            continue
        assert (tmp_path / name).read_bytes() == (study.OUT / name).read_bytes(), \
            f"verify/physics/generated/{name} is stale: run pytest --update -m slow tests/test_rollover_study.py"
