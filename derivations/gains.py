"""Controller gains (xi1, xi2, k1, k2, alpha, beta, c) and the constraints they must meet."""
import math
from dataclasses import asdict, dataclass, fields

from common.errors import UserError
from common.validate import table_number

from .symbols import GAIN_NAMES


@dataclass(frozen=True)
class Gains:
    """Gains of the surfaces (Eq. 15: c) and reaching laws (Eq. 17: xi, k, alpha, beta)."""

    xi1: float
    xi2: float
    k1: float
    k2: float
    alpha: float
    beta: float
    c: float

    @classmethod
    def from_mapping(cls, values, where="gains"):
        """Build from a dict with exactly the keys of `GAIN_NAMES`; `UserError` names the problem."""
        if not isinstance(values, dict):
            raise UserError(f"{where}: expected a table of gains, got {type(values).__name__}")
        missing = [n for n in GAIN_NAMES if n not in values]
        extra = sorted(set(values) - set(GAIN_NAMES))
        if missing or extra:
            raise UserError(f"{where}: missing gains {missing}" if missing else f"{where}: unknown gains {extra}")
        # Finiteness and the paper's constraints are `check`'s job: here only "is it a number".
        return cls(**{name: table_number(values, name, where, finite=False) for name in GAIN_NAMES})

    def as_dict(self):
        return asdict(self)

    def as_tuple(self):
        return tuple(getattr(self, f.name) for f in fields(self))

    def check(self, where="gains"):
        """Raise `UserError` unless the paper's constraints hold (Eq. 17: xi, k > 0, alpha > 1,
        0 < beta < 1; Eq. 15: c > 0). Returns ``self`` for chaining."""
        problems = []
        for name in GAIN_NAMES:
            if not math.isfinite(getattr(self, name)):
                problems.append(f"{name}={getattr(self, name)} is not finite")
        for name in ("xi1", "xi2", "k1", "k2", "c"):
            if getattr(self, name) <= 0:
                problems.append(f"{name}={getattr(self, name):g} must be > 0")
        if not self.alpha > 1:
            problems.append(f"alpha={self.alpha:g} must be > 1")
        if not 0 < self.beta < 1:
            problems.append(f"beta={self.beta:g} must be in (0, 1)")
        if problems:
            raise UserError(f"{where}: " + "; ".join(problems))
        return self


# A starting point, not the paper's (it gives none): moderate gains for the unit circle.
DEFAULT_GAINS = Gains(xi1=1.5, xi2=1.5, k1=3.0, k2=3.0, alpha=1.5, beta=0.5, c=2.0)
