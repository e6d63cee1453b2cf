"""A scenario's slip (its ``[slip.model]``, or a heading model) as the fixed slip model on a plane.

A scenario with a ``[slip.model]`` on its ``[ground]`` (``scenario.ground_model``, what
`tuning/identify.py`'s slope fitter writes) gives the model directly: the controller believes its
a_s and a_g and the chi of ``scenario.believed_icr_expansion``. A scenario with heading terms
instead (``[slip.heading]``, what the heading fitter writes) is mapped onto a plane: the heading
model of `derivations.slip_model` is the slope model's g_y terms on a known plane
(`derivations.slope_model.heading_coefficients`): with g = `plane_gravity` (slope phi, downhill
azimuth psi, heading theta), g_y = -sin(phi) sin(theta - psi) and

    (sigma_cos, sigma_sin) = a_s sin(phi) e,   (creep_cos, creep_sin) = a_g sin(phi) e,   e = (-sin psi, cos psi).

`scenario_slip_model` inverts that for the controller's belief: a_s, a_g from the heading terms
(times the estimate's weight on them, `verify.sim.sampler.StepSampler.sigma_scale`, as for a
``[slip.model]``), k_0 = 1/chi from ``scenario.believed_icr_expansion``; every other coefficient 0.
The plane is the scenario's ``[ground]`` (slope_deg, downhill_deg); without a slope it is
`NOMINAL_SLOPE_DEG` falling where the heading terms say (only the products a sin(phi) are
identified, so any slope gives the same sigma). Heading terms across the fall line (the part along
(cos psi, sin psi)) have no gravity input in the slope model:
`representable` removes them and says how large they were.

The time parts (the sigma profile sigma_0(t), i_L(t), i_R(t)) stay per period in the C closed
loop, as an estimator or the scenario's tables deliver them: it writes sigma_0 into the model each
period. `fixed_model` is what ``python -m codegen --slip-model FILE.toml`` writes into the gains
header: the same model with sigma_0 and i = i_0 the controller's belief at the scenario's last
tick (the sampler's, so a ``[slip.model]``'s sigma_0 and i_0 are in it), i the mean of i_L and
i_R (the model has one longitudinal slip for both sides).

Examples
--------
>>> from verify.sim.scenario import load_scenario, shipped_scenarios
>>> s = load_scenario(shipped_scenarios()[0])
>>> fit = scenario_slip_model(s)
>>> fit.model.k_0, fit.slope, fit.dropped
(1.0, 0.0, 0.0)
"""
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from common.errors import UserError
from derivations.slope_model_coefficients import SlopeModelCoefficients
from verify.sim.sampler import StepSampler
from verify.sim.slip_profiles import HeadingSlip

from .slip_model import CONSTANTS

NOMINAL_SLOPE_DEG = 10.0
"""The plane a heading model is mapped onto when the scenario's ground has no slope (deg)."""


@dataclass(frozen=True)
class PlaneModel:
    """The controller's fixed slip model and the plane whose gravity the IMU reports.

    Attributes
    ----------
    model : SlopeModelCoefficients
        sigma_0 = 0 (the time part is added per period), a_s, a_g, k_0 = 1/chi.
    slope, downhill : float
        phi and psi (rad) of `derivations.slope_model.plane_gravity`.
    dropped : float
        Largest |heading term| across the fall line that the model cannot carry (0: exact).
    note : str
        One line on where the plane came from ('' for the scenario's own ground).
    """

    model: SlopeModelCoefficients
    slope: float
    downhill: float
    dropped: float
    note: str


