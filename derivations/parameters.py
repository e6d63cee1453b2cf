"""`ParameterSet`: what the estimators' and the aid rule's parameter dataclasses share (field order, validation).

Examples
--------
>>> from dataclasses import dataclass
>>> @dataclass(frozen=True)
... class Demo(ParameterSet):
...     gain: float = 1.0
...     def problems(self):
...         return [] if self.gain > 0 else [f"gain={self.gain:g} must be > 0"]
>>> Demo(2.0).check().as_tuple()
(2.0,)
"""
from dataclasses import fields

from common.errors import UserError


class ParameterSet:
    """Mixin for a frozen dataclass of parameters with a ``problems()`` method (list of what is invalid)."""

    WHERE = "parameters"

    def as_tuple(self):
        """The values in field order (the future C struct's)."""
        return tuple(getattr(self, f.name) for f in fields(self))

    def check(self, where=None):
        """Raise `UserError` listing every problem; returns ``self``."""
        problems = self.problems()
        if problems:
            raise UserError(f"{where or self.WHERE}: " + "; ".join(problems))
        return self
