"""Committed generated files must equal a fresh regeneration, byte for byte (as SymForce does).

On a mismatch: run ``make test-update`` (this test with ``--update``) and commit the result.
"""
import difflib
import importlib
import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

# committed folder -> module whose generate(outdir) writes exactly that folder's files, in the order
# they depend on each other (codegen reads derivations/generated/law_hashes.json), so that one
# `make test-update` regenerates each folder from fresh inputs
GENERATED = {
    "derivations/generated": "derivations.report",
    "codegen/generated": "codegen.generate",
    "verify/paper/generated": "verify.paper.reproduce",
    "docs/reference": "asmc.reference_docs",
    "tuning/scenarios/physics": "verify.physics.tuning_files",
}


def _tree(folder):
    return {p.relative_to(folder).as_posix(): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


# The reproduction re-runs every paper simulation (~50 s): `make verify` regenerates it, `make test`
# checks the committed report's structure (tests/test_reproduce.py).
SLOW_FOLDERS = {"verify/paper/generated"}


@pytest.mark.parametrize("folder", [pytest.param(f, marks=pytest.mark.slow) if f in SLOW_FOLDERS else f
                                    for f in GENERATED])
def test_generated_files_are_current(folder, tmp_path, update):
    module = importlib.import_module(GENERATED[folder])
    fresh_dir = tmp_path / "fresh"
    module.generate(fresh_dir)
    fresh, committed_dir = _tree(fresh_dir), ROOT / folder
    if update:
        shutil.rmtree(committed_dir, ignore_errors=True)
        shutil.copytree(fresh_dir, committed_dir)
        return
    committed = _tree(committed_dir) if committed_dir.exists() else {}
    problems = [f"missing from {folder}: {n}" for n in sorted(set(fresh) - set(committed))]
    problems += [f"stale file in {folder}: {n}" for n in sorted(set(committed) - set(fresh))]
    for name in sorted(set(fresh) & set(committed)):
        if fresh[name] != committed[name]:
            diff = difflib.unified_diff(committed[name].decode(errors="replace").splitlines(),
                                        fresh[name].decode(errors="replace").splitlines(),
                                        f"committed/{name}", f"fresh/{name}", lineterm="", n=1)
            problems.append("\n".join(list(diff)[:40]))
    assert not problems, "generated files are stale; run `make test-update`:\n" + "\n".join(problems)
