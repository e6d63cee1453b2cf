"""The README and the docs/ pages as a user reads them: the site builds with ``mkdocs build --strict``
(a broken link or a missing page fails), every command of their ``sh`` blocks runs as written, and
the derivation's results they quote are the ones the derivation wrote.

How each command is checked: the cheap ones (seconds) run as written (a ``python -m`` one and a quoted
``asmc`` one through its module's ``main`` in this process, as tests/conftest.py's ``run_main`` does; the
slow test starts every one as a program); the walk-through block runs in full (slow test); a command that
takes minutes (a tuning, the physics report, a campaign) is started as written with ``--help`` only,
which checks its module and its argument parser; ``make`` targets
are checked with ``make -n``; the cross-compiler lines compile the generated C (needs arm-none-eabi-gcc).
C blocks: tests/test_doc_c_blocks.py.
"""
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from tests.conftest import require_tool, run_main
from tests.test_user_workflow import VENV_BIN, _env, _run

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
WALKTHROUGH = ROOT / "docs" / "walkthrough.md"
CHECKS = ROOT / "derivations" / "generated" / "checks.json"


def doc_files():
    """The Markdown a user reads: the README and every page under docs/."""
    return [README, *sorted((ROOT / "docs").rglob("*.md"))]


def _sh_blocks(text):
    return re.findall(r"```sh\n(.*?)```", text, flags=re.S)


def _command_lines(block):
    """Shell lines of a block, comments and heredoc bodies dropped, continuations joined."""
    lines, out, heredoc = block.replace("\\\n", " ").splitlines(), [], None
    for line in lines:
        if heredoc is not None:
            heredoc = None if line.strip() == heredoc else heredoc
            continue
        m = re.search(r"<<'?(\w+)'?", line)
        if m:
            heredoc = m.group(1)
        code = line.split("  #")[0].split(" # ")[0].strip()
        if code and not code.startswith("#"):
            out.append(code)
    return out


def walkthrough_script():
    blocks = [b for b in _sh_blocks(WALKTHROUGH.read_text(encoding="utf-8")) if "my_robot.toml" in b]
    assert len(blocks) == 1, "the walk-through is one sh block that writes my_robot.toml"
    return blocks[0]


def walkthrough_pages():
    """docs/walkthrough*.md: pages whose script block (the one that writes its files with a heredoc)
    a slow test runs whole, from a scratch folder."""
    return sorted((ROOT / "docs").glob("walkthrough*.md"))


def _is_script(path, block):
    return path in walkthrough_pages() and re.search(r"<<'?EOF'?", block) is not None


def doc_commands():
    """(file, command) of every command line of every sh block outside the walk-throughs' scripts (run whole)."""
    out = []
    for path in doc_files():
        for block in _sh_blocks(path.read_text(encoding="utf-8")):
            if not _is_script(path, block):
                out += [(path.relative_to(ROOT).as_posix(), c) for c in _command_lines(block)]
    return out


def inline_commands(kind):
    """Commands quoted in the prose (a code span starting with ``kind``), placeholders such as FILE.toml kept."""
    spans = set()
    for path in doc_files():
        prose = re.sub(r"^```.*?^```", "", path.read_text(encoding="utf-8"), flags=re.S | re.M)
        spans |= {" ".join(m.split()) for m in re.findall(r"(?<!`)`([^`]+)`(?!`)", prose)}
    return sorted(s for s in spans if s.startswith(kind) and "..." not in s and "COMMAND" not in s)


KINDS = ("python ", "make", "asmc ", "arm-none-eabi-gcc ", "source ")
"""What a documented command may start with; each kind has its check below."""


def _commands(kind):
    return sorted({c for _, c in doc_commands() if c.startswith(kind)})


def _cli_prefix(command):
    words = shlex.split(command)
    return words[:3] if words[1] == "-m" else words[:2]


# ------------------------------------------------------------------------- the site
def test_site_builds_strict(tmp_path):
    if shutil.which("mkdocs", path=str(Path(sys.executable).parent)) is None and not os.environ.get("CI"):
        pytest.skip("mkdocs not installed (make installs the docs extra)")
    proc = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir",
                           str(tmp_path / "site")], cwd=ROOT, capture_output=True, text=True, timeout=300,
                          env={**os.environ, "NO_MKDOCS_2_WARNING": "1"})
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert (tmp_path / "site" / "index.html").is_file()


