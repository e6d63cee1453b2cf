"""Every command-line entry point answers --help with a complete description, and the tuning scripts
run their own checkout."""
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

CLIS = [
    ["-m", "derivations"], ["-m", "codegen"], ["-m", "verify.sim.simulate"], ["-m", "verify.paper"],
    ["-m", "verify.c.sil"], ["-m", "verify.c.pil"], ["-m", "verify.c.closed_loop"], ["-m", "verify.bench"],
    ["-m", "verify.bench.c_speed"], ["-m", "verify.bench.gains_load"], ["-m", "verify.bench.m4"],
    ["-m", "verify.bench.simulation"],
    ["-m", "verify.bench.tuning"], ["tuning/optimize.py"], ["tuning/identify.py"], ["-m", "tuning.optimize"],
    ["-m", "tuning.identify"], ["-m", "tuning.reachability"], ["-m", "tuning.physical_limit"],
    ["-m", "verify.physics"], ["-m", "verify.campaign"], ["-m", "verify.paper.reproduce"],
    ["-m", "verify.paper.online_estimation"], ["-m", "verify.c.estimator_sil"], ["-m", "verify.c.estimator_pil"],
    ["-m", "verify.bench.campaign"], ["-m", "verify.bench.requirement_tuning"],
]
SENTENCE_END = re.compile(r"[.?!][`'\")\]]*$")
"""A description ends a sentence: a full stop (or ? !), maybe inside a closing quote or bracket."""


def help_description(text):
    r"""The description paragraph of an argparse ``--help`` text (the one after the usage block), one line.

    Examples
    --------
    >>> help_description("usage: x [-h]\n         [--n N]\n\nDoes a thing\nwell.\n\noptions:\n  -h")
    'Does a thing well.'
    >>> help_description("usage: x [-h]\n\noptions:\n  -h") is None
    True
    """
    paragraphs = text.split("\n\n")
    if len(paragraphs) < 2 or paragraphs[1].splitlines()[0].endswith(":"):  # "options:" next: no description
        return None
    return " ".join(paragraphs[1].split())


def test_help_works_everywhere():
    """All at once (each is an interpreter start that imports CasADi): the same check, a fraction of the time."""
    procs = {" ".join(cli): subprocess.Popen([sys.executable, *cli, "--help"], stdout=subprocess.PIPE,
                                             stderr=subprocess.PIPE, text=True, cwd=ROOT) for cli in CLIS}
    problems = []
    for name, proc in procs.items():
        out, err = proc.communicate(timeout=300)
        if proc.returncode != 0 or not out.startswith("usage: ") or err:
            problems.append(f"{name} --help: exit {proc.returncode}: {err.strip()[:200]}")
            continue
        text = help_description(out)
        if text is None or not SENTENCE_END.search(text):
            problems.append(f"{name} --help: the description is not a complete sentence: {text!r}")
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("script", ["tuning/optimize.py", "tuning/identify.py"])
def test_scripts_import_the_checkout_they_sit_in(tmp_path, script):
    """A second tree sharing this environment runs its own code, not the editable install's."""
    for pkg in ("common", "derivations", "verify", "tuning", "codegen"):
        shutil.copytree(ROOT / pkg, tmp_path / pkg, ignore=shutil.ignore_patterns("generated", "figures", "*.pyc"))
    marker = "imported from the copied tree"
    with open(tmp_path / "common" / "cli.py", "a", encoding="utf-8") as f:
        f.write(f"\nsys.stderr.write({marker!r} + '\\n')\n")
    proc = subprocess.run([sys.executable, str(tmp_path / script), "--help"], capture_output=True, text=True,
                          cwd=tmp_path.parent, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert marker in proc.stderr
