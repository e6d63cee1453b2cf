"""Checks of every hop: simulation, the generated C against the Python reference, paper reproduction.

`verify.sim` is the kinematic simulator (plant, trajectories, scenarios, metrics), the numeric
reference that tuning and the C checks are held against; `verify.c` holds the SIL (through the
ctypes binding `codegen.binding`), the C closed loop and the PIL; `verify.paper`, `verify.bench`,
`verify.physics` and `verify.campaign` the reproduction, benchmarks, physics plant and campaigns.
`python -m verify.paper.reproduce` writes ``verify/paper/generated/``; `python -m verify.c.pil`
runs the generated C on a Cortex-M4F under QEMU (harness in ``verify/c/pil_src/``, stack and cycle
models in `verify.c.m4_stack`, `verify.c.m4_cycles`; benchmark `verify.bench.m4`). The Lyapunov
proofs are the derivation's (`derivations.lyapunov`).
"""
from common.environment import require_environment as _require_environment

_require_environment()  # a Python without the project's packages: one line saying what to run
