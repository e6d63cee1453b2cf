"""The field-loop study's cases as physics-stage tuning files (``tuning/scenarios/physics/``).

`generate(outdir)` writes one scenario file per case of `CASES` (`verify.physics.field_loop_study`): the
case's field-loop scenario (``estimate.mode = "imu"``, its changes applied), named after the case, for
``python tuning/optimize.py --physics`` with ``tuning/requirements/physics_field_loop.toml``. The files are
committed and kept current by tests/test_generated_current.py (``make test-update`` rewrites them).

Examples
--------
>>> CASES[0], CASES[-1]
('circle10', 'standing_start15_mu04_soft')
"""
from pathlib import Path

from common.files import write_atomic
from verify.sim.scenario import dump_scenario

from .field_loop_study import CASE_BY_NAME, scenarios

CASES = ("circle10", "circle15_mu06", "figure_eight10", "circle10_noisy", "contour15_mu04", "circle_flat",
         "standing_start15_mu04_soft")
"""The study's cases the field loop misses or nearly misses, and the ones a gain change breaks first."""


def generate(outdir):
    """Write ``{case}.toml`` for each of `CASES` into ``outdir``."""
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    for name in CASES:
        case = CASE_BY_NAME[name]
        s = scenarios(case)[0].with_(
            name=name, description=f"{case.label}, on the physics plant with the field loop (estimate.mode = \"imu\", "
            f"calibrated prior, recovery blend): the field-loop study's case {name} (target {case.target}) as a file "
            "for the physics stage")
        write_atomic(outdir / f"{name}.toml", dump_scenario(s))