def test_readme_is_short_and_shows_how_to_enter_the_environment():
    text = README.read_text(encoding="utf-8")
    assert text.count("\n") <= 150, "the README is the front page; the rest goes to docs/"
    setup = _sh_blocks(text)[0]
    assert re.search(r"^make\b", setup, re.M) and "source .venv/bin/activate" in setup


# ------------------------------------------------------------------------- every command, as written
def test_every_walkthrough_script_is_run_by_a_test():
    """A walk-through's scripts skip the per-command checks because a test runs each whole: a test naming its
    page and the file the script writes first."""
    tests = {p: p.read_text(encoding="utf-8") for p in (ROOT / "tests").glob("test_*.py")}
    for page in walkthrough_pages():
        for script in (b for b in _sh_blocks(page.read_text(encoding="utf-8")) if _is_script(page, b)):
            written = re.search(r"cat > (\S+) <<", script).group(1)
            assert any(page.name in t and written in t for t in tests.values()), \
                f"{page.name}: no test runs its script that writes {written}"


def test_every_documented_command_is_of_a_kind_these_tests_check():
    unchecked = [f"{where}: {c}" for where, c in doc_commands() if not c.startswith(KINDS)]
    assert not unchecked, "\n".join(unchecked)


@pytest.mark.slow  # make verify; a cheaper test covers this hop in make test
def test_every_documented_python_command_answers_help():
    """Every python command, started as written with --help (its module and argument parser), all at once."""
    clis = sorted({" ".join(_cli_prefix(c)) for c in _commands("python ") + inline_commands("python ")})
    assert clis
    procs = {cli: subprocess.Popen([*shlex.split(cli), "--help"], cwd=ROOT, stdout=subprocess.PIPE,
                                   stderr=subprocess.PIPE, text=True, env=_env()) for cli in clis}
    problems = []
    for cli, proc in procs.items():
        out, err = proc.communicate(timeout=300)
        if proc.returncode != 0 or not out.startswith("usage: ") or err:
            problems.append(f"{cli} --help: exit {proc.returncode}: {err.strip()[:200]}")
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("target", sorted({c.split()[1] if " " in c else "setup"
                                           for c in _commands("make") + inline_commands("make ")}))
