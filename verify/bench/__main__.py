"""`make bench`: run every benchmark module in turn; each prints its figures beside a baseline."""
import argparse
import importlib
import sys

from common.cli import parse_args, run
from common.errors import UserError

# Each module has main(argv) and prints its own table; order: cheapest first.
BENCHMARKS = {"gains_load": "verify.bench.gains_load", "c_speed": "verify.bench.c_speed", "m4": "verify.bench.m4",
              "speed_plan": "verify.bench.speed_plan", "physics": "verify.bench.physics",
              "simulation": "verify.bench.simulation", "tuning": "verify.bench.tuning",
              "requirement_tuning": "verify.bench.requirement_tuning", "campaign": "verify.bench.campaign"}


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m verify.bench", description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*", metavar="NAME",
                        help=f"benchmarks to run (default all: {', '.join(BENCHMARKS)})")
    names = parse_args(parser, argv).names or list(BENCHMARKS)
    unknown = [n for n in names if n not in BENCHMARKS]
    if unknown:
        raise UserError(f"unknown benchmark {unknown[0]!r} (choose from {', '.join(BENCHMARKS)})")
    for name in names:
        print(f"\n=== {BENCHMARKS[name]} ===", flush=True)
        code = importlib.import_module(BENCHMARKS[name]).main([])
        if code:
            return code
    return 0


if __name__ == "__main__":
    sys.exit(run(main))
