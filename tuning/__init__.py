"""Gain tuning over slip scenarios (CasADi + IPOPT) and slip identification from logs (SciPy least squares).

`python tuning/optimize.py` writes tuning/gains.json (firmware gains) and tuning/tuning_record.json; `python tuning/identify.py LOG.csv`
estimates sigma, i_L, i_R and writes a scenario file the tuner can use.
"""
from common.environment import require_environment as _require_environment

_require_environment()  # a Python without the project's packages: one line saying what to run
