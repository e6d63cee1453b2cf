"""Run logs as CSV: what a robot records (time, measured pose, applied wheel speeds).

Columns ``t, x, y, theta, omega_L, omega_R`` (s, m, m, rad, rad/s, rad/s; "θ", "ω_L", "ω_R" are
accepted too), optionally an IMU's body gravity ``g_x, g_y, g_z`` (`GRAVITY_COLUMNS`), separated by commas,
tabs or semicolons (`common.files.read_csv_columns`).
`write_log` writes one, `read_log` reads and checks one: ``tuning/identify.py`` estimates the slip
from such a log, and ``python -m verify.sim.simulate FILE.toml --log run.csv`` (or ``python -m
verify.physics run FILE.toml --log run.csv``) writes the log a run would give (pose with the
scenario's measurement noise).

A log as a robot writes it may hold a row with a NaN (a dropped GNSS fix) or rows out of time
order (two threads writing): by default `read_log` refuses it with one line naming the row and
the option that accepts it; ``drop_nonfinite`` drops such rows, ``sort`` sorts the rows by time
and drops a row whose time repeats an earlier one (the first of equal times is kept).
"""
import re

import numpy as np

from common.errors import UserError
from common.files import read_csv_columns, read_text, write_csv

COLUMNS = {"t": ("t", "time"), "x": ("x",), "y": ("y",), "theta": ("theta", "θ", "th"),
           "omega_L": ("omega_L", "ω_L", "w_L", "wl"), "omega_R": ("omega_R", "ω_R", "w_R", "wr")}
GRAVITY_COLUMNS = {"g_x": ("g_x",), "g_y": ("g_y",), "g_z": ("g_z",)}
"""Optional IMU columns: the unit gravity vector in the body frame (x forward, y left, z up; level ground
(0, 0, -1)), all three or none."""
MIN_SAMPLES = 20
DELIMITER_NAMES = {",": "comma", "\t": "tab", ";": "semicolon"}


def _rows(count):
    return f"{count} row{'' if count == 1 else 's'}"


def _drop_nonfinite(path, data, lines, drop, report):
    """``data`` without its rows holding a NaN or inf (``drop``), or `UserError` at the first one."""
    bad = ~np.all([np.isfinite(v) for v in data.values()], axis=0)
    if not bad.any():
        return data, lines
    if not drop:
        row = int(np.flatnonzero(bad)[0])
        name = next(k for k, v in data.items() if not np.isfinite(v[row]))
        raise UserError(f"{path}: line {lines[row]}, column {name}: {data[name][row]} is not a finite number "
                        f"({int(bad.sum())} such rows; --drop-nonfinite drops them)")
    if report is not None:
        report(f"{path}: --drop-nonfinite: dropped {_rows(int(bad.sum()))} holding NaN or inf "
               f"(first at line {lines[int(np.flatnonzero(bad)[0])]})")
    return {k: v[~bad] for k, v in data.items()}, lines[~bad]


def _sort_by_time(path, data, lines, sort, report):
    """``data`` in time order without repeated times (``sort``), or `UserError` at the first disorder."""
    t = data["t"]
    step = np.diff(t)
    if np.all(step > 0):
        return data, lines
    if not sort:
        k = int(np.flatnonzero(step <= 0)[0])
        what = "repeats the time of" if step[k] == 0 else "is earlier than"
        raise UserError(f"{path}: line {lines[k + 1]}, column t: time not strictly increasing ({t[k + 1]:g} s "
                        f"{what} line {lines[k]}; --sort sorts the rows by time and drops repeated times)")
    out_of_order = int(np.count_nonzero(t[1:] < np.maximum.accumulate(t)[:-1]))
    order = np.argsort(t, kind="stable")
    keep = np.concatenate([[True], np.diff(t[order]) > 0])  # the first row of equal times
    order = order[keep]
    if report is not None:
        report(f"{path}: --sort: moved {_rows(out_of_order)} out of time order into place, dropped "
               f"{_rows(int((~keep).sum()))} repeating an earlier time (the first row of each time kept)")
    return {k: v[order] for k, v in data.items()}, lines[order]


def read_log(path, drop_nonfinite=False, sort=False, report=None):
    """Columns of a log CSV as float arrays; `UserError` naming the file, line or column.

    Parameters
    ----------
    path : path
        The log (comma, tab or semicolon separated; see `COLUMNS`).
    drop_nonfinite : bool
        Drop rows holding NaN or inf (default: refuse the log at the first such row).
    sort : bool
        Sort the rows by time and drop a row whose time repeats an earlier one (default: refuse
        a log whose time does not strictly increase).
    report : callable, optional
        ``report(line)`` is called with one line for each change ``drop_nonfinite`` or ``sort``
        made (how many rows dropped or moved) and one naming a separator other than the comma;
        nothing for a clean comma-separated log.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "run.csv"
    >>> write_log(p, *[np.arange(25.0)] * 6)
    >>> read_log(p)["omega_R"][:3]
    array([0., 1., 2.])
    >>> _ = p.write_text(p.read_text().replace("\\n3.0,", "\\n1.0,", 1))  # line 5 repeats t = 1
    >>> read_log(p)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    common.errors.UserError: .../run.csv: line 5, column t: time not strictly increasing (1 s is ...
    >>> len(read_log(p, sort=True, report=print)["t"])  # doctest: +ELLIPSIS
    /.../run.csv: --sort: moved 1 row out of time order into place, dropped 1 row repeating an earlier time ...
    24
    """
    header = next((line for line in read_text(path).removeprefix("\ufeff").splitlines()
                   if line.strip() and not line.startswith("#")), "")
    imu = any(name.strip() in GRAVITY_COLUMNS for name in re.split(r"[,\t;]", header))
    table = read_csv_columns(path, COLUMNS | (GRAVITY_COLUMNS if imu else {}), "log", finite=False)
    data = {k: np.array(v) for k, v in table.items()}
    lines = np.array(table.lines, dtype=int)
    if table.delimiter != "," and report is not None:
        report(f"{path}: read as {DELIMITER_NAMES[table.delimiter]}-separated")
    data, lines = _drop_nonfinite(path, data, lines, drop_nonfinite, report)
    data, lines = _sort_by_time(path, data, lines, sort, report)
    if len(data["t"]) < MIN_SAMPLES:
        raise UserError(f"{path}: only {len(data['t'])} samples; need at least {MIN_SAMPLES}")
    return data


def write_log(path, t, x, y, theta, w_left, w_right, gravity=None):
    """A log CSV in the format `read_log` reads (repr floats: lossless); `UserError` if unwritable.

    ``gravity``: the IMU's (g_x, g_y, g_z) per row, written as the `GRAVITY_COLUMNS`."""
    extra = () if gravity is None else tuple(gravity)
    write_csv(path, tuple(COLUMNS) + (tuple(GRAVITY_COLUMNS) if extra else ()), (t, x, y, theta, w_left, w_right)
              + extra)
