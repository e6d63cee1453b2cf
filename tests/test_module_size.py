"""A module has one job and at most 400 lines: every Python file the repository holds, outside generated
code, stays under that bound (split a longer one by job, into modules named after what they do)."""
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MAX_LINES = 400
GENERATED_PARTS = ("generated",)
"""A path with one of these folder names holds generated code (written by a generator, checked by
tests/test_generated_current.py), which the bound does not cover."""


def python_files():
    """Every tracked and untracked-but-not-ignored ``*.py`` file, relative to the checkout."""
    out = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard", "*.py"], cwd=ROOT,
                         capture_output=True, text=True, check=True).stdout
    return [Path(p) for p in out.splitlines() if (ROOT / p).is_file()]


def test_no_hand_written_module_exceeds_400_lines():
    files = [p for p in python_files() if not set(p.parts[:-1]) & set(GENERATED_PARTS)]
    assert len(files) > 50  # the listing found the tree
    long = sorted((n, str(p)) for p in files if (n := len((ROOT / p).read_text(encoding="utf-8").splitlines()))
                  > MAX_LINES)
    assert not long, "over 400 lines (split by job): " + ", ".join(f"{p} ({n})" for n, p in long)
