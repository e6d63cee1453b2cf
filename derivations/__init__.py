"""Symbolic derivation of the antislip sliding-mode tracker (the project's single source of truth).

SymPy models (Eqs. 1-11), tracking errors and their dynamics (Eqs. 12-14, 20-21), sliding
surfaces, reaching laws and control laws (Eqs. 15-26); `numeric` and `to_casadi` turn the
same expressions into NumPy and CasADi functions. `python -m derivations` writes generated/.
"""
from common.environment import require_environment as _require_environment

_require_environment()  # a Python without the project's packages: one line saying what to run
