"""Controller gains and the firmware gains file: the paper's constraints as field bounds, read without SymPy.

`Gains` holds xi1, xi2, k1, k2, alpha, beta, c with the paper's constraints as bounds (Eq. 17:
xi, k > 0, alpha > 1, 0 < beta < 1; Eq. 15: c > 0): a `Gains` that exists meets them.
`GainsFile` is the file the firmware is generated from (``python -m codegen --gains FILE``)::

    {"law": "exact", "reaching": "tanh",
     "gains": {"xi1": .., "xi2": .., "k1": .., "k2": .., "alpha": .., "beta": .., "c": ..},
     "law_sha256": "..."                      optional; must equal derivations/generated/law_hashes.json
     "estimator": {"lambda_sigma": .., ...}   optional; fields of EstimatorParams, defaults for the rest
     "slip_model": {"sigma_0": .., ...}       optional; SlopeModelCoefficients (ASMC_TUNED_SLIP_MODEL)
     "tuned_for": {"rates_hz": [..], "vehicles": [..], "scenarios": [..]}        optional
     "tuning_record": "tuning_record.json"}   optional; the tuner's report, relative to this file

`load_gains` is the one reader of it (codegen, the tuner, the checks). It reads JSON and the
recorded law hashes (`derivations.law_hashes`), never the derivation: a few milliseconds.

Examples
--------
>>> Gains(1.5, 1.5, 3.0, 3.0, 1.5, 0.5, 2.0).as_dict()["alpha"]
1.5
>>> Gains.from_mapping({**DEFAULT_GAINS.as_dict(), "alpha": 0.9}, "my.json: gains")
Traceback (most recent call last):
...
common.errors.UserError: my.json: gains.alpha: must be > 1, got 0.9
>>> f = GainsFile.model_validate({"law": "exact", "reaching": "tanh", "gains": DEFAULT_GAINS.as_dict()})
>>> f.gains == DEFAULT_GAINS, f.estimator_params() == DEFAULT_ESTIMATOR
(True, True)
"""
from pathlib import Path
from typing import Annotated

from pydantic import Field, model_validator

from common.errors import UserError
from common.files import read_json
from common.schema import Limit, Number, Record, Schema, Text, parse

from .estimator_params import DEFAULT_ESTIMATOR, EstimatorParams
from .law_hashes import law_names, recorded_law_sha256
from .slope_model_coefficients import SlopeModelCoefficients


class Gains(Record):
    """Gains of the surfaces (Eq. 15: c) and reaching laws (Eq. 17: xi, k, alpha, beta).

    Built from keywords or, in `GAIN_NAMES` order, positionally (a broken bound raises pydantic's
    ``ValidationError``: a defect of the caller); `from_mapping` reads a table of a file, where a
    broken bound is a one-line `UserError`.
    """

    xi1: Number = Field(gt=0, description="xi_1: power-term gain of the s_1 reaching law (Eq. 17)")
    xi2: Number = Field(gt=0, description="xi_2: power-term gain of the s_2 reaching law (Eq. 17)")
    k1: Number = Field(gt=0, description="k_1: linear-term gain of the s_1 reaching law (Eq. 17)")
    k2: Number = Field(gt=0, description="k_2: linear-term gain of the s_2 reaching law (Eq. 17)")
    alpha: Number = Field(gt=1, description="alpha: exponent of the power term (Eq. 17)")
    beta: Number = Field(gt=0, lt=1, description="beta: exponent of the linear term (Eq. 17)")
    c: Number = Field(gt=0, description="c: heading weight of the surface s_2 (Eq. 15)")

    @classmethod
    def from_mapping(cls, values, where="gains"):
        """Build from a table with exactly the keys of `GAIN_NAMES`; `UserError` ``<where>.<gain>: ...``."""
        return parse(cls, values, where)

    def check(self, where="gains"):
        """``self``: the bounds were checked when it was built (kept for the callers that chain it)."""
        return self

    def as_dict(self):
        return self.model_dump()

    def as_tuple(self):
        return tuple(getattr(self, name) for name in GAIN_NAMES)


GAIN_NAMES = tuple(Gains.model_fields)
"""xi1, xi2, k1, k2, alpha, beta, c: the keys of a gains file and the fields of the C struct, in this order."""

# A starting point, not the paper's (it gives none): moderate gains for the unit circle.
DEFAULT_GAINS = Gains(xi1=1.5, xi2=1.5, k1=3.0, k2=3.0, alpha=1.5, beta=0.5, c=2.0)


