"""One-line errors for every command-line entry point: `UserError` and the `main` wrapper; the
``--help`` description taken from a module's docstring.
"""
import sys

from .errors import UserError


def run(main, argv=None):
    """Call ``main(argv)`` and turn a `UserError` into ``error: ...`` on stderr and exit 2."""
    try:
        code = main(argv)
    except UserError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return 130
    return 0 if code is None else code


def parse_args(parser, argv=None):
    """``parser.parse_args(argv)`` with argparse's usage errors turned into one `UserError` line.

    ``--help`` still prints the help and exits 0.

    Examples
    --------
    >>> import argparse
    >>> p = argparse.ArgumentParser(prog="demo")
    >>> _ = p.add_argument("--n", type=int)
    >>> parse_args(p, ["--n", "x"])
    Traceback (most recent call last):
    ...
    common.errors.UserError: argument --n: invalid int value: 'x' (see demo --help)
    """
    def fail(message):
        raise UserError(f"{message} (see {parser.prog} --help)")

    parser.error = fail
    return parser.parse_args(argv)


def description(doc):
    r"""The first paragraph of a docstring as one line: an entry point's ``--help`` description, a whole
    sentence however many lines it spans.

    Examples
    --------
    >>> description("Estimate the slip of a log\n  and write a scenario.\n\nDetails.")
    'Estimate the slip of a log and write a scenario.'
    """
    return " ".join(doc.strip().split("\n\n")[0].split())
