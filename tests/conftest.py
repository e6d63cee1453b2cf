"""Shared pytest options: ``--update`` rewrites committed generated files instead of diffing them."""
import os
import shutil

import pytest


def pytest_addoption(parser):
    parser.addoption("--update", action="store_true", default=False,
                     help="regenerate committed generated files in place (and remove stale ones)")


def pytest_configure(config):
    """One folder of compiled C objects for the run (`codegen.cbuild.OBJECT_CACHE_ENV`), made by the main
    process before it starts the xdist workers, which inherit it: each object is compiled once per run."""
    if hasattr(config, "workerinput") or os.environ.get("ASMC_OBJECT_CACHE"):
        return
    import tempfile

    config._asmc_objects = tempfile.TemporaryDirectory(prefix="asmc-objects-")
    os.environ["ASMC_OBJECT_CACHE"] = config._asmc_objects.name


def pytest_unconfigure(config):
    folder = getattr(config, "_asmc_objects", None)
    if folder is not None:
        os.environ.pop("ASMC_OBJECT_CACHE", None)
        folder.cleanup()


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


SHARED_WORKER = {
    "derivation": ("tests/test_generated_current.py::test_generated_files_are_current[derivations/generated]",
                   "tests/test_equation_checks.py::", "tests/test_lyapunov.py::", "tests/test_slope_model.py::",
                   "tests/test_slope_estimator.py::test_derivation_proves",
                   "tests/test_slip_estimator.py::test_derivation_proves"),
}
"""Tests (node id prefixes) of several files run on one xdist worker under ``--dist loadfile`` (`make test`):
the report's regeneration and the tests of the SymPy checks it writes (`functools.cache` in `derivations`),
so each is derived once per run. (pytest-xdist's ``xdist_group`` marker does not reach its scheduler under
pytest 9.)"""


@pytest.hookimpl(tryfirst=True)
def pytest_xdist_make_scheduler(config, log):
    """``--dist loadfile`` (a file's tests on one worker: its module fixtures are computed once) with the
    groups of `SHARED_WORKER` as one more unit each."""
    if config.getvalue("dist") != "loadfile":
        return None
    from xdist.scheduler import LoadFileScheduling

    class SharedWorkerScheduling(LoadFileScheduling):
        def _split_scope(self, nodeid):
            group = next((name for name, prefixes in SHARED_WORKER.items() if nodeid.startswith(prefixes)), None)
            return group or super()._split_scope(nodeid)

    return SharedWorkerScheduling(config, log)
