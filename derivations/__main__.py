"""`python -m derivations` (make derive): regenerate derivations/generated/ (report, checks, law hashes)."""
import argparse
import sys
import time
from pathlib import Path

from common.cli import run
from common.errors import UserError

GENERATED = Path(__file__).resolve().parent / "generated"


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m derivations", description=__doc__)
    parser.add_argument("--out", type=Path, default=GENERATED, help="output folder (default: %(default)s)")
    args = parser.parse_args(argv)
    try:  # fail before ten seconds of derivation, not after
        args.out.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise UserError(f"cannot write {args.out}: {err.strerror or err}") from None
    from .report import generate
    start = time.perf_counter()
    print("deriving models, error dynamics, laws; checking printed equations; proving Lyapunov ...",
          file=sys.stderr, flush=True)
    try:
        data = generate(args.out)
    except OSError as err:
        raise UserError(f"cannot write {args.out}: {err.strerror or err}") from None
    counts = {}
    for entry in (e for e in data["equations"].values() if "rows" not in e):
        counts[entry["status"]] = counts.get(entry["status"], 0) + 1
    proved = sum(v == "proved" for v in data["lyapunov"].values())
    print(f"wrote {args.out}/report.md, checks.json and law_hashes.json in {time.perf_counter() - start:.1f} s: "
          + ", ".join(f"{n} {s}" for s, n in sorted(counts.items()))
          + f"; Lyapunov {proved}/{len(data['lyapunov'])} proved")


if __name__ == "__main__":
    sys.exit(run(main))
