"""derivations/hashes.py computes the expression hashes; derivations/law_hashes.py reads them back without SymPy."""
import subprocess
import sys

import pytest
import sympy as sp

from common.errors import UserError
from derivations import hashes, law_hashes


def test_the_law_hash_changes_with_the_law(monkeypatch):
    base = hashes.firmware_sha256()
    original = hashes.pose_law_expressions
    monkeypatch.setattr(hashes, "pose_law_expressions", lambda v, r: tuple(e + sp.Integer(1) for e in original(v, r)))
    changed = hashes.firmware_sha256()
    assert changed["law_and_wheels"] != base["law_and_wheels"]
    assert changed["recovery"] == base["recovery"] and changed["estimator"] == base["estimator"]


def test_recorded_hashes_name_every_law_and_the_firmware_law():
    from derivations.control_law import VARIANTS
    from derivations.reaching_law import REACHING_LAWS

    assert sorted(law_hashes.law_names()) == sorted(f"{v}/{r}" for v in VARIANTS for r in REACHING_LAWS)
    firmware = law_hashes.firmware_hashes()
    assert (firmware["law"], firmware["reaching"]) == law_hashes.FIRMWARE_LAW
    assert len(set(law_hashes.recorded()["laws"].values())) == len(law_hashes.law_names())  # all distinct
    with pytest.raises(UserError, match="my.json: law/reaching: exact/nope is not a derived law"):
        law_hashes.recorded_law_sha256("exact", "nope", "my.json: ")


def test_reading_the_hashes_imports_no_sympy():
    code = ("import sys\nfrom derivations.law_hashes import recorded_law_sha256\n"
            "recorded_law_sha256('exact', 'tanh')\nprint('sympy' in sys.modules)")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert proc.stdout.strip() == "False"
