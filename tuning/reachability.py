"""How close to the reference can the exact law get at 0.6 s on the paper's circle? A seeded random
search over the gain box, simulated with the exact law (verify.sim.simulate, all runs in one batch).

``python -m tuning.reachability [--samples 3000] [--no-limit]``: prints the best position errors at
0.6 s and the gains that reach them; ``--no-limit`` removes the 2.5 m/s wheel limit. Evidence for
the paper's 0.002 m at 0.6 s (Fig. 7), which the objective cannot reach within the limit.
"""
import argparse
import math
import sys
from pathlib import Path

import numpy as np

from common import cli
from common.cli import run
from common.validate import option
from derivations.symbols import GAIN_NAMES
from verify.sim.metrics import batch_metrics
from verify.sim.scenario import load_scenario
from verify.sim.simulate import simulate_batch

TARGET = Path(__file__).resolve().parent / "scenarios" / "targets" / "paper_circle_noslip.toml"


def main(argv=None):

    p = argparse.ArgumentParser(prog="python -m tuning.reachability", description=cli.description(__doc__))
    p.add_argument("--samples", type=option(integer=True, low=1), default=3000,
                   help="random gain sets to simulate (default %(default)s)")
    p.add_argument("--seed", type=option(integer=True, low=0), default=0,
                   help="seed of the random gain sets (default %(default)s)")
    p.add_argument("--no-limit", action="store_true", help="infinite wheel-speed limit")
    args = cli.parse_args(p, argv)
    s = load_scenario(TARGET).with_(duration=1.5)
    if args.no_limit:
        s = s.with_(vehicle={"wheel_speed_limit": math.inf})
    rng = np.random.default_rng(args.seed)
    n = args.samples
    log_u = lambda lo, hi: np.exp(rng.uniform(math.log(lo), math.log(hi), n))
    gains = np.column_stack([log_u(0.05, 50), log_u(0.05, 50), log_u(0.05, 50), log_u(0.05, 50),
                             rng.uniform(1.001, 3, n), rng.uniform(0.001, 0.999, n), log_u(0.1, 20)])
    with np.errstate(all="ignore"):
        m = batch_metrics(simulate_batch([s] * n, gains=gains))
    order = np.argsort(m["pos_err_0.6"])
    print(f"{n} random gain sets, wheel limit {s.vehicle.wheel_speed_limit} m/s; best position errors at 0.6 s:")
    for i in order[:5]:
        g = ", ".join(f"{k}={v:.3g}" for k, v in zip(GAIN_NAMES, gains[i]))
        print(f"  {m['pos_err_0.6'][i]:.4f} m  (peak wheel {m['peak_wheel_speed'][i]:.3g} m/s)  {g}")
    return 0


if __name__ == "__main__":
    sys.exit(run(main))