def _plane(scenario, terms):
    ground = scenario.ground
    if ground.slope_deg != 0:
        return math.radians(ground.slope_deg), math.radians(ground.downhill_deg), ""
    sigma_part, creep_part = np.array(terms[:2]), np.array(terms[2:4])
    part = sigma_part if np.any(sigma_part) else creep_part
    if not np.any(part):
        return 0.0, math.radians(ground.downhill_deg), ""
    downhill = math.atan2(-part[0], part[1])  # e = (-sin psi, cos psi) along the terms: a > 0
    return (math.radians(NOMINAL_SLOPE_DEG), downhill,
            f"no [ground] slope_deg: the heading terms are mapped onto a {NOMINAL_SLOPE_DEG:g} deg plane falling "
            f"towards {math.degrees(downhill):.4g} deg")


def scenario_slip_model(scenario):
    """`PlaneModel` of the controller's belief in ``scenario`` (its slip model or heading terms, chi, ground).

    With a ``[slip.model]`` on the ground (``scenario.ground_model``) a_s and a_g are the model's own;
    otherwise they are inverted from the heading terms. Both are weighted as the sampler weighs the
    heading terms in the controller's sigma (`verify.sim.sampler.StepSampler.sigma_scale`), and k_0 is
    1 / the chi the controller believes (``scenario.believed_icr_expansion``).
    """
    sampler = StepSampler([scenario])
    weight, chi = float(sampler.sigma_scale[0]), float(sampler.icr_expansion_est[0])
    ground = scenario.ground_model
    if ground is not None:
        model = SlopeModelCoefficients.from_chi(chi, a_s=weight * ground.a_s, a_g=weight * ground.a_g)
        return PlaneModel(model, math.radians(scenario.ground.slope_deg), math.radians(scenario.ground.downhill_deg),
                          0.0, "")
    heading = scenario.slip_heading
    terms = heading.coefficients()  # sigma_cos, sigma_sin, creep_cos, creep_sin, creep_v0
    if (terms[2] or terms[3]) and terms[4] != CONSTANTS["creep_v0"]:
        raise UserError(f"{scenario.name}: slip.heading.creep_v0 = {terms[4]:g}: the C slip model is generated with "
                        f"creep_v0 = {CONSTANTS['creep_v0']:g} m/s (derivations.slip_model.CREEP_V0)")
    slope, downhill, note = _plane(scenario, terms)
    e = np.array([-math.sin(downhill), math.cos(downhill)])
    across = np.array([math.cos(downhill), math.sin(downhill)])
    s = math.sin(slope)
    a_s = a_g = 0.0
    if s != 0:
        a_s = weight * float(np.dot(terms[:2], e)) / s
        a_g = weight * float(np.dot(terms[2:4], e)) / s
    dropped = max(abs(float(np.dot(terms[:2], across))), abs(float(np.dot(terms[2:4], across))))
    if s == 0 and not heading.is_zero:
        dropped = max(abs(t) for t in terms[:4])
    model = SlopeModelCoefficients.from_chi(chi, a_s=a_s, a_g=a_g)
    return PlaneModel(model, slope, downhill, dropped, note)


def representable(scenario):
    """(scenario, `PlaneModel`): ``scenario`` with the heading terms the slope model carries on its plane.

    The part of the heading terms across the fall line is removed (from the true slip, so the
    controller's belief stays ``a`` times the truth); unchanged when the mapping is exact.
    """
    fit = scenario_slip_model(scenario)
    if fit.dropped == 0.0:
        return scenario, fit
    h = scenario.slip_heading
    e = np.array([-math.sin(fit.downhill), math.cos(fit.downhill)])
    terms = np.array(h.coefficients()[:4])
    sigma_part = np.dot(terms[:2], e) * e if fit.slope else np.zeros(2)
    creep_part = np.dot(terms[2:4], e) * e if fit.slope else np.zeros(2)
    kept = HeadingSlip(*(float(x) for x in (*sigma_part, *creep_part)), h.creep_v0)
    return scenario.with_(slip_heading=kept), fit


