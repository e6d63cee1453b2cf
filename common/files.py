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


CSV_DELIMITERS = (",", "\t", ";")
"""Field separators `read_csv_columns` recognises (from the header line: the one it holds most of)."""


class CsvColumns(dict):
    """The columns `read_csv_columns` read (name -> list of floats), with where each row came from.

    ``lines`` holds the file line number of every row read (1 = the first line of the file);
    ``delimiter`` the separator found in the header line.
    """

    def __init__(self, data, lines, delimiter):
        super().__init__(data)
        self.lines = lines
        self.delimiter = delimiter


def _delimiter(header_line):
    counts = [header_line.count(d) for d in CSV_DELIMITERS]
    return CSV_DELIMITERS[counts.index(max(counts))] if max(counts) else ","


def read_csv_columns(path, columns, what="table", finite=True):
    r"""Named columns of a CSV file (header row first) as lists of floats.

    ``columns`` maps each name to the header spellings accepted for it (the first one found is
    read; other columns are ignored). The separator is the one of `CSV_DELIMITERS` (comma, tab,
    semicolon) the header line holds most of. Blank lines and lines starting with ``#`` are
    skipped; line numbers in messages are the file's own. ``finite=False`` keeps NaN and +-inf
    values (for a reader that drops or refuses them itself); by default they are refused. Every
    problem is one `UserError` naming the file, line or column.

    Returns
    -------
    CsvColumns
        A dict of lists, with the file line number of each row (``.lines``) and the separator.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "t.csv"
    >>> _ = p.write_text("t\tv\n0\t1\n# a note\n1\tnan\n")
    >>> read_csv_columns(p, {"t": ("t",), "v": ("v",)})  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    common.errors.UserError: .../t.csv: line 4, column v: nan is not a finite number
    >>> table = read_csv_columns(p, {"t": ("t",), "v": ("v",)}, finite=False)
    >>> table["v"], table.lines, table.delimiter
    ([1.0, nan], [2, 4], '\t')
    """
    text = read_text(path).removeprefix("\ufeff")
    numbered = [(n, line) for n, line in enumerate(text.splitlines(), start=1)
                if line.strip() and not line.startswith("#")]
    if not numbered:
        raise UserError(f"{path}: empty {what}")
    delimiter = _delimiter(numbered[0][1])
    rows = list(csv.reader((line for _, line in numbered), delimiter=delimiter))
    header = [h.strip() for h in rows[0]]
    index = {}
    for name, aliases in columns.items():
        found = [i for i, h in enumerate(header) if h in aliases]
        if not found:
            raise UserError(f"{path}: column {name!r} missing (header: {', '.join(header)})")
        index[name] = found[0]
    data = {name: [] for name in columns}
    lines = [n for n, _ in numbered[1:]]
    for r, row in zip(lines, rows[1:]):
        if len(row) != len(header):
            raise UserError(f"{path}: line {r}: {len(row)} fields, header has {len(header)}")
        for name, i in index.items():
            try:
                value = float(row[i])
            except ValueError:
                raise UserError(f"{path}: line {r}, column {name}: not a number: {row[i]!r}") from None
            if finite and not math.isfinite(value):
                raise UserError(f"{path}: line {r}, column {name}: {row[i].strip()} is not a finite number")
            data[name].append(value)
    return CsvColumns(data, lines, delimiter)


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


def save_png(fig, path, dpi=80):
    """Write a Matplotlib figure to ``path`` as a PNG without the software tag, so a re-run gives the same
    bytes, through `write_atomic`; close the figure. `UserError` if the file cannot be written."""
    import io

    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, metadata={"Software": None})
    plt.close(fig)
    try:
        write_atomic(path, buf.getvalue())
    except OSError as err:
        raise UserError(f"{path}: cannot write: {err.strerror or err}") from None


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
