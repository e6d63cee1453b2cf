"""The options every run command shares: ``--gains``, ``--json``, ``--plot``, ``--log``.

``python -m verify.sim.simulate`` (the kinematic plant) and ``python -m verify.physics run`` (either
plant) take the same options and write the same files: `add_options` declares them, `check_outputs`
refuses an unwritable output (or ``--log`` with several scenarios) before the run, `with_gains`
puts a gains file's gains into the scenarios (`derivations.gains.load_gains`), `metric_table`
holds every metric of `verify.sim.metrics.METRICS` per run, and `write_outputs` prints the table
(`verify.sim.summary`, labels over units) and writes the JSON (`common.files.json_text`: null for
never), the PNG (`verify.sim.plots`) and the log a robot would record (`verify.sim.run_log`: the
pose the controller measured, the wheel speeds applied; on a sloped ground also the IMU's body gravity at the
true heading, `derivations.slope_model.plane_gravity`).
"""
import math

import numpy as np

from common.errors import UserError
from common.files import check_writable, json_text, write_atomic
from derivations.gains import load_gains
from derivations.slope_model import plane_gravity_numeric

from .metrics import METRICS, batch_metrics
from .plots import plot_runs
from .run_log import write_log
from .sampler import StepSampler
from .summary import summary_table


def add_options(parser):
    """The shared options of a run command, on an ``argparse`` parser."""
    parser.add_argument("--json", dest="json_out", metavar="OUT.json", help="also write every metric to this JSON "
                        "file (never settled: null)")
    parser.add_argument("--plot", metavar="OUT.png", help="draw the runs: path, position and heading error, "
                                                          "wheel speeds")
    parser.add_argument("--log", metavar="OUT.csv", help="write the run's log as a robot would record it (t, "
                        "measured x, y, theta, applied omega_L, omega_R; on a sloped ground the IMU's g_x, g_y, "
                        "g_z): input for tuning/identify.py; one scenario")
    parser.add_argument("--gains", metavar="GAINS.json", help="run every scenario with the seven gains of this gains "
                        "file (the scenarios' laws and everything else unchanged)")


def check_outputs(args, count):
    """`UserError` now, before the run, for an output that could not be written or ``--log`` of ``count`` > 1 runs."""
    if args.log and count != 1:
        raise UserError(f"--log writes one run; got {count} scenario files")
    for out in (args.json_out, args.plot, args.log):
        if out:
            check_writable(out)


def with_gains(scenarios, gains_path):
    """``scenarios`` with the gains of the gains file ``gains_path`` (None: unchanged)."""
    if gains_path is None:
        return list(scenarios)
    gains = load_gains(gains_path).gains
    return [s.with_(controller={"gains": gains}) for s in scenarios]


def metric_table(scenarios, results):
    """{scenario name: {metric: float}} for `verify.sim.simulate.simulate`-style ``results`` ((batch, j) pairs)."""
    table = {}
    for s, (batch, j) in zip(scenarios, results):
        m = batch_metrics(batch)
        table[s.name] = {name: float(m[name][j]) for name in METRICS}
    return table


def write_outputs(args, scenarios, results, table):
    """Print the metric table, write what ``--json``, ``--plot`` and ``--log`` asked for, and say so."""
    print(summary_table(table))
    written = []
    if args.json_out:
        try:
            write_atomic(args.json_out, json_text(table))
        except OSError as err:
            raise UserError(f"{args.json_out}: cannot write: {err.strerror or err}") from None
        written.append(args.json_out)
    if args.plot:
        plot_runs(results, args.plot)
        written.append(args.plot)
    if args.log:
        (batch, j), s = results[0], scenarios[0]
        noise = StepSampler([s]).noise_table(0)  # the same seeded draw the controller saw
        gravity = None
        if s.ground.slope_deg != 0:  # an IMU on the plane: gravity at the true heading
            slope, down = math.radians(s.ground.slope_deg), math.radians(s.ground.downhill_deg)
            gravity = [np.broadcast_to(g, batch.t.shape) for g in plane_gravity_numeric()(slope, down, batch.theta[j])]
        write_log(args.log, batch.t, batch.x[j] + noise[:, 0], batch.y[j] + noise[:, 1], batch.theta[j] + noise[:, 2],
                  batch.wl[j], batch.wr[j], gravity)
        written.append(args.log)
    if written:
        print("wrote " + ", ".join(written))
