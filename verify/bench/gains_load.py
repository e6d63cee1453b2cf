"""`make bench` entry: loading the firmware gains file, beside the law re-derivation it replaced.

Each figure is measured in a fresh interpreter (best of ``--repeat``): the first
`derivations.gains.load_gains` of ``tuning/gains.json`` (JSON, the schema, the recorded law hash
of ``derivations/generated/law_hashes.json``), later loads in the same process, the whole
``import derivations.gains`` plus that first load, and the baseline: what every load cost before
the hash was recorded, `derivations.numeric.law_sha256` deriving the law in SymPy (2.4 s on an
idle day). Wall clock on this host, not a test.
"""
import argparse
import json
import subprocess
import sys

from common.cli import parse_args, run
from common.errors import UserError
from tuning.gains_file import SHIPPED_GAINS

NEW = f"""
import json, sys, time
t0 = time.perf_counter()
from derivations.gains import load_gains
t1 = time.perf_counter()
load_gains({str(SHIPPED_GAINS)!r})
t2 = time.perf_counter()
for _ in range(20):
    load_gains({str(SHIPPED_GAINS)!r})
t3 = time.perf_counter()
print(json.dumps({{"first": t2 - t1, "again": (t3 - t2) / 20, "with_import": t2 - t0,
                  "sympy": "sympy" in sys.modules}}))
"""
OLD = """
import json, time
t0 = time.perf_counter()
from derivations.numeric import law_sha256
law_sha256("exact", "tanh")
print(json.dumps({"old": time.perf_counter() - t0}))
"""


def _measure(code, repeat):
    best = {}
    for _ in range(repeat):
        proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
        if proc.returncode != 0:
            raise RuntimeError(proc.stderr)
        for key, value in json.loads(proc.stdout).items():
            best[key] = value if isinstance(value, bool) else min(value, best.get(key, value))
    return best


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m verify.bench.gains_load", description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="fresh interpreters per figure (best is printed)")
    args = parse_args(parser, argv)
    if args.repeat < 1:
        raise UserError("--repeat must be >= 1")
    new, old = _measure(NEW, args.repeat), _measure(OLD, args.repeat)
    print(f"loading {SHIPPED_GAINS.name} (best of {args.repeat} fresh interpreters; SymPy imported by the loader: "
          f"{'yes' if new['sympy'] else 'no'})")
    rows = [("load_gains, first call", new["first"]), ("load_gains, later calls (mean of 20)", new["again"]),
            ("import derivations.gains + first call", new["with_import"]),
            ("before: the law re-derived for its hash (law_sha256)", old["old"])]
    print(f"| {'what':<53} | {'ms':>8} |\n|{'-' * 55}|{'-' * 10}|")
    for what, seconds in rows:
        print(f"| {what:<53} | {1000 * seconds:>8.1f} |")
    print(f"first load {old['old'] / new['first']:.0f}x faster than the re-derivation; "
          "timing is wall clock, not a test.")
    return 0


if __name__ == "__main__":
    sys.exit(run(main))
