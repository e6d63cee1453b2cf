"""`python -m codegen`: regenerate codegen/generated/ (the drop-in C code)."""
import sys

from common.cli import run

from .generate import main

sys.exit(run(main))
