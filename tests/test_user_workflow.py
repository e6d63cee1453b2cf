"""The user's path through the toolkit: enter the environment, tune for another robot, ship its gains
as C; bad input stops with one line first. The README's and docs' commands as written: tests/test_docs.py."""
import json
import os
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from codegen import generate
from common import environment
from common.files import current_umask, write_atomic

ROOT = Path(__file__).resolve().parents[1]
VENV_BIN = str(Path(sys.executable).parent)
ENTRY_POINTS = [["-m", "derivations"], ["-m", "verify.sim.simulate"], ["-m", "verify.paper"], ["-m", "verify.c.sil"],
                ["-m", "verify.c.closed_loop"], ["-m", "codegen"], ["tuning/optimize.py"], ["tuning/identify.py"]]


def _env(**extra):
    """The environment after the README's set-up: the project's Python first on PATH (what
    ``source .venv/bin/activate`` does) and this checkout first on the import path."""
    env = dict(os.environ, PATH=VENV_BIN + os.pathsep + os.environ.get("PATH", ""), PYTHONPATH=str(ROOT),
               ASMC=str(ROOT), MPLBACKEND="Agg")
    env.update(extra)
    return env


def _run(args, cwd=ROOT, timeout=600, umask=0o022, **env):
    return subprocess.run(args, cwd=cwd, env=_env(**env), capture_output=True, text=True, timeout=timeout,
                          preexec_fn=lambda: os.umask(umask))


def _one_line_error(proc, *words):
    assert proc.returncode == 2, (proc.returncode, proc.stdout, proc.stderr)
    assert proc.stderr.startswith("error: ") and proc.stderr.count("\n") == 1, proc.stderr
    assert "Traceback" not in proc.stderr
    for word in words:
        assert word in proc.stderr, proc.stderr


# ------------------------------------------------------------------------- the environment
@pytest.mark.parametrize("entry", ENTRY_POINTS, ids=" ".join)
def test_a_python_without_the_packages_gets_one_line_saying_what_to_run(entry):
    """``python -S`` hides site-packages: as a Python without numpy & co. would run the command."""
    proc = subprocess.run([sys.executable, "-S", *entry, "--help"], cwd=ROOT, capture_output=True, text=True,
                          env=dict(os.environ, PYTHONPATH=""), timeout=60)
    _one_line_error(proc, "numpy", "source ", ".venv/bin/activate")


def test_required_modules_are_the_pyproject_dependencies():
    deps = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["dependencies"]
    assert sorted(environment.REQUIRED_MODULES) == sorted(re.split(r"[=<>!~\[ ]", d)[0] for d in deps)
    assert environment.problem() is None  # the interpreter running the tests is the project's


# ------------------------------------------------------------------------- file modes
@pytest.mark.parametrize("umask, mode", [(0o022, 0o644), (0o027, 0o640), (0o002, 0o664)])
def test_written_files_follow_the_umask(tmp_path, umask, mode):
    old = os.umask(umask)
    try:
        assert current_umask() == umask
        write_atomic(tmp_path / "new.txt", "x\n")
        (tmp_path / "old.bin").write_bytes(b"")
        os.chmod(tmp_path / "old.bin", 0o600)
        write_atomic(tmp_path / "old.bin", b"y")  # replacing a 0600 file: the umask decides, as for a new one
    finally:
        os.umask(old)
    assert (tmp_path / "new.txt").stat().st_mode & 0o777 == mode
    assert (tmp_path / "old.bin").stat().st_mode & 0o777 == mode


# ------------------------------------------------------------------------- numbers checked first
BAD_OPTIONS = [
    (["tuning/optimize.py", "--seed", "-1"], ["--seed", ">= 0"]),
    (["tuning/optimize.py", "--tol", "0"], ["--tol", "> 0"]),
    (["tuning/optimize.py", "--tol", "-1"], ["--tol", "> 0"]),
    (["tuning/optimize.py", "--max-seconds", "0"], ["--max-seconds", "> 0"]),
    (["tuning/optimize.py", "--starts", "0"], ["--starts", ">= 1"]),
    (["tuning/optimize.py", "--seed", "1.5"], ["--seed", "integer"]),
    (["tuning/optimize.py", "--horizon", "nan"], ["--horizon"]),
    (["tuning/identify.py", "--seed", "-1"], ["--seed", ">= 0"]),
    (["tuning/identify.py", "--windows", "0"], ["--windows", ">= 1"]),
    (["tuning/identify.py", "--wheel-radius", "-0.1", "--example"], ["--wheel-radius", "> 0"]),
    (["tuning/identify.py"], ["no log given", "--example"]),
    (["tuning/identify.py", "x.csv", "--example"], ["not both"]),
    (["verify.c.closed_loop", "--duration", "0"], ["--duration", "> 0"]),
]