class TunedVehicle(Schema):
    """A vehicle of the tuning set."""

    track_width: Number = Field(gt=0, description="geometric track b_w (m)")
    wheel_radius: Number = Field(gt=0, description="wheel radius R_c (m)")
    wheel_speed_limit: Limit = Field(gt=0, description='wheel surface-speed limit (m/s); "inf": none')


class TunedScenario(Schema):
    """A scenario of the tuning set."""

    name: Text = Field(description="the scenario's name")
    file: Text | None = Field(None, description="its file, as the tuner was given it")
    rate_hz: Number | None = Field(None, gt=0, description="its controller rate (Hz)")
    vehicle: TunedVehicle | None = Field(None, description="its vehicle")


class TunedFor(Schema):
    """What the gains were tuned for; codegen writes it into the gains header."""

    rates_hz: list[Annotated[Number, Field(gt=0)]] = Field(min_length=1, description="every controller rate (Hz)")
    vehicles: list[TunedVehicle] = Field(min_length=1, description="every distinct vehicle")
    scenarios: list[TunedScenario] = Field(min_length=1, description="every tuning scenario")


class GainsFile(Schema):
    """The firmware gains file: the seven gains, the law they are for, and optionally the estimator's settings."""

    law: Text = Field(description="law variant the gains are for (derivations.control_law.VARIANTS)")
    reaching: Text = Field(description="reaching law (derivations.reaching_law.REACHING_LAWS)")
    gains: Gains = Field(description="the seven gains (ASMC_TUNED_GAINS)")
    law_sha256: Text | None = Field(None, description="SHA-256 of the law's expressions the gains were tuned for; "
                                                     "must equal derivations/generated/law_hashes.json")
    estimator: EstimatorParams | None = Field(
        None, description="online estimator parameters (ASMC_TUNED_ESTIMATOR_PARAMS); default DEFAULT_ESTIMATOR")
    slip_model: SlopeModelCoefficients | None = Field(
        None, description="coefficients of the slip model with inputs (derivations.slope_model) the firmware's fixed "
        "mode evaluates each period (ASMC_TUNED_SLIP_MODEL); default: sigma_0 alone (Eqs. 8-11)")
    tuned_for: TunedFor | None = Field(None, description="rates, vehicles and scenarios of the tuning set")
    tuning_record: Text | None = Field(None, description="the tuner's report, a path relative to this file")

    @model_validator(mode="after")
    def _law_is_derived(self):
        if f"{self.law}/{self.reaching}" not in law_names():
            raise ValueError(f"law/reaching: {self.law}/{self.reaching} is not a derived law "
                             f"(one of: {', '.join(law_names())})")
        expected = recorded_law_sha256(self.law, self.reaching)
        if self.law_sha256 is not None and self.law_sha256 != expected:
            raise ValueError(f"law_sha256: the gains were tuned for other expressions of {self.law}/{self.reaching} "
                             f"than derivations/ now gives ({self.law_sha256[:12]}... against {expected[:12]}... "
                             "in derivations/generated/law_hashes.json): re-tune")
        return self

    def estimator_params(self):
        """The file's estimator parameters, or `DEFAULT_ESTIMATOR` when it has none."""
        return DEFAULT_ESTIMATOR if self.estimator is None else self.estimator

    def record_path(self, path):
        """Where the tuning record of the gains file at ``path`` is (None when it names none)."""
        return None if self.tuning_record is None else Path(path).parent / self.tuning_record

    def as_json(self):
        """The file's content as a dict for `json.dumps` (absent optional keys left out)."""
        return self.model_dump(exclude_none=True)


def load_gains(path):
    """The `GainsFile` at ``path``; `UserError` ``<path>: <field>: <problem>`` on the first problem.

    Reads JSON and the recorded law hashes only (no SymPy). A file holding only the seven gains (a
    hand-written one) is refused with the smallest valid file spelled out.
    """
    data = read_json(path)
    if isinstance(data, dict) and data and set(data) <= set(GAIN_NAMES):
        gains = ", ".join(f'"{n}": ...' for n in GAIN_NAMES)
        raise UserError(f'{path}: the gains need the law they are for: write {{"law": "exact", "reaching": "tanh", '
                        f'"gains": {{{gains}}}}}')
    return parse(GainsFile, data, f"{path}:")
