"""Checks of every hop: Lyapunov proofs, closed-loop simulation, paper reproduction, C vs Python.

The simulation (plant, trajectories, scenarios, metrics) is the numeric reference that tuning
and the C checks are held against; `python -m verify.paper.reproduce` writes generated/.
`python -m verify.c.pil` runs the generated C on a Cortex-M4F under QEMU (harness in pil/,
stack and cycle models in m4_stack, m4_cycles; benchmark bench_m4).
"""
from common.environment import require_environment as _require_environment

_require_environment()  # a Python without the project's packages: one line saying what to run
