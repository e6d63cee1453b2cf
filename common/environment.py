"""Is this Python the project's environment? One line saying what to run when it is not.

Every command-line entry point imports a package of this project first (``python -m codegen``,
``python -m verify.sim.simulate``, ``python tuning/optimize.py``, ...); each package's
``__init__`` calls `require_environment`, so a Python without the pinned dependencies stops
with one line naming the command that fixes it, instead of a ``ModuleNotFoundError``
traceback from deep inside NumPy's first import.

This file is plain standard-library Python that even an old interpreter can parse, so the
message also reaches someone whose ``python`` is not 3.11.
"""
import importlib.util
import os
import sys

MIN_PYTHON = (3, 11)
REQUIRED_MODULES = ("numpy", "sympy", "casadi", "scipy", "cvxpy", "matplotlib", "pydantic", "jinja2")
"""Import names of the ``dependencies`` of pyproject.toml (a test keeps the two in step)."""

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def missing_modules():
    """Names in `REQUIRED_MODULES` this interpreter cannot import (found without importing them).

    Examples
    --------
    >>> missing_modules()  # in the project's .venv
    []
    """
    return [name for name in REQUIRED_MODULES if importlib.util.find_spec(name) is None]


def setup_hint(root=ROOT):
    """The shell command that enters the project's environment from anywhere.

    Examples
    --------
    >>> setup_hint("/src/antislip-smc")
    'cd /src/antislip-smc && make && source .venv/bin/activate'
    >>> setup_hint(".")  # doctest: +SKIP
    'source ./.venv/bin/activate'
    """
    venv_python = os.path.join(root, ".venv", "bin", "python")
    if os.path.exists(venv_python):
        return "source " + os.path.join(root, ".venv", "bin", "activate")
    return "cd " + root + " && make && source .venv/bin/activate"


def problem():
    """None when this interpreter can run the project, else the one-line reason and fix."""
    if sys.version_info[:2] < MIN_PYTHON:
        return (f"{sys.executable} is Python {sys.version_info[0]}.{sys.version_info[1]}; the project needs "
                f"{MIN_PYTHON[0]}.{MIN_PYTHON[1]}+ and its packages: run `{setup_hint()}`, then the same "
                "command again")
    missing = missing_modules()
    if missing:
        return ("{} lacks the project's packages ({}): run `{}`, then the same command again".format(
            sys.executable, ", ".join(missing), setup_hint()))
    return None


def require_environment():
    """Exit with status 2 and one ``error: ...`` line on stderr when `problem` finds one."""
    reason = problem()
    if reason is not None:
        sys.stderr.write("error: " + reason + "\n")
        sys.exit(2)