def fixed_model(scenario):
    """(`SlopeModelCoefficients`, notes): the fixed model of ``scenario``'s slip for ``ASMC_TUNED_SLIP_MODEL``.

    `scenario_slip_model`'s a_s, a_g and k_0, with sigma_0 and i_0 the controller's belief at the
    scenario's last tick (`verify.sim.sampler.StepSampler.estimate`: the slip profiles plus a slip
    model's sigma_0 and i_0, as the controller sees them); ``notes`` says in one line each what the
    fixed model cannot hold.
    """
    fit = scenario_slip_model(scenario)
    sampler = StepSampler([scenario])
    end = float(sampler.t[-1])
    sigma_0, i_left, i_right = (float(c[0]) for c in sampler.estimate(sampler.n_steps))
    notes = [fit.note] if fit.note else []
    if fit.dropped > 0:
        notes.append(f"heading terms across the fall line (up to {fit.dropped:.3g}) have no gravity input; left out")
    if i_left != i_right:
        notes.append(f"i_L {i_left:.4g}, i_R {i_right:.4g}: the model has one i for both sides, their mean "
                     f"{(i_left + i_right) / 2:.4g}")
    if any(not scenario.slip[k].is_constant for k in ("sigma", "i_L", "i_R")):
        notes.append(f"time-varying slip profiles: their values at the end ({end:g} s)")
    model = fit.model.model_copy(update={"sigma_0": sigma_0, "i_0": (i_left + i_right) / 2})
    return SlopeModelCoefficients.model_validate(model.model_dump()), notes


def with_scenario_model(gains_file, scenario_path=None):
    """(gains file, ``ASMC_TUNED_SLIP_MODEL``'s source text or None, notes) with the slip of a scenario file.

    ``scenario_path`` None: the gains file as it is. Otherwise its ``slip_model`` is replaced by
    `fixed_model` of the scenario (e.g. one ``tuning/identify.py`` wrote).
    """
    if scenario_path is None:
        return gains_file, None, []
    from verify.sim.scenario import load_scenario

    model, notes = fixed_model(load_scenario(scenario_path))
    source = f"{Path(scenario_path).name}: its slip as the fixed model, codegen.slip_model_scenario.fixed_model"
    return gains_file.model_copy(update={"slip_model": model}), source, notes


def estimator_prior(scenario_path=None):
    """(the IMU estimator's parameters, what they are) for a scenario file's ``[slip.model]``, or None.

    `verify.sim.slope_estimator_settings.slope_estimator_params` with the ``"model"`` prior: the whole
    model as the prior means (its turn and load-transfer terms too: the estimator adapts them) and the
    pose noise of the file's ``[simulation]`` and its ``[estimate.slope]`` settings, the parameters a physics
    run of the file uses. Without a ``[slip.model]``: the file's own prior with its pose noise and
    ``[estimate.slope]`` settings, or None where it has neither (and without a file: the firmware then keeps
    the calibrated prior).
    """
    if scenario_path is None:
        return None
    from verify.sim.scenario import load_scenario
    from verify.sim.slope_estimator_settings import slope_estimator_params

    scenario = load_scenario(scenario_path)
    if scenario.slip.model is None:
        sim = scenario.simulation
        if not (scenario.estimate.slope.changes() or sim.noise_std > 0 or sim.heading_noise_std > 0):
            return None
        return slope_estimator_params(scenario), (f"{Path(scenario_path).name}: its {scenario.estimate.prior} prior, "
                                                  "its pose noise and [estimate.slope] settings")
    return slope_estimator_params(scenario, "model"), (f"{Path(scenario_path).name}: its [slip.model] as the prior "
                                                       "means, the calibrated prior's std, its pose noise and "
                                                       "[estimate.slope] settings")


def pose_filter(scenario_path=None):
    """(the pose filter's gains, where from) of a scenario file's ``[estimate.pose_filter]``, or None without a
    file (the firmware then gets gains 1, no filtering)."""
    if scenario_path is None:
        return None
    from verify.sim.scenario import load_scenario
    from verify.sim.slope_estimator_settings import pose_filter_params

    return pose_filter_params(load_scenario(scenario_path)), Path(scenario_path).name
