"""SHA-256 of the derived expressions: what a set of gains was tuned for and what the C came from.

`table` hashes every law a gains file can name (variant/reaching, `derivations.numeric.law_sha256`)
and the expressions the firmware is generated from (the shipped law with the inverse of Eq. 8,
the recovery blend, the online estimator). `python -m derivations` writes the table to
``generated/law_hashes.json``; readers (the gains loader, codegen's banners) read that file
through `derivations.law_hashes` in milliseconds instead of deriving the law again.

Examples
--------
>>> from derivations.law_hashes import recorded_law_sha256
>>> recorded_law_sha256("exact", "tanh") == law_sha256("exact", "tanh")   # the committed file is current
True
"""
import hashlib
import json

import sympy as sp

from .control_law import VARIANTS
from .kinematics import body_to_wheel
from .law_hashes import FIRMWARE_LAW
from .numeric import law_sha256, pose_law_expressions
from .reaching_law import REACHING_LAWS
from .recovery import recovery_law
from .slip_estimator import estimator_update


def _sha256(expressions):
    return hashlib.sha256("\n".join(sp.srepr(e) for e in expressions).encode()).hexdigest()


def firmware_sha256(variant=FIRMWARE_LAW[0], reaching=FIRMWARE_LAW[1]):
    """{law_and_wheels, recovery, estimator}: SHA-256 of the expressions the generated C implements.

    ``law_and_wheels``: the law in pose coordinates (v, omega, omega's denominator) and the
    wheel speeds of Eq. 8 solved (`derivations.kinematics.body_to_wheel`): ``ASMC_LAW_SHA256``.
    ``recovery``: the recovery blend (`derivations.recovery.recovery_law`). ``estimator``: the
    estimator's staged update (`derivations.slip_estimator.estimator_update`).
    """
    stages, outputs = estimator_update()
    estimator = "\n".join(f"{sp.srepr(s)} = {sp.srepr(e)}" for s, e in stages) + "\n" + sp.srepr(outputs)
    return {"law_and_wheels": _sha256((*pose_law_expressions(variant, reaching), *body_to_wheel())),
            "recovery": _sha256(recovery_law(variant, reaching)),
            "estimator": hashlib.sha256(estimator.encode()).hexdigest()}


def table():
    """The content of ``generated/law_hashes.json`` (see `derivations.law_hashes` for its keys)."""
    return {"about": "SHA-256 of the derived expressions (derivations/hashes.py; python -m derivations writes "
                     "this file). laws: what a gains file's law_sha256 must equal, per variant/reaching. "
                     "firmware: the expressions the generated C implements.",
            "laws": {f"{v}/{r}": law_sha256(v, r) for v in VARIANTS for r in REACHING_LAWS},
            "firmware": {"law": FIRMWARE_LAW[0], "reaching": FIRMWARE_LAW[1], **firmware_sha256()}}


def text():
    """``table()`` as the committed JSON text (sorted keys, 2-space indent)."""
    return json.dumps(table(), indent=2, sort_keys=True) + "\n"
