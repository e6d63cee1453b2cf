"""C code generation of the `exact` law from the same CasADi functions the tuner uses.

`python -m codegen` writes generated/ (antislip_smc.h and its .c files, committed);
example/ is a minimal firmware loop that uses them.
"""
from common.environment import require_environment as _require_environment

_require_environment()  # a Python without the project's packages: one line saying what to run
