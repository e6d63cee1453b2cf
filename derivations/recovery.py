"""Recovery outside the sliding-mode law's domain: a smooth blend to Kanayama's tracker.

The sliding-mode laws divide omega (and v) by D = 1 + c X_e (`ControlLaw.omega_denominator`)
and are used only where D >= eps. Beyond that set (the reference more than 1/c behind the robot
along its heading) a hard stop never leaves it, and just above it the law commands bursts of
order 1/D. The recovery law is

    u = lambda u_smc(D_safe) + (1 - lambda) u_kanayama,      D_safe = max(D, D_low)

    lambda = h(D; D_low, D_high) * h(-rho; -E_high, -E_low) * h(cos theta_e; cos H_high, cos H_low)

with h(x; a, b) = t^2 (3 - 2 t), t = clamp((x - a) / (b - a), 0, 1) (C^1, 0 at a, 1 at b) and
rho = |p_d - p| the position error. So it is the sliding-mode law unchanged near the reference
(D >= D_high, rho <= E_low, |theta_e| <= H_low), Kanayama's law (defined for every pose,
`derivations.kanayama`, V' <= 0 proved there) near or beyond the singular set, far from the
reference or heading away from it, and a C^1 blend between. The command is a continuous
function of the state everywhere, so no step jumps to full speed near the threshold, and the
largest sliding-mode term ever weighted in is bounded by its value at D_low.

Why the position and heading factors: with saturated wheels the sliding-mode law is not
globally convergent even inside its domain (the common-factor saturation breaks s' = R(s)):
from a reversed heading 0.4 m inside a 3 m circle the tuned gains spiral out to 16 m. The
expressions here are shared by the simulation (`derivations.numeric`) and the generated C
(`asmc_control_recover`); nothing is retyped.
"""
from functools import cache

import sympy as sp

from .control_law import control_law, in_pose_coordinates
from .kanayama import KANAYAMA_GAINS, kanayama_law
from .symbols import X_d, X_p, Y_d, Y_p, theta_d, theta_p

D_low, D_high = sp.symbols("D_low D_high", positive=True)
E_low, E_high = sp.symbols("E_low E_high", positive=True)
H_low, H_high = sp.symbols("H_low H_high", positive=True)
BAND_PARAMS = (D_low, D_high, E_low, E_high, H_low, H_high)
RECOVERY_PARAMS = KANAYAMA_GAINS + BAND_PARAMS
"""Recovery parameters in argument order: K_x, K_y, K_theta, D_low, D_high, E_low, E_high,
H_low, H_high (the C struct ``asmc_recovery`` has the same order)."""
BAND_NAMES = ("band_low", "band_high", "radius_low", "radius_high", "heading_low_deg", "heading_high_deg")
DEFAULT_BANDS = {"band_low": 0.1, "band_high": 0.9, "radius_low": 0.25, "radius_high": 0.5,
                 "heading_low_deg": 60.0, "heading_high_deg": 90.0}
"""Defaults: the sliding-mode law alone where 1 + c X_e >= 0.9, within 0.25 m and 60 deg of the
reference; Kanayama's alone below 1 + c X_e = 0.1, beyond 0.5 m or 90 deg. The D band is wide
because a saturated robot crosses it at full wheel speed in a few steps (see the recovery_grid
campaign in verify/campaign/README.md for the measured command changes). Headings in degrees
in files, radians in `RECOVERY_PARAMS`."""


def smoothstep(x, a, b):
    """h(x; a, b): 0 for x <= a, 1 for x >= b, t^2 (3 - 2 t) between (C^1), t = (x - a) / (b - a).

    Examples
    --------
    >>> smoothstep(sp.Rational(7, 20), sp.Rational(1, 5), sp.Rational(1, 2))
    1/2
    """
    t = sp.Min(sp.Max((x - a) / (b - a), 0), 1)
    return t * t * (3 - 2 * t)


def blend_weight(d, rho, cos_heading):
    """lambda: the weight of the sliding-mode law (module docstring), 1 near the reference."""
    return (smoothstep(d, D_low, D_high) * smoothstep(-rho, -E_high, -E_low)
            * smoothstep(cos_heading, sp.cos(H_high), sp.cos(H_low)))


def guarded(expr, denominator):
    """``expr`` with every occurrence of ``denominator`` replaced by max(denominator, D_low).

    Raises AssertionError if ``expr`` still contains a bare ``denominator`` afterwards (the
    law would stay singular where the blend weight is zero, and 0 * inf is not 0).
    """
    safe = sp.Max(denominator, D_low)
    out = sp.sympify(expr).subs(denominator, safe)
    probe = sp.Symbol("probe")
    if out.subs(safe, probe).has(denominator) or sp.denom(sp.together(out.subs(safe, probe))).has(denominator):
        raise AssertionError(f"{denominator} survives the guard in {out}")
    return out


@cache
def recovery_law(variant="exact", reaching="tanh"):
    """(v, omega, D, lambda) of the blended law in pose coordinates (theta_e wrapped).

    The sliding-mode part uses the variant's error frame (Eq. 20 with its frame slip), the
    Kanayama part the no-slip frame of Eq. 12; both read the same pose and reference.

    Examples
    --------
    >>> v, omega, d, lam = recovery_law("exact", "tanh")
    >>> sorted(s.name for s in lam.free_symbols)[:4]
    ['D_high', 'D_low', 'E_high', 'E_low']
    """
    law = control_law(variant, reaching)
    den = law.omega_denominator
    v_smc = in_pose_coordinates(guarded(law.v, den), law.frame_slip)
    w_smc = in_pose_coordinates(guarded(law.omega, den), law.frame_slip)
    v_kan, w_kan = (in_pose_coordinates(e, 0) for e in kanayama_law())
    d = in_pose_coordinates(den, law.frame_slip)
    rho = sp.sqrt((X_d - X_p) ** 2 + (Y_d - Y_p) ** 2)
    lam = blend_weight(d, rho, sp.cos(theta_d - theta_p))
    return lam * v_smc + (1 - lam) * v_kan, lam * w_smc + (1 - lam) * w_kan, d, lam


def kanayama_pose_law():
    """(v, omega) of Kanayama's law in pose coordinates (the baseline controller)."""
    return tuple(in_pose_coordinates(e, 0) for e in kanayama_law())