def _main_of(entry):
    from tuning import identify, optimize
    from verify.c import closed_loop

    return {"tuning/optimize.py": optimize.main, "tuning/identify.py": identify.main,
            "verify.c.closed_loop": closed_loop.main}[entry]


@pytest.mark.parametrize("args, words", BAD_OPTIONS, ids=[" ".join(a) for a, _ in BAD_OPTIONS])
def test_bad_numbers_and_missing_arguments_are_refused_before_any_work(args, words):
    from common.errors import UserError

    with pytest.raises(UserError) as err:
        _main_of(args[0])(args[1:])
    assert all(w in str(err.value) for w in words) and "\n" not in str(err.value), err.value


@pytest.mark.parametrize("script", ["tuning/optimize.py", pytest.param("tuning/identify.py", marks=pytest.mark.slow)])
def test_a_bad_option_on_the_command_line_is_one_line(script):
    _one_line_error(_run([sys.executable, script, "--seed", "-1"], timeout=120), "--seed", ">= 0")


def test_slip_angle_of_45_deg_or_more_is_refused(tmp_path):
    from common.errors import UserError
    from verify.sim.scenario import load_scenario

    scenario = (ROOT / "verify" / "sim" / "scenarios" / "paper_slip_exact.toml").read_text()
    for sigma, word in (('{ kind = "constant", value = 95.0, unit = "deg" }', "95 deg"),
                        ('{ kind = "sinusoid", mean = 30.0, amplitude = 20.0, period = 5.0, unit = "deg" }', "50 deg"),
                        ('{ kind = "constant", value = 1.0 }', "sigma = 1"),
                        ('{ kind = "random_walk", start = 0.0, std = 0.1, seed = 1 }', "needs min and max")):
        path = tmp_path / "steep.toml"
        path.write_text(re.sub(r"^sigma = .*$", f"sigma = {sigma}", scenario, count=1, flags=re.M))
        with pytest.raises(UserError, match="slip.sigma") as err:
            load_scenario(path)
        assert word in str(err.value)
    path.write_text(re.sub(r"^sigma = .*$", 'sigma = { kind = "constant", value = 44.9, unit = "deg" }', scenario,
                           count=1, flags=re.M))
    assert load_scenario(path).slip["sigma"].params["value"] == 44.9


def _short_scenario(tmp_path, seconds=3.0):
    text = (ROOT / "verify" / "sim" / "scenarios" / "paper_slip_exact.toml").read_text()
    path = tmp_path / "short.toml"
    path.write_text(re.sub(r"^duration = .*$", f"duration = {seconds}", text, count=1, flags=re.M))
    return path


def test_simulate_checks_its_outputs_before_the_run(tmp_path, capsys):
    from common.errors import UserError
    from verify.sim import simulate

    blocker = tmp_path / "a_file"
    blocker.write_text("")
    for option in ("--json", "--plot", "--log"):
        with pytest.raises(UserError, match="cannot write there"):
            simulate.main([str(_short_scenario(tmp_path)), option, str(blocker / "out")])
        assert "[simulate]" not in capsys.readouterr().err  # refused before any time step
    with pytest.raises(UserError, match="writes one run"):
        simulate.main([str(_short_scenario(tmp_path))] * 2 + ["--log", str(tmp_path / "x.csv")])


def test_simulate_prints_a_table_with_units_and_writes_plot_log_and_json(tmp_path, capsys):
    from verify.sim import simulate

    png, log, js = tmp_path / "run.png", tmp_path / "run.csv", tmp_path / "run.json"
    assert simulate.main([str(_short_scenario(tmp_path)), "--plot", str(png), "--log", str(log),
                          "--json", str(js)]) == 0
    header, units, row = capsys.readouterr().out.splitlines()[:3]
    assert "ss peak" in header and "mm" in units.split() and "m/s" in units.split() and "TV omega" in header
    metrics = json.loads(js.read_text())["paper_slip_exact"]
    from verify.sim.summary import SUMMARY

    column = 1 + [key for key, *_ in SUMMARY].index("ss_peak")
    assert float(row.split()[column]) == pytest.approx(metrics["ss_peak"] * 1000, rel=2e-3)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    from verify.sim.run_log import read_log

    data = read_log(log)
    assert len(data["t"]) == 3 * 1000 + 1 and data["theta"][0] == pytest.approx(0.7853981633974483)


