"""Run logs as CSV: what a robot records (time, measured pose, applied wheel speeds).

Columns ``t, x, y, theta, omega_L, omega_R`` (s, m, m, rad, rad/s, rad/s; "θ", "ω_L", "ω_R" are
accepted too). `write_log` writes one, `read_log` reads and checks one: ``tuning/identify.py``
estimates the slip from such a log, and ``python -m verify.sim.simulate FILE.toml --log run.csv``
writes the log a simulated run would give (pose with the scenario's measurement noise).
"""
import csv
import math
from pathlib import Path

import numpy as np

from common.errors import UserError
from common.files import write_atomic

COLUMNS = {"t": ("t", "time"), "x": ("x",), "y": ("y",), "theta": ("theta", "θ", "th"),
           "omega_L": ("omega_L", "ω_L", "w_L", "wl"), "omega_R": ("omega_R", "ω_R", "w_R", "wr")}
MIN_SAMPLES = 20


def read_log(path):
    """Columns of a log CSV as float arrays; `UserError` naming the file, row or column.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "run.csv"
    >>> write_log(p, *[np.arange(25.0)] * 6)
    >>> read_log(p)["omega_R"][:3]
    array([0., 1., 2.])
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except OSError as err:
        raise UserError(f"{path}: cannot read: {err.strerror or err}") from None
    except UnicodeDecodeError:
        raise UserError(f"{path}: not UTF-8 text") from None
    rows = list(csv.reader(line for line in text.splitlines() if line.strip() and not line.startswith("#")))
    if not rows:
        raise UserError(f"{path}: empty log")
    header = [h.strip() for h in rows[0]]
    index = {}
    for name, aliases in COLUMNS.items():
        found = [i for i, h in enumerate(header) if h in aliases]
        if not found:
            raise UserError(f"{path}: column {name!r} missing (header: {', '.join(header)})")
        index[name] = found[0]
    data = {name: np.empty(len(rows) - 1) for name in COLUMNS}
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
            data[name][r - 2] = value
    if len(rows) - 1 < MIN_SAMPLES:
        raise UserError(f"{path}: only {len(rows) - 1} samples; need at least {MIN_SAMPLES}")
    bad = np.flatnonzero(np.diff(data["t"]) <= 0)
    if bad.size:
        raise UserError(f"{path}: line {bad[0] + 3}, column t: time not strictly increasing")
    return data


def write_log(path, t, x, y, theta, w_left, w_right):
    """A log CSV in the format `read_log` reads (repr floats: lossless); `UserError` if unwritable."""
    lines = ["t,x,y,theta,omega_L,omega_R"]
    lines += [",".join(repr(float(v)) for v in row) for row in zip(t, x, y, theta, w_left, w_right)]
    try:
        write_atomic(path, "\n".join(lines) + "\n")
    except OSError as err:
        raise UserError(f"{path}: cannot write: {err.strerror or err}") from None
