"""The slip a sloped ground gives the kinematic plant: the toolkit's one slip model on the plane of ``[ground]``.

A scenario gives the ground (``[ground] slope_deg``, ``downhill_deg``), not a creep speed: the
slip comes from `derivations.slope_model` with the body-frame gravity of that plane at the robot's
heading (`derivations.slope_model.plane_gravity`), and its coefficients are ``[slip.model]``
(`SlopeModel`: the fields of `derivations.slope_model_coefficients.SlopeModelCoefficients` with this
module's prior as defaults); an empty ``[slip.model]`` table is `KINEMATIC_PRIOR`, a key in it overrides one
coefficient. Without the table the kinematic plant has no slope slip (the ground then shapes only the
speed plan, as for the runs written before the model).

What the kinematic plant carries of the model (`PLANE_TERMS`): on a plane, sigma_0, a_s, a_g, k_0
and i_0 are exactly the heading model of `derivations.slip_model` that `verify.sim.plant` steps
(`derivations.slope_model.heading_coefficients`, proved by `derivations.slope_model_checks`):

* sigma's heading and speed terms (``slip.heading``) from a_s and a_g on the slope;
* sigma_0 added to the ``[slip] sigma`` profile, i_0 to the ``i_L`` and ``i_R`` profiles;
* the effective track chi = 1 / k_0.

The model's turn terms (a_c, a_x, a_w, a_cc), the track's load terms (k_y, k_w, k_yw) and the
fore-aft term i_x are not stepped by the kinematic plant: a ``[slip.model]`` giving them non-zero
on it is refused (`plane_problem`). They are the physics plant's and the online estimator's.

`KINEMATIC_PRIOR` is the calibrated prior of the physics robot of this class (300 kg, 0.72 m
centre of mass on a 1 m track; `derivations.slope_estimator_numeric.PHYSICS_PRIOR`, fitted on its
open-loop calibration drives at 0, 10 and 15 deg) restricted to `PLANE_TERMS`: a creep of
a_g = 0.145 m/s per unit cross-slope gravity, an effective track chi = 1 / k_0 = 1.79 and
i_0 = -0.0011; no constant drift (sigma_0) or cornering stiffness (a_s).

Examples
--------
>>> from verify.sim.scenario_tables import Ground
>>> g = ground_slip(Ground(slope_deg=12.0, downhill_deg=-90.0), SlopeModel())
>>> round(g.chi, 4), round(g.heading.creep_cos, 5), g.heading.sigma_cos   # a_g sin(12 deg) across the slope
(1.793, 0.03018, 0.0)
"""
import math
from dataclasses import dataclass

from derivations.slip_model import CREEP_V0
from derivations.slope_estimator_numeric import PHYSICS_PRIOR
from derivations.slope_model import COEFFICIENT_NAMES, heading_coefficients
from derivations.slope_model_coefficients import SlopeModelCoefficients

from .slip_profiles import HeadingSlip

PLANE_TERMS = ("sigma_0", "a_s", "a_g", "k_0", "i_0")
"""Coefficients of `derivations.slope_model` the kinematic plant steps (the heading model on a plane)."""
KINEMATIC_PRIOR = {k: (PHYSICS_PRIOR[k] if k in PLANE_TERMS else 0.0) for k in COEFFICIENT_NAMES}
"""Default ``[slip.model]``: the physics robot's calibrated prior, its `PLANE_TERMS` (module docstring)."""

SlopeModel = SlopeModelCoefficients.with_defaults("SlopeModel", KINEMATIC_PRIOR, """A scenario's `[slip.model]`: the
coefficients of the slip model with inputs (`derivations.slope_model_coefficients.SlopeModelCoefficients`, its
fields, bounds and descriptions); an absent key takes the calibrated prior of a 300 kg skid-steer
(`verify.sim.ground_slip.KINEMATIC_PRIOR`), not the paper's model.""")


def plane_problem(model):
    """What the kinematic plant cannot step in ``model`` (None: nothing), one line."""
    extra = [f"{k} = {getattr(model, k):g}" for k in COEFFICIENT_NAMES if k not in PLANE_TERMS and getattr(model, k)]
    if not extra:
        return None
    return (f"{', '.join(extra)}: the kinematic plant steps {', '.join(PLANE_TERMS)} of the slip model only; set "
            "the turn, track-load and fore-aft terms to 0 (or use plant = \"physics\")")


@dataclass(frozen=True)
class GroundSlip:
    """The kinematic plant's true slip from a ground and a `SlopeModel`.

    Attributes
    ----------
    heading : HeadingSlip
        sigma's heading and speed terms on the plane.
    sigma_offset, i_offset : float
        sigma_0, added to the sigma profile; i_0, added to both longitudinal profiles.
    chi : float
        The true effective-track scale 1 / k_0.
    """

    heading: HeadingSlip
    sigma_offset: float
    i_offset: float
    chi: float


def ground_slip(ground, model):
    """`GroundSlip` of ``model`` (`SlopeModel`) on ``ground`` (`verify.sim.scenario_tables.Ground`)."""
    slope, down = math.radians(ground.slope_deg), math.radians(ground.downhill_deg)
    s0, sc, ss, uc, us = (float(e) for e in heading_coefficients(slope, down, model.as_tuple()))
    return GroundSlip(HeadingSlip(sigma_cos=sc, sigma_sin=ss, creep_cos=uc, creep_sin=us, creep_v0=CREEP_V0),
                      s0, float(model.i_0), 1.0 / float(model.k_0))
