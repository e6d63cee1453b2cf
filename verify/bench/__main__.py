"""`make bench`: run every benchmark module in turn; each prints its figures beside a baseline."""
import importlib
import sys

from derivations.cli import run

# Each module has main(argv) and prints its own table; order: cheapest first.
BENCHMARKS = ["verify.bench.c_speed", "verify.bench.m4", "verify.bench.simulation", "verify.bench.tuning",
              "verify.bench.campaign"]


def main(argv=None):
    for name in BENCHMARKS:
        print(f"\n=== {name} ===", flush=True)
        importlib.import_module(name).main([])
    if not BENCHMARKS:
        print("no benchmarks registered")


if __name__ == "__main__":
    sys.exit(run(main))
