"""The one command of the toolkit: ``asmc COMMAND [ARGS...]`` runs that command's module.

``asmc --help`` lists the commands; ``asmc COMMAND --help`` is the module's own help (its usage
line names the module's ``python -m`` form, which stays, as do ``make derive`` and ``python
tuning/optimize.py``). Every command is one row of `COMMANDS`, the one place to add one: the
module's ``main(argv)`` gets the arguments after the command, and a `common.errors.UserError` from
it is one line ``error: ...`` and exit 2 (`common.cli.run`).

Examples
--------
>>> dispatch(["simulat", "run.toml"])  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
common.errors.UserError: unknown command 'simulat' (did you mean simulate?); the commands: derive, simulate, ...
>>> sorted(COMMANDS)[:3]
['campaign', 'closed-loop', 'codegen']
"""
import argparse
import difflib
import importlib
import sys

from common.cli import parse_args, run
from common.errors import UserError

COMMANDS = {  # command: (module with main(argv), what it does: one line of `asmc --help`)
    "derive": ("derivations.__main__", "re-derive the paper's equations and laws, prove the Lyapunov derivatives "
                                       "(derivations/generated/)"),
    "simulate": ("verify.sim.simulate", "run scenario files on the kinematic plant: a metric table; --plot, --log, "
                                        "--json, --gains"),
    "identify": ("tuning.identify", "estimate the slip from a robot's log and write a scenario of that run"),
    "tune": ("tuning.optimize", "tune the seven gains over scenario files and requirements; write a gains file"),
    "codegen": ("codegen.generate", "generate the C code for a gains file (codegen/generated/ or --out DIR)"),
    "sil": ("verify.c.sil", "software in the loop: the generated C against the Python reference"),
    "closed-loop": ("verify.c.closed_loop", "the generated C in closed loop against the Python simulation"),
    "physics": ("verify.physics.__main__", "the MuJoCo plant: model checks, scenario runs (run), the physics report"),
    "campaign": ("verify.campaign.__main__", "a robustness campaign: a spec's grid or draws of runs, on Dask"),
    "reproduce": ("verify.paper.reproduce", "the paper's closed-loop figures re-drawn (verify/paper/generated/)"),
    "plan": ("tuning.speed_plan", "plan the minimum-time speed along a scenario's path under the robot's limits"),
}


def parser():
    """``asmc --help``: the commands, one line each."""
    width = max(len(name) for name in COMMANDS)
    listing = "\n".join(f"  {name:<{width}}  {text}" for name, (_, text) in COMMANDS.items())
    p = argparse.ArgumentParser(
        prog="asmc", formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Run one command of the antislip-smc toolkit, from the derivation to the C code and its checks.",
        epilog=f"commands:\n{listing}\n\nasmc COMMAND --help shows a command's options.")
    p.add_argument("command", choices=tuple(COMMANDS), metavar="COMMAND", help="one of the commands below")
    p.add_argument("args", nargs=argparse.REMAINDER, metavar="ARGS", help="the command's arguments")
    return p


def dispatch(argv):
    """Run ``argv[0]``'s module ``main`` with the rest of ``argv``; its exit code."""
    if argv and argv[0].startswith("-"):
        parse_args(parser(), argv)  # --help prints the list and exits 0; anything else is one line
    if not argv or argv[0].startswith("-"):
        raise UserError("no command given: asmc COMMAND [ARGS...] (see asmc --help)")
    name, rest = argv[0], list(argv[1:])
    if name not in COMMANDS:
        close = difflib.get_close_matches(name, COMMANDS, n=1)
        hint = f" (did you mean {close[0]}?)" if close else ""
        raise UserError(f"unknown command {name!r}{hint}; the commands: {', '.join(COMMANDS)} (see asmc --help)")
    module = importlib.import_module(COMMANDS[name][0])
    return module.main(rest)


def main(argv=None):
    """The ``asmc`` console script (``[project.scripts]``): `dispatch` under `common.cli.run`."""
    return run(dispatch, sys.argv[1:] if argv is None else argv)
