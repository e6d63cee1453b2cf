"""``python -m verify.paper``: the paper reproduction (same as ``python -m verify.paper.reproduce``)."""
import sys

from common.cli import run
from verify.paper.reproduce import main

if __name__ == "__main__":
    sys.exit(run(main))
