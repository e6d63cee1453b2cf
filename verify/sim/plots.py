"""Figures of simulated runs: what `python -m verify.sim.simulate FILE --plot OUT.png` draws."""
import io
from pathlib import Path

import numpy as np

from common.errors import UserError
from common.files import write_atomic

from .metrics import heading_error, position_error


def plot_runs(results, path):
    """One PNG of every run: path beside the reference, position error (log), heading error, wheel speeds.

    Parameters
    ----------
    results : list of (verify.sim.simulate.BatchResult, int)
        What `verify.sim.simulate.simulate` returns.
    path : str or Path
        The PNG to write.

    Examples
    --------
    >>> from verify.sim.scenario import Scenario
    >>> from verify.sim.simulate import simulate
    >>> import tempfile, pathlib
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "run.png"
    >>> plot_runs(simulate([Scenario("demo", 2.0)]), out).stat().st_size > 0
    True
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(2, 2, figsize=(11, 8))
    (a_path, a_err), (a_head, a_wheel) = ax
    for n, (batch, j) in enumerate(results):
        s = batch.scenarios[j]
        color = f"C{n % 10}"
        t = batch.t
        a_path.plot(batch.xd[j], batch.yd[j], color=color, ls="--", lw=1.0, alpha=0.6)
        a_path.plot(batch.x[j], batch.y[j], color=color, lw=1.2, label=s.name)
        a_path.plot(batch.x[j][0], batch.y[j][0], "o", color=color, ms=4)
        a_err.semilogy(t, np.maximum(position_error(batch)[j], 1e-9) * 1000, color=color, label=s.name)
        a_head.plot(t, np.degrees(heading_error(batch)[j]), color=color, label=s.name)
        surface = batch.wheel_radius[j] * np.vstack([batch.wl[j], batch.wr[j]])
        a_wheel.plot(t, surface[0], color=color, lw=1.0, label=f"{s.name}: left")
        a_wheel.plot(t, surface[1], color=color, lw=1.0, ls=":", label=f"{s.name}: right")
        limit = s.vehicle.wheel_speed_limit
        if np.isfinite(limit):
            a_wheel.axhline(limit, color=color, lw=0.6, ls="--")
            a_wheel.axhline(-limit, color=color, lw=0.6, ls="--")
    a_path.set(xlabel="X (m)", ylabel="Y (m)", title="path (dashed: reference, dot: start)", aspect="equal")
    a_err.set(xlabel="t (s)", ylabel="position error |p_d - p| (mm)", title="position error")
    a_err.axhline(2.0, color="k", lw=0.6, ls=":", label="2 mm")
    a_head.set(xlabel="t (s)", ylabel="heading error wrap(theta_d - theta) (deg)", title="heading error")
    a_wheel.set(xlabel="t (s)", ylabel="wheel surface speed R_c omega (m/s)",
                title="applied wheel speeds (dashed: limit)")
    for a in (a_path, a_err, a_head):
        a.grid(alpha=0.3)
        a.legend(fontsize=7)
    a_wheel.grid(alpha=0.3)
    a_wheel.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90)
    plt.close(fig)
    path = Path(path)
    try:
        write_atomic(path, buf.getvalue())
    except OSError as err:
        raise UserError(f"{path}: cannot write: {err.strerror or err}") from None
    return path
