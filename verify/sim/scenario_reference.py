"""The reference a scenario runs (`verify.sim.scenario.Scenario.reference`): its trajectory, or, with
``trajectory.speed_plan`` or ``[trajectory.plan]``, a `verify.sim.planned_reference.PlannedReference`
on the trajectory's path with the plan's timing.

* ``speed_plan = "plan.csv"``: the table written by ``python -m tuning.speed_plan`` (`load_scenario`
  resolves a relative path against the scenario file's folder). Its rows must lie on the trajectory's
  path: row k's x, y within `ON_PATH_TOL` of the path's point at the row's arc length s.
* ``[trajectory.plan]``: planned on load (`verify.sim.speed_plan.plan_scenario`, cvxpy imported only
  then) with the table's settings and the scenario's vehicle, ground, believed chi, wheel ramp and start.

Both are kept per input (`functools.lru_cache`: the file's path, size and modification time; the
inputs the plan reads), so ``Scenario.with_`` and the validator that builds every planned scenario
on construction cost one plan per distinct input.
"""
import json
from functools import lru_cache
from pathlib import Path

import numpy as np

from common.errors import UserError

from .planned_reference import PLAN_COLUMNS, PlannedReference
from .speed_path import path_points

ON_PATH_TOL = 0.01
"""Largest distance (m) between a plan row's x, y and the trajectory's path at the row's s."""


def planned_reference(scenario):
    """The `PlannedReference` of a scenario whose trajectory has ``speed_plan`` or ``plan`` (`UserError`)."""
    traj = scenario.trajectory
    params = json.dumps(traj.params(), sort_keys=True)
    if traj.speed_plan is not None:
        path = Path(traj.speed_plan)
        try:
            stat = path.stat()
        except OSError as err:
            raise UserError(f"{path}: cannot read: {err.strerror or err}") from None
        return _from_file(str(path), stat.st_mtime_ns, stat.st_size, params)
    return _planned(json.dumps(plan_inputs(scenario), sort_keys=True), scenario)


def plan_inputs(scenario):
    """Everything `verify.sim.speed_plan.plan_scenario` reads from a scenario (the plan's cache key)."""
    return {"trajectory": scenario.trajectory.params(), "duration": scenario.duration,
            "vehicle": scenario.vehicle.model_dump(), "ground": scenario.ground.model_dump(),
            "chi": scenario.believed_icr_expansion, "accel_limit": repr(scenario.controller.accel_limit),
            "plant": scenario.plant, "rolling_start": scenario.physics.rolling_start}


@lru_cache(maxsize=64)
def _from_file(path, mtime_ns, size, params):
    traj = json.loads(params)
    from .trajectories import make_trajectory

    ref = PlannedReference.from_csv(path, traj)
    check_on_path(make_trajectory(traj), ref.table, path)
    return ref


_CACHE = {}


def _planned(key, scenario):
    if key not in _CACHE:
        from .speed_plan import plan_scenario

        plan = plan_scenario(scenario, scenario.trajectory.plan)
        if len(_CACHE) >= 64:
            _CACHE.pop(next(iter(_CACHE)))
        _CACHE[key] = PlannedReference(dict(zip(PLAN_COLUMNS, plan.columns())),
                                       path_params=scenario.trajectory.params(), where="trajectory.plan")
    return _CACHE[key]


def check_on_path(trajectory, table, where):
    """`UserError` naming the first row of a plan table that is not on the trajectory's path."""
    s = np.asarray(table["s"], dtype=float) - float(table["s"][0])
    points = path_points(trajectory, s)
    if points is None:
        raise UserError(f"{where}: the table runs {s[-1]:.4g} m, past the end of the trajectory's open path")
    off = np.hypot(points[0] - table["x"], points[1] - table["y"])
    bad = np.flatnonzero(off > ON_PATH_TOL)
    if bad.size:
        k = int(bad[0])
        raise UserError(f"{where}: line {k + 2}: x, y = ({table['x'][k]:.4g}, {table['y'][k]:.4g}) is "
                        f"{off[k]:.3g} m from the trajectory's path at s = {s[k]:.4g} m (a plan of another path?)")
