"""Shared pytest options: ``--update`` rewrites committed generated files instead of diffing them."""
import os
import shutil

import pytest


def pytest_addoption(parser):
    parser.addoption("--update", action="store_true", default=False,
                     help="regenerate committed generated files in place (and remove stale ones)")


@pytest.fixture
def update(request):
    return request.config.getoption("--update")


def require_tool(name):
    """Skip when a system tool is missing, except under CI, where a missing tool is a failure."""
    if shutil.which(name):
        return
    if os.environ.get("CI"):
        pytest.fail(f"{name} is not installed: run tools/install-system-deps.sh")
    pytest.skip(f"{name} not installed (tools/install-system-deps.sh installs it)")


def run_main(main, argv, capsys):
    """(exit code, stdout, stderr) of an entry point's ``main`` run as ``python -m`` runs it (`common.cli.run`),
    in this process: the same one-line-error check as a subprocess, without an interpreter start (which
    imports SymPy, CasADi and SciPy again: 2-4 s of CPU each)."""
    from common.cli import run

    capsys.readouterr()  # what came before is not this command's output
    try:
        code = run(main, argv)
    except SystemExit as exit_:  # argparse's own exits (--help)
        code = exit_.code or 0
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture(scope="session")
def binding_library(tmp_path_factory):
    """``precision -> codegen.binding.Library`` of the generated C, compiled once per session (per xdist
    worker) and precision (`codegen.binding.load` keeps it), shared by the SIL, recovery and estimator tests."""
    require_tool("gcc")
    from codegen import binding

    folder = tmp_path_factory.mktemp("binding")
    return lambda precision="double": binding.load(folder, precision)
