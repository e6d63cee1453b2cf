"""The coefficients of the slip model with inputs (`derivations.slope_model`) as a file holds them, without SymPy.

`SlopeModelCoefficients` is the one schema of the 13 coefficients: their names (in
`derivations.slope_model.COEFFICIENT_NAMES` order, the C struct ``asmc_slip_model``'s), descriptions
and physical bounds (`derivations.slip_bounds`). Kept apart from the model's expressions so that a
file loads without deriving anything. Two files hold it, with different defaults for an absent key:

* a gains file's ``slip_model`` (`derivations.gains`), the fixed model the firmware evaluates each
  period (``ASMC_TUNED_SLIP_MODEL``): `SlopeModelCoefficients` itself, whose defaults are the
  paper's model (sigma_0 alone, chi = 1, no longitudinal slip: Eqs. 8-11 exactly);
* a scenario's ``[slip.model]`` (`verify.sim.ground_slip.SlopeModel`): the same fields with a
  calibrated prior as defaults, made by `SlopeModelCoefficients.with_defaults`.

Examples
--------
>>> SlopeModelCoefficients().as_tuple()[:3], SlopeModelCoefficients().k_0
((0.0, 0.0, 0.0), 1.0)
>>> SlopeModelCoefficients.from_mapping({"k_0": -1.0}, "my.json: slip_model")
Traceback (most recent call last):
...
common.errors.UserError: my.json: slip_model.k_0: must be >= 0.2, got -1.0
>>> Prior = SlopeModelCoefficients.with_defaults("Prior", {"a_g": 0.1, "k_0": 0.5}, "A prior.")
>>> Prior().a_g, Prior(k_0=0.6).k_0, Prior.bounds() == SlopeModelCoefficients.bounds()
(0.1, 0.6, True)
"""
import copy

from pydantic import Field, create_model

from common.schema import Number, Record, parse

from .slip_bounds import CHI_MAX, CHI_MIN, CREEP_MAX, I_BOUND, SIGMA_MAX


class SlopeModelCoefficients(Record):
    """Coefficients of the slip model with inputs (`derivations.slope_model`; C struct ``asmc_slip_model``,
    same order): v_y = -sigma_0 v + a_s g_y v + a_g g_y c(v) + x_eff omega, x_eff = a_c v + a_x g_x + a_w g_y
    omega + a_cc v |omega|, 1/chi = k_0 + k_y |g_y| + k_w |omega| + k_yw |g_y| |omega|, i = i_0 + i_x g_x; g the
    IMU's body-frame gravity (unit, x forward, y left), c(v) = v^2 / (v^2 + v_0^2). Every field defaults to the
    paper's model (sigma_0 alone, chi = 1, i = 0)."""

    sigma_0: Number = Field(0.0, ge=-SIGMA_MAX, le=SIGMA_MAX, description="constant lateral slip ratio (tan of "
                            "the slip angle; the paper's sigma, Eq. 7; positive drifts right) (-)")
    a_s: Number = Field(0.0, ge=-SIGMA_MAX, le=SIGMA_MAX, description="cornering stiffness: sigma gains -a_s g_y "
                        "at every speed (-)")
    a_g: Number = Field(0.0, ge=-CREEP_MAX, le=CREEP_MAX, description="creep velocity down the slope per unit "
                        "cross-slope gravity: sigma gains -a_g g_y c(v) / v (m/s)")
    a_c: Number = Field(0.0, description="ICR shift ahead of the pose point per unit speed: x_eff gains a_c v (s)")
    a_x: Number = Field(0.0, description="ICR shift with the fore-aft gravity: x_eff gains a_x g_x (m s/rad)")
    a_w: Number = Field(0.0, description="ICR shift with side gravity and turn rate: x_eff gains a_w g_y omega "
                        "(m s^2/rad^2)")
    a_cc: Number = Field(0.0, description="ICR shift in tight turns: x_eff gains a_cc v |omega| (s^2/rad^2)")
    k_0: Number = Field(1.0, ge=1 / CHI_MAX, le=1 / CHI_MIN, description="1/chi, the inverse effective-track "
                        "scale on level ground at rest; 1: the geometric track (-)")
    k_y: Number = Field(0.0, description="1/chi's share of |g_y| (side load transfer, -)")
    k_w: Number = Field(0.0, description="1/chi's share of |omega| (s/rad)")
    k_yw: Number = Field(0.0, description="1/chi's share of |g_y| |omega| (s/rad)")
    i_0: Number = Field(0.0, ge=-I_BOUND, le=I_BOUND, description="longitudinal slip of both sides (-, signed)")
    i_x: Number = Field(0.0, description="longitudinal slip's share of the fore-aft gravity g_x (-)")

    @classmethod
    def from_mapping(cls, values, where="slip_model"):
        """Build from a table of any subset of the fields; `UserError` ``<where>.<field>: ...``."""
        return parse(cls, values, where)

    @classmethod
    def from_chi(cls, chi, **fields):
        """The model whose track scale is ``chi`` everywhere (k_0 = 1/chi), with ``fields`` set."""
        return cls(**{**fields, "k_0": 1.0 / chi})

    @classmethod
    def with_defaults(cls, name, defaults, doc):
        """A schema of these fields (same names, types, bounds, descriptions) whose absent keys take ``defaults``.

        ``defaults``: {coefficient: value} (others keep this class's); ``doc``: the new class's docstring.
        """
        fields = {}
        for key, info in cls.model_fields.items():
            changed = copy.copy(info)
            changed.default = float(defaults.get(key, info.default))
            fields[key] = (info.annotation, changed)
        return create_model(name, __base__=cls, __doc__=doc, __module__=cls.__module__, **fields)

    @classmethod
    def bounds(cls):
        """{coefficient: (low, high)} of the bounded coefficients (the others are unbounded)."""
        out = {}
        for key, info in cls.model_fields.items():
            low = next((m.ge for m in info.metadata if getattr(m, "ge", None) is not None), None)
            high = next((m.le for m in info.metadata if getattr(m, "le", None) is not None), None)
            if low is not None or high is not None:
                out[key] = (low, high)
        return out

    def as_dict(self):
        """{coefficient: value}, the file's table."""
        return self.model_dump()

    def as_tuple(self):
        """The values in `SLOPE_MODEL_NAMES` order."""
        return tuple(float(getattr(self, name)) for name in SLOPE_MODEL_NAMES)


SLOPE_MODEL_NAMES = tuple(SlopeModelCoefficients.model_fields)
"""The field order: `derivations.slope_model.COEFFICIENT_NAMES` (a test keeps them equal)."""
PAPER_MODEL = SlopeModelCoefficients()
"""sigma_0 = 0 alone, chi = 1, i = 0: Eqs. 8-11 exactly (``ASMC_TUNED_SLIP_MODEL`` without a model)."""
