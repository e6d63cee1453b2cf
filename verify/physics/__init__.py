"""A physics-engine plant (MuJoCo) for the generated C controller: the checks layer's test of
the paper's kinematic slip model. `run(scenario)` closes the loop (`verify.physics.closed_loop`);
`verify.physics.model` builds the robot; ``python -m verify.physics`` runs the model checks,
scenario files and the report (``verify/physics/generated/physics.md``). Needs the optional
extra ``[physics]`` (mujoco).

Importing the package does not import mujoco: `verify.physics.model.Robot` does, on use.
"""
from verify.sim.metrics import batch_metrics, position_error

from .closed_loop import run

__all__ = ["run", "campaign_metrics"]


def campaign_metrics(scenarios, build_dir=None):
    """Metrics of each scenario run on the physics plant, for campaigns (plain floats).

    Every key of `verify.sim.metrics.METRICS`, plus ``final_err`` and ``max_off_path`` (the
    position error at the end and its peak over the run, m).

    Examples
    --------
    >>> from verify.sim.scenario import load_scenario
    >>> s = load_scenario("verify/physics/scenarios/contour_10deg_uncompensated.toml").with_(duration=1.0)
    >>> from verify.sim.metrics import METRICS
    >>> row = campaign_metrics([s])[0]
    >>> sorted(set(row) - set(METRICS))
    ['final_err', 'max_off_path']
    """
    out = []
    for s in scenarios:
        batch = run(s, build_dir=build_dir)
        row = {k: float(v[0]) for k, v in batch_metrics(batch).items()}
        e = position_error(batch)[0]
        row.update(final_err=float(e[-1]), max_off_path=float(e.max()))
        out.append(row)
    return out
