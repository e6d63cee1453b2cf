"""NumPy reference of every control law, lambdified from the SymPy expressions (never retyped).

All functions broadcast over arrays, so a batch of states is one call.
"""
import hashlib
from functools import lru_cache

import numpy as np
import sympy as sp

from .control_law import control_law, in_pose_coordinates
from .gains import Gains
from .symbols import GAINS, POSE, REFERENCE, sigma

LAW_ARGS = POSE + REFERENCE + (sigma,) + GAINS
"""Argument order of every lambdified law: pose (3), reference (5), sigma, gains (7)."""

SINGULAR_EPS = 1e-6
"""Double-precision threshold on omega's denominator 1 + c X_e (the C code's ASMC_SINGULAR_EPS)."""


def outside_domain(omega_denominator, eps=SINGULAR_EPS):
    """True where the law must not be used: 1 + c X_e < eps, or not a number.

    Signed on purpose: beyond the singular set (1 + c X_e < 0) |X_e| still shrinks, so the
    loop must cross 1 + c X_e = 0 and omega passes through infinity (derivation report).
    """
    return ~(np.asarray(omega_denominator) >= eps)


def pose_law_expressions(variant, reaching):
    """(v, omega, omega_denominator) of a law in pose coordinates, theta_e wrapped."""
    law = control_law(variant, reaching)
    return tuple(in_pose_coordinates(e, law.frame_slip) for e in (law.v, law.omega, law.omega_denominator))


@lru_cache(maxsize=None)
def law_sha256(variant, reaching):
    """SHA-256 (hex) of a law's expressions in pose coordinates: what a set of gains was tuned for.

    A gains file records it; code generation refuses gains whose law no longer has this hash
    (the derivation changed since tuning), so firmware never ships gains tuned for another law.

    Examples
    --------
    >>> law_sha256("exact", "tanh") == law_sha256("exact", "tanh") != law_sha256("exact", "sgn")
    True
    """
    text = "\n".join(sp.srepr(e) for e in pose_law_expressions(variant, reaching))
    return hashlib.sha256(text.encode()).hexdigest()


@lru_cache(maxsize=None)
def control_function(variant="exact", reaching="tanh"):
    """Vectorised f(*LAW_ARGS) -> (v, omega, omega_denominator) for one law."""
    exprs = pose_law_expressions(variant, reaching)
    return sp.lambdify(LAW_ARGS, exprs, modules="numpy", cse=True)


def control(pose, reference, slip, gains, variant="exact", reaching="tanh", check_gains=True):
    """Evaluate a control law on a batch.

    Parameters
    ----------
    pose : array_like, shape (..., 3)
        (X_p, Y_p, theta_p).
    reference : array_like, shape (..., 5)
        (X_d, Y_d, theta_d, v_d, omega_d).
    slip : array_like, shape (...)
        Lateral slip ratio sigma the controller assumes (0 for none).
    gains : Gains or dict
    variant, reaching : str
    check_gains : bool
        Enforce the paper's constraints (`Gains.check`); off to probe the law outside them.

    Returns
    -------
    v, omega, omega_denominator : ndarray
        Body speed command and the value omega was divided by (singular where ~0).
    """
    if not isinstance(gains, Gains):
        gains = Gains.from_mapping(gains)
    if check_gains:
        gains.check()
    pose = np.asarray(pose, dtype=float)
    reference = np.asarray(reference, dtype=float)
    f = control_function(variant, reaching)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = f(*np.moveaxis(pose, -1, 0), *np.moveaxis(reference, -1, 0), np.asarray(slip, dtype=float),
                *gains.as_tuple())
    shape = np.broadcast_shapes(pose.shape[:-1], reference.shape[:-1], np.shape(slip))
    return tuple(np.broadcast_to(np.asarray(o, dtype=float), shape) for o in out)