def test_every_documented_make_target_exists(target):
    proc = subprocess.run(["make", "-n", target], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr


@pytest.mark.parametrize("command", sorted(set(_commands("asmc ") + inline_commands("asmc "))))
def test_documented_asmc_commands_start(command, capsys):
    """An ``asmc`` line of a block runs as written (the console script); one quoted in the prose starts
    with --help (its module's parser, in this process)."""
    from asmc.cli import dispatch

    words = shlex.split(command)
    if command not in _commands("asmc "):
        code, out, err = run_main(dispatch, [words[1], "--help"], capsys)
        assert code == 0 and out.startswith("usage: "), err
        return
    if shutil.which("asmc", path=VENV_BIN) is None:
        pytest.skip("the asmc console script is not installed (make installs it)")
    proc = _run(words, timeout=120)
    assert proc.returncode == 0 and proc.stdout.startswith("usage: "), proc.stderr


@pytest.mark.parametrize("command", _commands("source "))
def test_entering_the_environment_as_written_gives_the_projects_python(command):
    if not (ROOT / ".venv" / "bin" / "activate").is_file():
        pytest.skip("no .venv in this checkout (make creates it)")
    proc = subprocess.run(["bash", "-c", f"{command} && command -v python"], cwd=ROOT, capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert Path(proc.stdout.strip()).resolve() == Path(sys.executable).resolve()


CHEAP = ("python -m verify.sim.simulate ", "python -m tuning.speed_plan ")
"""Commands that run in seconds: these run exactly as written, from the checkout (their outputs go to build/),
through their module's ``main`` in this process."""
LONGER = ("python -m tuning.physical_limit ",)
"""Commands of tens of seconds: run as written by the slow tests (`make verify`), by `make test` with --help."""


@pytest.mark.parametrize("command", [c if c.startswith(CHEAP) else pytest.param(c, marks=pytest.mark.slow)
                                     for c in _commands("python ") if c.startswith(CHEAP + LONGER)], ids=str)
def test_cheap_documented_commands_run_as_written(command, capsys, monkeypatch):
    import importlib

    words = shlex.split(command)
    assert words[:2] == ["python", "-m"], command
    monkeypatch.chdir(ROOT)
    code, _, err = run_main(importlib.import_module(words[2]).main, words[3:], capsys)
    assert code == 0, err
    assert "Traceback" not in err


@pytest.mark.needs_arm
@pytest.mark.parametrize("command", _commands("arm-none-eabi-gcc "), ids=lambda c: c.split()[1])
def test_documented_cross_compiles_build_the_generated_c(command, tmp_path):
    """As the pages say, in a copy of the generated folder."""
    require_tool("arm-none-eabi-gcc")
    shutil.copytree(ROOT / "codegen" / "generated", tmp_path / "c")
    proc = subprocess.run(shlex.split(command), cwd=tmp_path / "c", capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert list((tmp_path / "c").glob("*.o"))


def test_the_hand_written_gains_file_of_the_tuning_guide_goes_through_codegen(tmp_path, capsys):
    from codegen import generate

    text = (ROOT / "docs" / "tuning.md").read_text(encoding="utf-8")
    (block,) = re.findall(r"```json\n(.*?)```", text, flags=re.S)
    assert set(json.loads(block)) == {"law", "reaching", "gains"} and len(json.loads(block)["gains"]) == 7
    (tmp_path / "my_gains.json").write_text(block)
    assert generate.main(["--gains", str(tmp_path / "my_gains.json"), "--out", str(tmp_path / "c")]) in (0, None)
    header = (tmp_path / "c" / "antislip_smc_gains.h").read_text()
    assert "ASMC_LITERAL(728.0)" in header and "ASMC_TUNED_GAINS" in header


def _git_status():
    return subprocess.run(["git", "status", "--porcelain", "--untracked-files=all"], cwd=ROOT, capture_output=True,
                          text=True).stdout


@pytest.mark.slow
def test_walkthrough_on_another_robot_from_a_scratch_folder(tmp_path):
    """identify -> optimize --quick -> codegen --gains --out -> CMake build -> closed loop in C, as
    the walk-through block says, from a folder outside the checkout, which stays clean."""
    require_tool("cmake")
    require_tool("gcc")
    before = _git_status()
    proc = _run(["bash", "-euo", "pipefail", "-c", walkthrough_script()], cwd=tmp_path, timeout=1200)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    robot = tmp_path / "my_robot"
    gains = json.loads((robot / "my_gains.json").read_text())
    record = json.loads((robot / "my_gains_tuning_record.json").read_text())
    assert gains["tuned_for"]["rates_hz"] == [50.0]
    assert gains["tuned_for"]["vehicles"] == [{"track_width": 0.4, "wheel_radius": 0.1, "wheel_speed_limit": 1.0}]
    assert record["heldout_set"] == [] and record["targets"] == {}  # only what the user named
    header = (robot / "c" / "antislip_smc_gains.h").read_text()
    assert "ASMC_LITERAL(50.0)" in header and ".wheel_radius = ASMC_LITERAL(0.1)" in header
    assert list((robot / "c" / "build-lib").glob("libantislip_smc.a"))
    assert "closed loop: pass" in proc.stdout
    after = record["scenarios"][record["scenario_set"][0]]["after"]
    assert after["peak_wheel_speed"] <= 1.0 + 1e-9  # the robot's limit, not the project's 2.5 m/s
    assert _git_status() == before


# ------------------------------------------------------------------------- quoted results
ROW_KEYS = {"v row": "_v", "ω row": "_omega"}


def _equation_keys(cell):
    """checks.json keys of a status table's first cell: 'Eqs. 5, 8' -> eq5, eq8; 'Eq. 18, ω row' -> eq18_omega."""
    if cell.startswith("V̇ after"):
        return ["vdot_17"]
    row = next((suffix for words, suffix in ROW_KEYS.items() if words in cell), "")
    return [f"eq{n}{row}" for n in re.findall(r"\b(\d+)\b", cell.split("(")[0])]


@pytest.mark.parametrize("page", [README, ROOT / "docs" / "derivation.md"], ids=lambda p: p.name)
def test_the_status_tables_say_what_the_derivation_wrote(page):
    equations = json.loads(CHECKS.read_text())["equations"]
    rows = re.findall(r"^\| (.+?) \| \**(holds|fails|conditional)\** \|", page.read_text(encoding="utf-8"), re.M)
    assert len(rows) >= 5
    for cell, status in rows:
        keys = _equation_keys(cell)
        assert keys and all(equations[k]["status"] == status for k in keys), (cell, status, keys)


def test_the_shipped_law_is_the_one_the_derivation_proves():
    lyapunov = json.loads(CHECKS.read_text())["lyapunov"]
    assert "The C ships the `exact` law" in README.read_text(encoding="utf-8")
    exact = {k: v for k, v in lyapunov.items() if k.startswith("exact_")}
    assert exact and set(exact.values()) == {"proved"}
