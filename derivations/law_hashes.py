"""The recorded hashes of the derived expressions, ``generated/law_hashes.json``, read without SymPy.

`derivations.hashes` computes them (SymPy, seconds) and `python -m derivations` writes the file;
everything else reads it here (milliseconds): the gains loader checks a file's ``law_sha256``
against `recorded_law_sha256`, codegen stamps `firmware_hashes` into the C banners.
``tests/test_generated_current.py`` keeps the file equal to a fresh derivation.

Examples
--------
>>> len(recorded_law_sha256("exact", "tanh"))
64
>>> recorded_law_sha256("exact", "nope", "my.json: ")  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
common.errors.UserError: my.json: law/reaching: exact/nope is not a derived law (one of: exact/double_power, ...)
"""
from functools import cache
from pathlib import Path

from common.errors import UserError
from common.files import read_json

FIRMWARE_LAW = ("exact", "tanh")
"""(variant, reaching law) the generated C implements: codegen generates it, the C checks run it."""
PATH = Path(__file__).resolve().parent / "generated" / "law_hashes.json"


@cache
def recorded(path=PATH):
    """The parsed file: ``{"laws": {"variant/reaching": sha256}, "firmware": {...}, "about": ...}``."""
    return read_json(path)


def law_names():
    """Every ``variant/reaching`` pair a gains file may name, in the file's order."""
    return list(recorded()["laws"])


def recorded_law_sha256(variant, reaching, where=""):
    """The recorded SHA-256 of a law (`derivations.numeric.law_sha256`); `UserError` if it is not derived.

    ``where`` prefixes the message (``"my.json: "``).
    """
    key = f"{variant}/{reaching}"
    laws = recorded()["laws"]
    if key not in laws:
        raise UserError(f"{where}law/reaching: {key} is not a derived law (one of: {', '.join(laws)})")
    return laws[key]


def firmware_hashes():
    """{law, reaching, law_and_wheels, recovery, estimator} of the generated C.

    The values of `derivations.hashes.firmware_sha256`, as recorded.
    """
    return dict(recorded()["firmware"])
