"""Baseline: the Kanayama et al. (ICRA 1990) tracking controller, vectorised.

    v = v_r cos(theta_e) + K_x x_e,    omega = omega_r + v_r (K_y y_e + K_theta sin(theta_e))

with (x_e, y_e, theta_e) the reference pose in the robot frame (the paper's Eq. 12). The law is
derived once in `derivations.kanayama` (lambdified by `derivations.numeric.kanayama_function`,
the same expressions the generated C recovery uses); this module holds its gains and knows
nothing of slip.
"""
from dataclasses import asdict, dataclass

import numpy as np

from common.errors import UserError
from common.validate import table_number
from derivations.numeric import kanayama_function


@dataclass(frozen=True)
class KanayamaGains:
    """K_x (1/s), K_y (1/m^2), K_theta (1/m). Defaults: critically damped at v_r = 1 m/s,
    natural frequency 8 rad/s (K_theta = 2 sqrt(K_y))."""

    kx: float = 10.0
    ky: float = 64.0
    ktheta: float = 16.0

    @classmethod
    def from_mapping(cls, values, where="controller.kanayama"):
        if not isinstance(values, dict):
            raise UserError(f"{where}: expected a table with kx, ky, ktheta")
        extra = sorted(set(values) - {"kx", "ky", "ktheta"})
        if extra:
            raise UserError(f"{where}.{extra[0]}: unknown Kanayama gain (kx, ky, ktheta)")
        out = {}
        for name, default in asdict(cls()).items():
            out[name] = table_number(values, name, where, default, low=0.0, low_open=True)
        return cls(**out)

    def as_dict(self):
        return asdict(self)


DEFAULT_KANAYAMA = KanayamaGains()


def control(x, y, theta, xd, yd, thetad, vd, wd, kx, ky, ktheta):
    """(v, omega, denominator=1) of Kanayama's law for arrays of poses and references."""
    v, omega = kanayama_function()(x, y, theta, xd, yd, thetad, vd, wd, kx, ky, ktheta)
    v = np.asarray(v, dtype=float)
    return v, np.asarray(omega, dtype=float), np.ones_like(v)