# ------------------------------------------------------------------------- your gains, your folder
def _my_gains(tmp_path, rate=50.0, vehicle=(0.1, 0.4, 1.0)):
    """The committed gains relabelled as tuned for another robot (same law, so they validate)."""
    data = json.loads(generate.GAINS_JSON.read_text())
    v = dict(zip(("wheel_radius", "track_width", "wheel_speed_limit"), vehicle))
    data["tuned_for"] = {"rates_hz": [rate], "vehicles": [v],
                         "scenarios": [{"name": "my_robot", "file": "my_robot.toml", "rate_hz": rate, "vehicle": v}]}
    path = tmp_path / "my_gains.json"
    path.write_text(json.dumps(data))
    return path


def _tree_bytes(folder):
    return {p.name: p.read_bytes() for p in sorted(Path(folder).iterdir()) if p.is_file()}


@pytest.mark.slow  # make verify; a cheaper test covers this hop in make test
def test_codegen_writes_my_gains_into_my_folder_and_leaves_the_committed_copy(tmp_path):
    committed = _tree_bytes(generate.DEFAULT_OUT)
    gains = _my_gains(tmp_path)
    proc = _run([sys.executable, "-m", "codegen", "--gains", str(gains), "--out", str(tmp_path / "c")])
    assert proc.returncode == 0, proc.stderr
    proc = _run([sys.executable, "-m", "codegen", "--gains", str(gains)], umask=0o027)  # default: beside the gains
    assert proc.returncode == 0, proc.stderr
    assert {p.stat().st_mode & 0o777 for p in (tmp_path / "c").iterdir()} == {0o644}  # umask 022
    assert {p.stat().st_mode & 0o777 for p in (tmp_path / "my_gains_c").iterdir()} == {0o640}  # umask 027
    assert _tree_bytes(generate.DEFAULT_OUT) == committed
    mine = _tree_bytes(tmp_path / "c")
    assert mine == _tree_bytes(tmp_path / "my_gains_c")
    assert set(mine) == set(committed)
    header = mine["antislip_smc_gains.h"].decode()
    assert "#define ASMC_TUNED_RATE_HZ ASMC_LITERAL(50.0)" in header
    assert ".wheel_radius = ASMC_LITERAL(0.1), .track_width = ASMC_LITERAL(0.4), " \
           ".wheel_speed_limit = ASMC_LITERAL(1.0)" in header
    assert '#define ASMC_TUNED_SCENARIOS "my_robot"' in header and "my_gains.json" in header


def test_codegen_refuses_a_missing_gains_file_and_an_output_that_is_a_file(tmp_path):
    _one_line_error(_run([sys.executable, "-m", "codegen", "--gains", str(tmp_path / "none.json"),
                          "--out", str(tmp_path / "c")]), "no such gains file")
    (tmp_path / "f").write_text("")
    _one_line_error(_run([sys.executable, "-m", "codegen", "--gains", str(_my_gains(tmp_path)),
                          "--out", str(tmp_path / "f")]), "not a folder")
    assert not (tmp_path / "c").exists()


def test_committed_gains_record_what_they_were_tuned_for():
    """Checked by what the record must say, not by which scenario names it holds: every tuning
    file it lists exists and has the rate and vehicle recorded, and the header repeats them."""
    from derivations.gains import load_gains
    from tuning.gains_file import load_record
    from verify.sim.scenario import load_scenario

    gains_file = load_gains(generate.GAINS_JSON)
    record = gains_file.tuned_for.model_dump()
    tuning = load_record(gains_file.record_path(generate.GAINS_JSON))
    assert [s["name"] for s in record["scenarios"]] == tuning["scenario_set"]
    for entry in record["scenarios"]:
        s = load_scenario(ROOT / entry["file"])
        assert s.name == entry["name"] and s.controller.rate_hz == entry["rate_hz"] in record["rates_hz"]
        assert entry["vehicle"] == {"wheel_radius": s.vehicle.wheel_radius, "track_width": s.vehicle.track_width,
                                    "wheel_speed_limit": s.vehicle.wheel_speed_limit} and entry["vehicle"] in \
            record["vehicles"]
    header = (generate.DEFAULT_OUT / "antislip_smc_gains.h").read_text()
    if len(record["rates_hz"]) == 1:
        assert f"#define ASMC_TUNED_RATE_HZ ASMC_LITERAL({record['rates_hz'][0]!r})" in header


def test_no_project_internal_wording_in_code_or_docs():
    """Texts a user reads say what is meant, not which tracker entry asked for it."""
    pattern = r"\b[Tt]he issue\b|\b[Ii]ssue [0-9]+|\bissue's\b"
    proc = subprocess.run(["git", "grep", "-n", "-E", pattern, "--", ".", ":!tests/test_user_workflow.py"],
                          cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 1 and not proc.stdout, proc.stdout  # git grep: 1 = nothing found
