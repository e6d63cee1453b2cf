"""A physics-engine plant (MuJoCo) for the generated C controller: the checks layer's test of
the paper's kinematic slip model. `run(scenario)` closes the loop (`verify.physics.closed_loop`);
`verify.physics.model` builds the robot; ``python -m verify.physics`` runs the model checks,
scenario files and the report (``verify/physics/generated/physics.md``). Needs the optional
extra ``[physics]`` (mujoco).
"""


def run(scenario, progress=None, build_dir=None, log=None):
    """Run one scenario on the physics plant; see `verify.physics.closed_loop.run`."""
    from .closed_loop import run as _run  # noqa: PLC0415 (mujoco is optional: import on use)

    return _run(scenario, progress=progress, build_dir=build_dir, log=log)
