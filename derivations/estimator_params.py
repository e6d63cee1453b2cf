"""The online slip estimator's parameters (the C struct ``asmc_estimator_params``), without SymPy.

`EstimatorParams` is what a scenario's ``[estimate.online]`` table and a gains file's
``estimator`` object hold; `derivations.estimator_numeric` (the NumPy reference) and the
generated C take it. Kept apart from the estimator's expressions so that a gains file loads
without deriving anything.

Examples
--------
>>> EstimatorParams.from_mapping({"lambda_sigma": 0.97}).lambda_sigma
0.97
>>> EstimatorParams.from_mapping({"lambda_sigma": 1.5}, "my.json: estimator")
Traceback (most recent call last):
...
common.errors.UserError: my.json: estimator.lambda_sigma: must be <= 1, got 1.5
"""
from pydantic import Field, model_validator

from common.errors import UserError
from common.schema import Number, Record, bound_problems, parse

from .slip_bounds import I_MAX, I_MIN, SIGMA_MAX

_POSITIVE = {"gt": 0}
_FORGETTING = {"gt": 0, "le": 1}


class EstimatorParams(Record):
    """Tuning of the online slip estimator (the C struct ``asmc_estimator_params``, same names and
    order); a table of any subset of the fields (``[estimate.online]``)."""

    lambda_sigma: Number = Field(0.95, **_FORGETTING, description="forgetting factor of the sigma filter, in "
                                 "(0, 1] (memory about T / (1 - lambda))")
    lambda_p: Number = Field(0.998, **_FORGETTING, description="forgetting factor of the (p_L, p_R) filter, in "
                             "(0, 1]")
    v_min: Number = Field(0.05, **_POSITIVE, description="freeze below this forward speed (m/s): unobservable")
    gate_position: Number = Field(0.05, **_POSITIVE, description="a period whose position residual exceeds this "
                                  "(m) is an outlier and is not used")
    gate_heading: Number = Field(0.2, **_POSITIVE, description="likewise for the heading residual (rad)")
    cov_max: Number = Field(100.0, **_POSITIVE, description="upper bound of each covariance (trace for the 2x2): "
                            "no wind-up")
    sigma_max: Number = Field(SIGMA_MAX, **_POSITIVE, description="clamp |sigma| <= sigma_max")
    i_min: Number = Field(I_MIN, description="clamp i >= i_min")
    i_max: Number = Field(I_MAX - 1e-3, lt=1, description="clamp i <= i_max (i < 0.9 strictly), above i_min")
    sigma0: Number = Field(0.0, description="initial sigma estimate, |sigma0| <= sigma_max")
    i_left0: Number = Field(0.0, description="initial i_L estimate, in [i_min, i_max]")
    i_right0: Number = Field(0.0, description="initial i_R estimate, in [i_min, i_max]")
    P0_sigma: Number = Field(10.0, **_POSITIVE, description="initial variance of sigma (1/P0 is the weight of "
                             "the initial estimate, in (m/s)^2), at most cov_max")
    P0_p: Number = Field(10.0, **_POSITIVE, description="initial variance of p_L, p_R, at most cov_max")

    @model_validator(mode="after")
    def _consistent(self):
        problems = self.relation_problems()
        if problems:
            raise ValueError("; ".join(problems))
        return self

    def as_tuple(self):
        return tuple(self.model_dump().values())

    def as_dict(self):
        return self.model_dump()

    @classmethod
    def from_mapping(cls, values, where="estimator"):
        """Build from a table of any subset of the fields; `UserError` names a bad one."""
        return parse(cls, values, where)

    def relation_problems(self):
        """What is inconsistent between fields (each in its bounds)."""
        out = []
        if not self.i_min < self.i_max < 1:
            out.append(f"need i_min < i_max < 1, got {self.i_min:g}, {self.i_max:g}")
        if self.P0_sigma > self.cov_max or self.P0_p > self.cov_max:
            out.append("P0_sigma and P0_p must not exceed cov_max")
        if not abs(self.sigma0) <= self.sigma_max:
            out.append(f"|sigma0|={abs(self.sigma0):g} exceeds sigma_max")
        for name in ("i_left0", "i_right0"):
            if not self.i_min <= getattr(self, name) <= self.i_max:
                out.append(f"{name}={getattr(self, name):g} outside [i_min, i_max]")
        return out

    def problems(self):
        """List of what is invalid (empty when the parameters are usable), as the C check finds it."""
        return bound_problems(self) or self.relation_problems()

    def check(self, where="estimator"):
        """Raise `UserError` listing every problem; returns ``self``."""
        problems = self.problems()
        if problems:
            raise UserError(f"{where}: " + "; ".join(problems))
        return self


DEFAULT_ESTIMATOR = EstimatorParams()
