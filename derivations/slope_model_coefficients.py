"""The coefficients of the slip model with inputs (`derivations.slope_model`) as a file holds them, without SymPy.

`SlopeModelCoefficients` is a gains file's ``slip_model`` object: the identified (or hand-set)
coefficients the firmware's fixed mode evaluates each period (``ASMC_TUNED_SLIP_MODEL``, the C
struct ``asmc_slip_model``, `derivations.slope_model.COEFFICIENT_NAMES` order). Kept apart from the
model's expressions so that a gains file loads without deriving anything. Absent fields take the
defaults, which are the paper's model: sigma_0 alone, chi = 1, no longitudinal slip (Eqs. 8-11
exactly).

Examples
--------
>>> SlopeModelCoefficients().as_tuple()[:3], SlopeModelCoefficients().k_0
((0.0, 0.0, 0.0), 1.0)
>>> SlopeModelCoefficients.from_mapping({"k_0": -1.0}, "my.json: slip_model")
Traceback (most recent call last):
...
common.errors.UserError: my.json: slip_model.k_0: must be > 0, got -1.0
"""
from pydantic import Field

from common.schema import Number, Record, parse


class SlopeModelCoefficients(Record):
    """Coefficients of the slip model with inputs (`derivations.slope_model`; C struct ``asmc_slip_model``,
    same order): sigma, i and chi = 1/kappa from the IMU's body-frame gravity (g_x, g_y), the speed v and the
    turn rate omega. Every field defaults to the paper's model (sigma_0 alone, chi = 1, i = 0)."""

    sigma_0: Number = Field(0.0, description="constant lateral slip ratio (tan of the slip angle; the paper's "
                            "sigma, Eq. 7; positive drifts right)")
    a_s: Number = Field(0.0, description="cornering stiffness (-): sigma gains -a_s g_y at every speed")
    a_g: Number = Field(0.0, description="creep down the slope (m/s): sigma gains -a_g g_y c(v) / v, "
                        "c(v) = v^2 / (v^2 + v_0^2)")
    a_c: Number = Field(0.0, description="ICR shift ahead of the pose point per speed (s): x_eff gains a_c v")
    a_x: Number = Field(0.0, description="ICR shift with the fore-aft gravity (m s/rad): x_eff gains a_x g_x")
    a_w: Number = Field(0.0, description="ICR shift with side gravity and turn rate (m s^2/rad^2): x_eff gains "
                        "a_w g_y omega")
    a_cc: Number = Field(0.0, description="ICR shift in tight turns (s^2/rad^2): x_eff gains a_cc v |omega|")
    k_0: Number = Field(1.0, gt=0, description="inverse effective-track scale kappa = 1/chi on level ground "
                        "at rest (-); 1: the geometric track")
    k_y: Number = Field(0.0, description="kappa's share of |g_y| (side load transfer, -)")
    k_w: Number = Field(0.0, description="kappa's share of |omega| (s/rad)")
    k_yw: Number = Field(0.0, description="kappa's share of |g_y| |omega| (s/rad)")
    i_0: Number = Field(0.0, gt=-1, lt=1, description="longitudinal slip of both sides (-, signed)")
    i_x: Number = Field(0.0, description="longitudinal slip's share of the fore-aft gravity g_x (-)")

    @classmethod
    def from_mapping(cls, values, where="slip_model"):
        """Build from a table of any subset of the fields; `UserError` ``<where>.<field>: ...``."""
        return parse(cls, values, where)

    @classmethod
    def from_chi(cls, chi, **fields):
        """The model whose track scale is ``chi`` everywhere (k_0 = 1/chi), with ``fields`` set."""
        return cls(**{**fields, "k_0": 1.0 / chi})

    def as_dict(self):
        return self.model_dump()

    def as_tuple(self):
        """The values in `SLOPE_MODEL_NAMES` order."""
        return tuple(float(getattr(self, name)) for name in SLOPE_MODEL_NAMES)


SLOPE_MODEL_NAMES = tuple(SlopeModelCoefficients.model_fields)
"""The field order: `derivations.slope_model.COEFFICIENT_NAMES` (a test keeps them equal)."""
PAPER_MODEL = SlopeModelCoefficients()
"""sigma_0 = 0 alone, chi = 1, i = 0: Eqs. 8-11 exactly (``ASMC_TUNED_SLIP_MODEL`` without a model)."""
