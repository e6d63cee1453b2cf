"""Baseline: the Kanayama et al. (ICRA 1990) tracking controller, vectorised.

    v = v_r cos(theta_e) + K_x x_e,    omega = omega_r + v_r (K_y y_e + K_theta sin(theta_e))

with (x_e, y_e, theta_e) the reference pose in the robot frame (the paper's Eq. 12). The law is
derived once in `derivations.kanayama` (lambdified by `derivations.numeric.kanayama_function`,
the same expressions the generated C recovery uses); this module holds its gains and knows
nothing of slip.
"""
import numpy as np
from pydantic import Field

from common.schema import Number, Record, parse
from derivations.kanayama import DEFAULT_KANAYAMA_GAINS
from derivations.numeric import kanayama_function


class KanayamaGains(Record):
    """Gains of Kanayama's tracker (the recovery controller). Defaults:
    `derivations.kanayama.DEFAULT_KANAYAMA_GAINS` (critically damped at v_r = 1 m/s, natural
    frequency 8 rad/s, K_theta = 2 sqrt(K_y))."""

    kx: Number = Field(DEFAULT_KANAYAMA_GAINS["kx"], gt=0, description="K_x (1/s)")
    ky: Number = Field(DEFAULT_KANAYAMA_GAINS["ky"], gt=0, description="K_y (1/m^2)")
    ktheta: Number = Field(DEFAULT_KANAYAMA_GAINS["ktheta"], gt=0, description="K_theta (1/m)")

    @classmethod
    def from_mapping(cls, values, where="controller.kanayama"):
        """Build from a table of any subset of kx, ky, ktheta; `UserError` names a bad one."""
        return parse(cls, values, where)

    def as_dict(self):
        return self.model_dump()


DEFAULT_KANAYAMA = KanayamaGains()


def control(x, y, theta, xd, yd, thetad, vd, wd, kx, ky, ktheta):
    """(v, omega, denominator=1) of Kanayama's law for arrays of poses and references."""
    v, omega = kanayama_function()(x, y, theta, xd, yd, thetad, vd, wd, kx, ky, ktheta)
    v = np.asarray(v, dtype=float)
    return v, np.asarray(omega, dtype=float), np.ones_like(v)
