"""The one JSON reader and the one TOML reader: every file problem is one `UserError` line.

Examples
--------
>>> from derivations.files import read_toml
>>> read_toml("no/such/file.toml")
Traceback (most recent call last):
...
derivations.cli.UserError: no/such/file.toml: cannot read: No such file or directory
"""
import json
import tomllib
from pathlib import Path

from .cli import UserError


def read_text(path):
    """The UTF-8 text of ``path``; `UserError` ``<path>: cannot read: ...`` or ``<path>: encoding: ...``."""
    path = Path(path)
    try:
        return path.read_bytes().decode("utf-8")
    except OSError as err:
        raise UserError(f"{path}: cannot read: {err.strerror or err}") from None
    except UnicodeDecodeError:
        raise UserError(f"{path}: encoding: not UTF-8 text") from None


def read_json(path):
    """Parse a JSON file; `UserError` naming the file when it cannot be read or parsed."""
    text = read_text(path)
    try:
        return json.loads(text)
    except json.JSONDecodeError as err:
        raise UserError(f"{path}: not valid JSON: {err}") from None


def read_toml(path):
    """Parse a TOML file into a dict; `UserError` naming the file when it cannot be read or parsed."""
    text = read_text(path)
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise UserError(f"{path}: syntax: malformed TOML: {err}") from None
