"""The IMU slope estimator's parameters a scenario asks for: its prior and the pose noise it adds.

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
"""
import dataclasses

from common.errors import UserError
from derivations.slope_estimator_numeric import DEFAULT_PARAMS, NAIVE_PARAMS, model_prior

PRIORS = {"calibrated": DEFAULT_PARAMS, "naive": NAIVE_PARAMS}
"""``estimate.prior`` -> the estimator's parameters (`derivations.slope_estimator_numeric`); ``"model"``
is `derivations.slope_estimator_numeric.model_prior` of the scenario's ``[slip.model]``."""


def slope_estimator_params(scenario, prior=None):
    """The slope estimator's parameters of ``scenario``: its prior, told the pose noise the scenario adds.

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
        ``"model"`` without a ``[slip.model]`` table.
    """
    prior = scenario.estimate.prior if prior is None else prior
    if prior == "model":
        if scenario.slip.model is None:
            raise UserError(f'{scenario.name}: estimate.prior = "model" needs a [slip.model] table (tuning/identify.py '
                            "writes one from a log; an empty table is the calibrated plane prior)")
        params = model_prior(scenario.slip.model.model_dump())
    else:
        params = PRIORS[prior]
    sim = scenario.simulation
    return dataclasses.replace(params, pos_std=sim.noise_std, head_std=sim.heading_noise_std)
