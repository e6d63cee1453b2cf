"""Gain tuning over slip scenarios (CasADi + IPOPT) and slip identification from logs (SciPy least squares).

`python tuning/optimize.py` writes tuning/gains.json; `python tuning/identify.py LOG.csv`
estimates sigma, i_L, i_R and writes a scenario file the tuner can use.
"""
