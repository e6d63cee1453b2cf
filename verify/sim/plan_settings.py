"""The settings of a speed plan (`verify.sim.speed_plan`): the model's eta, LTR_max, A, chi, v_0, rho,
the point count and the stretch of path planned. One definition for the planner's arguments, the
``python -m tuning.speed_plan`` options' defaults and a scenario file's ``[trajectory.plan]`` table
(whose reference, ``docs/reference/scenario.md``, is generated from these fields).

Examples
--------
>>> PlanSettings(eta=0.5).ltr_max
0.6
>>> from common.schema import parse
>>> parse(PlanSettings, {"eta": 1.5}, "x.toml: trajectory.plan")
Traceback (most recent call last):
...
common.errors.UserError: x.toml: trajectory.plan.eta: must be <= 1, got 1.5
"""
from pydantic import Field

from common.schema import Integer, Limit, Number, Record
from derivations.slip_model import CHI_MAX, CHI_MIN


class PlanSettings(Record):
    """Plan the reference's speed on load (`verify.sim.speed_plan`, the model of its docstring): the path
    kind's own table stays, the plan replaces its timing. Absent keys take the defaults below."""

    eta: Number = Field(0.7, gt=0, le=1, description="eta: the share of the friction circle the plan may use (-)")
    ltr_max: Number = Field(0.6, gt=0, le=1, description="LTR_max: the largest load-transfer ratio "
                            "(N_right - N_left) / (N_right + N_left) the plan may ask for (-)")
    accel_limit: Limit | None = Field(None, gt=0, description="A: the drive's acceleration limit (m/s^2; "
                                      "absent: controller.accel_limit if finite, else none)")
    accel_per_speed: Number = Field(0.0, ge=0, description="k: the drive limit's growth with speed, A + k v "
                                    "(1/s; a low-speed traction limit: the slip ratio of a tyre that creeps in "
                                    "proportion to its force grows as a / v; needs a finite A)")
    chi: Number | None = Field(None, ge=CHI_MIN, le=CHI_MAX, description="the effective-track scale in the "
                               "wheel limit (-; absent: the chi the controller believes, "
                               "Scenario.believed_icr_expansion)")
    start_speed: Number | None = Field(None, ge=0, description="v_0 (m/s; absent: 0 for a physics run that "
                                       "starts at rest, else free)")
    n_points: Integer = Field(500, ge=3, le=100000, description="path points N")
    wheel_use: Number = Field(1.0, gt=0, le=1, description="rho: the share of the wheel-speed limit the plan "
                              "may use, the rest left to the feedback law (-)")
    path_duration: Number | None = Field(None, gt=0, description="the stretch of path planned: what the nominal "
                                         "reference covers in this time (s; absent: the scenario's duration, so "
                                         "a slower plan is cut off at the end of the run)")
