"""Every command-line entry point answers --help with a complete description, and the tuning scripts
run their own checkout."""
import contextlib
import io
import re
import runpy
import shutil
import subprocess
import sys
import warnings
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

CLIS = [
    ["-m", "derivations"], ["-m", "codegen"], ["-m", "verify.sim.simulate"], ["-m", "verify.paper"],
    ["-m", "verify.c.sil"], ["-m", "verify.c.pil"], ["-m", "verify.c.closed_loop"], ["-m", "verify.bench"],
    ["-m", "verify.bench.c_speed"], ["-m", "verify.bench.gains_load"], ["-m", "verify.bench.m4"],
    ["-m", "verify.bench.simulation"], ["-m", "verify.bench.physics"],
    ["-m", "verify.bench.tuning"], ["tuning/optimize.py"], ["tuning/identify.py"], ["-m", "tuning.optimize"],
    ["-m", "tuning.identify"], ["-m", "tuning.reachability"], ["-m", "tuning.physical_limit"],
    ["-m", "verify.physics"], ["-m", "verify.campaign"], ["-m", "verify.paper.reproduce"],
    ["-m", "verify.paper.online_estimation"], ["-m", "verify.c.estimator_sil"], ["-m", "verify.c.estimator_pil"],
    ["-m", "verify.c.slope_estimator_sil"], ["-m", "verify.c.slope_estimator_pil"], ["-m", "verify.c.pose_filter_pil"],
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


def _help(cli):
    """(exit code, stdout, stderr) of ``python CLI --help``, run in this process as ``python`` would run it
    (`runpy`, as ``__main__``): the same argparse text, without an interpreter start per entry point."""
    out, err, argv = io.StringIO(), io.StringIO(), sys.argv
    sys.argv = [cli[-1], "--help"]
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err), warnings.catch_warnings():
            # runpy's note that a module it runs as __main__ was imported before (by an earlier entry point)
            warnings.filterwarnings("ignore", message=".*found in sys.modules", category=RuntimeWarning)
            if cli[0] == "-m":
                runpy.run_module(cli[1], run_name="__main__", alter_sys=True)
            else:
                runpy.run_path(str(ROOT / cli[0]), run_name="__main__")
        code = None  # --help returned instead of exiting
    except SystemExit as exit_:
        code = exit_.code or 0
    finally:
        sys.argv = argv
    return code, out.getvalue(), err.getvalue()


def test_help_works_everywhere():
    """Every entry point's --help exits 0 with a usage line and a description that is a whole sentence
    (a fresh interpreter per entry point is `test_scripts_import_the_checkout_they_sit_in`'s and the
    README commands' check in test_user_workflow.py)."""
    problems = []
    for cli in CLIS:
        name = " ".join(cli)
        code, out, err = _help(cli)
        if code != 0 or not out.startswith("usage: ") or err:
            problems.append(f"{name} --help: exit {code}: {err.strip()[:200]}")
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


# ------------------------------------------------------------------------- asmc, the one command
def test_asmc_console_script_lists_every_command_with_one_line():
    """The installed ``asmc`` (``[project.scripts]``; `make` installs it) answers --help with every command."""
    from asmc.cli import COMMANDS

    script = Path(sys.executable).parent / "asmc"
    assert script.is_file(), f"{script}: not installed; run `make` (pyproject.toml changed)"
    proc = subprocess.run([str(script), "--help"], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert proc.returncode == 0 and proc.stdout.startswith("usage: asmc"), proc.stderr
    assert SENTENCE_END.search(help_description(proc.stdout))
    listed = re.findall(r"^  (\S+)  +\S.*$", proc.stdout.split("commands:\n")[1], flags=re.M)
    assert listed == list(COMMANDS)


PHYSICS_SUBCOMMANDS = ["physics checks", "physics run", "physics report"]


def _asmc_commands():
    from asmc.cli import COMMANDS

    return sorted(COMMANDS) + PHYSICS_SUBCOMMANDS


@pytest.mark.parametrize("command", _asmc_commands())
def test_every_asmc_command_answers_help_with_a_whole_description(command, capsys):
    """``asmc COMMAND --help`` is the module's own help: usage, then a description that is a whole sentence."""
    from asmc import cli

    with pytest.raises(SystemExit) as done:
        cli.main([*command.split(), "--help"])
    out = capsys.readouterr().out
    assert done.value.code == 0 and out.startswith("usage: "), out[:200]
    text = help_description(out)
    assert text is not None and SENTENCE_END.search(text), f"asmc {command} --help: {text!r}"


def test_asmc_refuses_an_unknown_or_missing_command_in_one_line(capsys):
    from asmc import cli

    assert cli.main(["tuen"]) == 2
    assert capsys.readouterr().err == ("error: unknown command 'tuen' (did you mean tune?); the commands: "
                                       + ", ".join(cli.COMMANDS) + " (see asmc --help)\n")
    assert cli.main([]) == 2
    assert capsys.readouterr().err.startswith("error: no command given")


def test_make_help_lists_every_make_target():
    """Every target the Makefile defines (a rule line ``name:``) has its line in ``make help``."""
    text = (ROOT / "Makefile").read_text()
    targets = set(re.findall(r"^([a-z][\w-]*):", text, flags=re.M))
    phony = set(" ".join(re.findall(r"^\.PHONY:((?:.*\\\n)*.*)$", text, flags=re.M)).replace("\\", " ").split())
    proc = subprocess.run(["make", "--no-print-directory", "help"], cwd=ROOT, capture_output=True, text=True,
                          timeout=60)
    listed = set(re.findall(r"^make (?:/ make )?([a-z][\w-]*)", proc.stdout, flags=re.M))
    assert proc.returncode == 0 and targets, proc.stderr
    assert targets == listed, f"targets not in make help: {sorted(targets - listed)}; listed, no target: " \
                              f"{sorted(listed - targets)}"
    assert phony == targets, f"phony without a rule: {sorted(phony - targets)}; not phony: {sorted(targets - phony)}"
