"""The metric table ``python -m verify.sim.simulate`` and ``python -m verify.physics run`` print: one row per
scenario, labels over units."""
import math

SUMMARY = (  # (metric, column label, unit, scale from the metric's unit)
    ("pos_err_0.6", "err@0.6s", "mm", 1000.0), ("pos_err_1.0", "err@1s", "mm", 1000.0),
    ("settle_2mm", "settle 2mm", "s", 1.0), ("ss_peak", "ss peak", "mm", 1000.0),
    ("ss_rms", "ss rms", "mm", 1000.0), ("ss_head_peak", "ss heading", "deg", 1.0),
    ("peak_wheel_speed", "peak wheel", "m/s", 1.0), ("tv_v", "TV v", "m/s", 1.0),
    ("tv_w", "TV omega", "rad/s", 1.0), ("saturated_steps", "saturated", "steps", 1.0),
    ("singular_steps", "singular", "steps", 1.0),
)
"""Columns of the printed table: errors in mm, the commands' total variation (TV v, TV omega); the tuner
prints these metrics under the same labels and units (`tuning.summary`)."""
COLUMNS_HELP = ("Columns: position error at 0.6 s and 1 s; time to reach and stay within 2 mm (never: a run that ends"
                " outside the band or enters it only in its last tenth); steady-state (last third of the run) peak "
                "and RMS position error and peak heading error; peak wheel surface speed; TV v and TV omega, the "
                "total variation sum |u[k+1] - u[k]| of the commands v and omega over the run (the tuner's chattering"
                " is another metric: wheel surface-speed total variation per second over the last third, m/s per s); "
                "saturated and singular (zeroed) controller steps.")
"""The ``--help`` epilog of every command that prints the table (what each column is)."""


def metric_column(name, unit=""):
    """(header "label [unit]", scale from the metric's own unit) of a `verify.sim.metrics` metric, as the
    simulator's table prints it (the tuner's and the campaign's tables too); a metric the table does not
    show keeps its key and its own ``unit``.

    Examples
    --------
    >>> metric_column("ss_peak"), metric_column("tv_w"), metric_column("max_off_path", "m")
    (('ss peak [mm]', 1000.0), ('TV omega [rad/s]', 1.0), ('max_off_path [m]', 1.0))
    """
    for key, label, shown, scale in SUMMARY:
        if key == name:
            return f"{label} [{shown}]", scale
    return f"{name} [{unit or '-'}]", 1.0


def summary_table(table):
    """The printed table: one row per scenario, labels over units (see `SUMMARY`).

    Examples
    --------
    >>> row = {k: 0.0 for k, *_ in SUMMARY}
    >>> print(summary_table({"run": {**row, "ss_peak": 0.0123}}).splitlines()[2].split()[4])
    12.3
    """
    def fmt(value):
        if value == math.inf:
            return "never"
        return f"{value:.3g}" if value == value else "nan"

    header = ["scenario"] + [label for _, label, _, _ in SUMMARY]
    units = [""] + [unit for _, _, unit, _ in SUMMARY]
    rows = [[name] + [fmt(m[key] * scale) for key, _, _, scale in SUMMARY] for name, m in table.items()]
    widths = [max(len(r[i]) for r in [header, units] + rows) for i in range(len(header))]
    line = lambda r: "  ".join(c.ljust(w) if i == 0 else c.rjust(w) for i, (c, w) in enumerate(zip(r, widths)))
    return "\n".join([line(header), line(units)] + [line(r) for r in rows])
