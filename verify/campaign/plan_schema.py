"""The ``[plan]`` table of a ``kind = "plan"`` campaign spec: named runs of scenario files (`Plan`).

A plan lists its runs instead of drawing them: every group runs its cases x gains x variants, each
run the scenario file ``{case}_{variant.file}.toml`` with the variant's changes and the named gains.
A variant with ``identify`` runs after the others: its slip is identified from another run's log
(`verify.campaign.plan`). A report reads the runs by (case, gains, variant).
"""
from typing import Literal

from pydantic import Field, model_validator

from common.schema import Number, Schema, Text


class PlanGains(Schema):
    """A named gain set: a gains file's gains (absent: the shipped ``tuning/gains.json``), k2 scaled."""

    file: Text | None = Field(None, description="a gains file, relative to the spec (absent: the shipped gains)")
    k2_scale: Number = Field(1.0, gt=0, le=10, description="factor on the lateral gain k2 of those gains")


class PlanIdentify(Schema):
    """How a variant's slip is identified from another run's log (`tuning.slip_identification`)."""

    source: Text = Field(description="the variant (same case) whose run's log is fitted")
    model: Literal["constant", "heading"] = Field(description='"constant": sigma, i_L, i_R; "heading": also '
                                                  "sigma_cos, sigma_sin of sigma(theta)")
    icr_expansion: Number = Field(gt=0, le=10, description="the track factor chi held in the fit, and "
                                 "believed by the controller told its result (estimate.icr_expansion)")
    after_s: Number = Field(5.0, ge=0, description="s: the log before this is left out (the start transient)")


class PlanVariant(Schema):
    """One way of running a case: a scenario file and what changes in it."""

    file: Text = Field(min_length=1, description="the scenario file's suffix: {case}_{file}.toml")
    set: dict = Field({}, description="scenario keys set on the file's table (sub-tables merged), e.g. "
                      "{ estimate = { mode = \"oracle\" } }")
    unset: list[Text] = Field([], description="dotted scenario keys removed from the file's table (back to their "
                              "defaults), e.g. \"estimate.online\"")
    identify: Text | None = Field(None, description="a table of [plan.identify]: the slip told to the controller is "
                                  "identified from that source run's log")
    identify_gains: Text | None = Field(None, description="the gains (a [plan.gains] name) of the source run "
                                        "(absent: this run's)")


class PlanGroup(Schema):
    """Runs cases x gains x variants."""

    name: Text = Field(min_length=1, description="what the group is for")
    cases: list[Text] = Field(min_length=1, description="case names: the scenario files' prefix")
    gains: list[Text] = Field(min_length=1, description="names of [plan.gains] tables")
    variants: list[Text] = Field(min_length=1, description="names of [plan.variants] tables")


class Plan(Schema):
    """The runs of a ``kind = "plan"`` campaign."""

    scenarios: Text = Field(description="folder of the case scenario files, relative to the spec")
    gains: dict[str, PlanGains] = Field(min_length=1, description="named gain sets")
    identify: dict[str, PlanIdentify] = Field({}, description="named slip identifications")
    variants: dict[str, PlanVariant] = Field(min_length=1, description="named variants")
    groups: list[PlanGroup] = Field(min_length=1, description="the groups of runs, in run order")

    @model_validator(mode="after")
    def _references(self):
        for j, g in enumerate(self.groups):
            for what, names, known in (("gains", g.gains, self.gains), ("variants", g.variants, self.variants)):
                bad = [n for n in names if n not in known]
                if bad:
                    raise ValueError(f"groups[{j}].{what}: {bad[0]!r} is not a table of [plan.{what}]")
        for name, v in self.variants.items():
            if v.identify is not None and v.identify not in self.identify:
                raise ValueError(f"variants.{name!r}.identify: {v.identify!r} is not a table of [plan.identify]")
            if v.identify_gains is not None and v.identify_gains not in self.gains:
                raise ValueError(f"variants.{name!r}.identify_gains: {v.identify_gains!r} is not a table of "
                                 "[plan.gains]")
            if v.identify is None and v.identify_gains is not None:
                raise ValueError(f"variants.{name!r}.identify_gains: needs identify")
        for name, ident in self.identify.items():
            source = self.variants.get(ident.source)
            if source is None:
                raise ValueError(f"identify.{name!r}.source: {ident.source!r} is not a table of [plan.variants]")
            if source.identify is not None:
                raise ValueError(f"identify.{name!r}.source: {ident.source!r} is itself identified (one stage only)")
        return self
