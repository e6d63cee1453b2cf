"""Run logs as CSV: what a robot records (time, measured pose, applied wheel speeds).

Columns ``t, x, y, theta, omega_L, omega_R`` (s, m, m, rad, rad/s, rad/s; "θ", "ω_L", "ω_R" are
accepted too). `write_log` writes one, `read_log` reads and checks one: ``tuning/identify.py``
estimates the slip from such a log, and ``python -m verify.sim.simulate FILE.toml --log run.csv``
writes the log a simulated run would give (pose with the scenario's measurement noise).
"""
import numpy as np

from common.errors import UserError
from common.files import read_csv_columns, write_csv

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
    data = {k: np.array(v) for k, v in read_csv_columns(path, COLUMNS, "log").items()}
    if len(data["t"]) < MIN_SAMPLES:
        raise UserError(f"{path}: only {len(data['t'])} samples; need at least {MIN_SAMPLES}")
    bad = np.flatnonzero(np.diff(data["t"]) <= 0)
    if bad.size:
        raise UserError(f"{path}: line {bad[0] + 3}, column t: time not strictly increasing")
    return data


def write_log(path, t, x, y, theta, w_left, w_right):
    """A log CSV in the format `read_log` reads (repr floats: lossless); `UserError` if unwritable."""
    write_csv(path, tuple(COLUMNS), (t, x, y, theta, w_left, w_right))
