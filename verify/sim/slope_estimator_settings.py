"""The IMU slope estimator's parameters a scenario asks for (its prior, the pose noise it adds) and its pose filter's.

One mapping for every consumer: the physics plant's field loop (``estimate.mode = "imu"``) runs the
generated estimator with them, and ``python -m codegen --slip-model FILE.toml`` writes them as
``ASMC_TUNED_SLOPE_ESTIMATOR_PARAMS``, so the firmware starts from the parameters its physics check
ran with.

Examples
--------
>>> from derivations.slope_model import COEFFICIENT_NAMES
>>> from verify.sim.scenario import load_scenario, SCENARIO_DIR
>>> s = load_scenario(SCENARIO_DIR / "line_arc_racetrack.toml")
>>> slope_estimator_params(s) == PRIORS["calibrated"]   # no pose noise: the calibrated defaults
True
>>> p = slope_estimator_params(s.with_(slip={"model": {"k_0": 0.7}}, simulation={"noise_std": 0.002}), "model")
>>> round(1 / p.prior[COEFFICIENT_NAMES.index("k_0")], 4), p.pos_std
(1.4286, 0.002)
>>> slope_estimator_params(s.with_(vehicle={"track_width": 0.55}))  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
common.errors.UserError: line_arc_racetrack: estimate.prior = "calibrated" is the prior ... track_width 0.55 m: ...
"""
import dataclasses
import math

from common.errors import UserError
from derivations.pose_filter import PoseFilterParams
from derivations.slope_estimator_numeric import DEFAULT_PARAMS, NAIVE_PARAMS, model_prior

from .plant import Vehicle

PRIORS = {"calibrated": DEFAULT_PARAMS, "naive": NAIVE_PARAMS}
"""``estimate.prior`` -> the estimator's parameters (`derivations.slope_estimator_numeric`); ``"model"``
is `derivations.slope_estimator_numeric.model_prior` of the scenario's ``[slip.model]``."""
CALIBRATED_SIZES = ("wheel_radius", "track_width", "wheelbase")
"""The sizes of the default vehicle the calibrated prior was fitted on (its mass and centre of mass may vary,
as in the physics stage's robot variants). On another robot it is refused: on the physics plant a 60 kg robot
with 0.15 m wheels, a 0.55 m track and a 0.45 m wheelbase, on 12 deg, left its path by 11-23 m with it
(peak off-path in the steady state; naive prior 0.21 m, uncompensated 0.37 m)."""


def _check_calibrated(scenario):
    veh, default = scenario.vehicle, Vehicle()
    for k in CALIBRATED_SIZES:
        if not math.isclose(getattr(veh, k), getattr(default, k), rel_tol=1e-9):
            sizes = ", ".join(f"{n} {getattr(default, n):g}" for n in CALIBRATED_SIZES)
            raise UserError(f'{scenario.name}: estimate.prior = "calibrated" is the prior fitted on the default '
                            f"vehicle ({sizes} m); this vehicle has {k} {getattr(veh, k):g} m: "
                            'use estimate.prior = "model" '
                            '(tuning/identify.py fits it from a log of your robot) or "naive"')


def slope_estimator_params(scenario, prior=None):
    """The slope estimator's parameters of ``scenario``: its prior, told the pose noise the scenario adds,
    with the settings of ``[estimate.slope]``.

    Parameters
    ----------
    scenario : verify.sim.scenario.Scenario
    prior : str, optional
        ``"calibrated"``, ``"naive"`` or ``"model"`` (default: ``estimate.prior``). ``"model"`` takes the
        prior means from the scenario's ``[slip.model]`` (on the physics plant that table is what the
        controller believes, not the plant's slip) and the calibrated prior's std.

    Raises
    ------
    UserError
        ``"model"`` without a ``[slip.model]`` table; ``"calibrated"`` on a vehicle whose `CALIBRATED_SIZES`
        differ from the default vehicle's.
    """
    prior = scenario.estimate.prior if prior is None else prior
    if prior == "model":
        if scenario.slip.model is None:
            raise UserError(f'{scenario.name}: estimate.prior = "model" needs a [slip.model] table (tuning/identify.py '
                            "writes one from a log; an empty table is the calibrated plane prior)")
        params = model_prior(scenario.slip.model.model_dump())
    else:
        if prior == "calibrated":
            _check_calibrated(scenario)
        params = PRIORS[prior]
    sim = scenario.simulation
    return dataclasses.replace(params, pos_std=sim.noise_std, head_std=sim.heading_noise_std,
                               **scenario.estimate.slope.changes())


def pose_filter_params(scenario):
    """The pose filter's gains of ``scenario`` (``[estimate.pose_filter]``) as a
    `derivations.pose_filter.PoseFilterParams`: what the physics plant's field loop runs and
    ``python -m codegen --slip-model FILE.toml`` writes."""
    table = scenario.estimate.pose_filter
    return PoseFilterParams(table.position_gain, table.heading_gain)
