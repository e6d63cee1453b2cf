"""Reading and writing the toolkit's files: the one JSON, TOML and CSV reader (every problem one
`UserError` line) and the one atomic writer (readers see the old content or the new, never half).

Written files get the mode a plain ``open(path, "w")`` would give them (``0o666`` less the umask):
`tempfile.mkstemp` alone would leave them 0600, and that mode travels with a ``cp`` into firmware.

Examples
--------
>>> from common.files import read_toml
>>> read_toml("no/such/file.toml")
Traceback (most recent call last):
...
common.errors.UserError: no/such/file.toml: cannot read: No such file or directory
"""
import csv
import json
import math
import os
import tempfile
import threading
import tomllib
from pathlib import Path

from .errors import UserError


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


def read_csv_columns(path, columns, what="table"):
    """Named columns of a CSV file (header row first) as lists of finite floats.

    ``columns`` maps each name to the header spellings accepted for it (the first one found is
    read; other columns are ignored). Blank lines and lines starting with ``#`` are skipped.
    Every problem is one `UserError` naming the file, line or column.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "t.csv"
    >>> _ = p.write_text("t,v\\n0,1\\n1,nan\\n")
    >>> read_csv_columns(p, {"t": ("t",), "v": ("v",)})  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    common.errors.UserError: .../t.csv: line 3, column v: nan is not a finite number
    """
    text = read_text(path).removeprefix("\ufeff")
    rows = list(csv.reader(line for line in text.splitlines() if line.strip() and not line.startswith("#")))
    if not rows:
        raise UserError(f"{path}: empty {what}")
    header = [h.strip() for h in rows[0]]
    index = {}
    for name, aliases in columns.items():
        found = [i for i, h in enumerate(header) if h in aliases]
        if not found:
            raise UserError(f"{path}: column {name!r} missing (header: {', '.join(header)})")
        index[name] = found[0]
    data = {name: [] for name in columns}
    for r, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise UserError(f"{path}: line {r}: {len(row)} fields, header has {len(header)}")
        for name, i in index.items():
            try:
                value = float(row[i])
            except ValueError:
                raise UserError(f"{path}: line {r}, column {name}: not a number: {row[i]!r}") from None
            if not math.isfinite(value):
                raise UserError(f"{path}: line {r}, column {name}: {row[i].strip()} is not a finite number")
            data[name].append(value)
    return data


def write_csv(path, names, columns):
    """Write equal-length ``columns`` under the header ``names`` atomically (repr floats: lossless).

    `UserError` ``<path>: cannot write: ...`` if the file cannot be written.
    """
    lines = [",".join(names)] + [",".join(repr(float(v)) for v in row) for row in zip(*columns)]
    try:
        write_atomic(path, "\n".join(lines) + "\n")
    except OSError as err:
        raise UserError(f"{path}: cannot write: {err.strerror or err}") from None


_UMASK_LOCK = threading.Lock()


def current_umask():
    """The process umask, read without changing it where the OS allows.

    Examples
    --------
    >>> 0 <= current_umask() <= 0o777
    True
    """
    try:  # Linux: no window in which another thread sees a different umask
        with open("/proc/self/status", encoding="ascii") as f:
            for line in f:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    with _UMASK_LOCK:
        mask = os.umask(0o022)
        os.umask(mask)
    return mask


def write_atomic(path, data):
    """Write ``data`` (str or bytes) to ``path`` through a temporary file and ``os.replace``.

    The new file's mode is ``0o666 & ~umask`` (see `current_umask`), as for any other file the
    user creates.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "out.txt"
    >>> write_atomic(p, "hello\\n")
    >>> p.read_text()
    'hello\\n'
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    mode = "wb" if isinstance(data, bytes) else "w"
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        os.fchmod(fd, 0o666 & ~current_umask())
        with os.fdopen(fd, mode, **({} if mode == "wb" else {"encoding": "utf-8", "newline": "\n"})) as f:
            f.write(data)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def finite_json(data):
    """``data`` with every non-finite float (a "never" settling time, a diverged error) as None."""
    if isinstance(data, float):
        return data if math.isfinite(data) else None
    if isinstance(data, dict):
        return {k: finite_json(v) for k, v in data.items()}
    if isinstance(data, (list, tuple)):
        return [finite_json(v) for v in data]
    return data


def json_text(data):
    """The one JSON writer of every ``--json`` output: valid JSON, non-finite numbers as ``null``.

    Python's `json` writes ``Infinity`` and ``NaN``, which no other JSON reader accepts.

    Examples
    --------
    >>> print(json_text({"settle_2mm": float("inf"), "ss_peak": 0.002}), end="")
    {
      "settle_2mm": null,
      "ss_peak": 0.002
    }
    """
    return json.dumps(finite_json(data), indent=2, sort_keys=True, allow_nan=False) + "\n"


def check_writable(path):
    """`common.errors.UserError` now, before minutes of work, if ``path`` could not be written later.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> a_file = pathlib.Path(tempfile.mkdtemp()) / "gains.json"
    >>> _ = a_file.write_text("{}")
    >>> check_writable(a_file / "figures" / "plot.png")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    common.errors.UserError: .../plot.png: cannot write there (.../gains.json is not a writable folder)
    """
    path = Path(path)
    if path.is_dir():
        raise UserError(f"{path}: is a directory, expected a file to write")
    parent = path.parent
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    if not parent.is_dir() or not os.access(parent, os.W_OK | os.X_OK):
        raise UserError(f"{path}: cannot write there ({parent} is not a writable folder)")
