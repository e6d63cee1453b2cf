"""Reproduce the paper's circle results (Figs. 3-15): ``python -m verify.paper.reproduce``.

Writes ``verify/paper/generated/reproduction.md`` and ``verify/paper/generated/figures/*.png``, then
the online-estimation study beside them (`verify.paper.online_estimation`). Every number in the
report comes from simulations in the same run; only the paper's own claims
(`verify.paper.fits.PAPER_CLAIMS`) are typed in. The paper gives neither gains nor slip, so both
are searched (`verify.paper.fits`); `verify.paper.figures` draws, `verify.paper.report` and
``templates/reproduction.md.j2`` write the report. Progress goes to stderr.
"""
import argparse
import sys
import time
from pathlib import Path

from common.cli import parse_args, run
from common.errors import UserError
from common.files import write_atomic
from verify.paper import online_estimation

from .figures import paper_figures
from .fits import (
    base_scenarios,
    fit_gains,
    fit_kanayama,
    fit_slip,
    paper_runs,
    physical_limit,
    progress,
    run_named,
    substep_check,
)
from .report import Reproduction, render

OUTDIR = Path(__file__).resolve().parent / "generated"


def simulate_reproduction(outdir):
    """Every simulation of the reproduction (the figures are drawn into ``outdir`` on the way)."""
    bases = base_scenarios()
    ns = bases["paper_noslip_circle"]
    fit = fit_gains(ns, "gain search (1 kHz, no speed limit)")
    gains = fit["gains"]
    progress(f"[reproduce] chosen gains: {', '.join(f'{k} = {v:g}' for k, v in gains.as_dict().items())}")
    kan, n_kan = fit_kanayama(ns)
    sigma, _ = fit_slip(bases["paper_slip_uncompensated"], gains)
    progress(f"[reproduce] chosen sigma = {sigma:g}")
    runs = paper_runs(bases, gains, kan, sigma)
    batch, res, names = run_named(runs, "paper cases (1 kHz, 30 s)")

    veh_ns = ns.with_(controller={"rate_hz": 100.0}, vehicle={"wheel_speed_limit": 2.5}, simulation={"substeps": 10})
    vfit = fit_gains(veh_ns, "gain search (vehicle defaults: 100 Hz, 2.5 m/s)")
    vkan, _ = fit_kanayama(veh_ns)
    veh_runs = paper_runs(bases, vfit["gains"], vkan, sigma, rate=100.0, limit=2.5)
    veh_batch, vres, veh_names = run_named(veh_runs, "vehicle defaults (100 Hz, 30 s)")
    same_gains = paper_runs(bases, gains, kan, sigma, rate=100.0, limit=2.5)
    _, sres, _ = run_named({k: same_gains[k] for k in ("noslip/paper", "noslip/exact", "slip/uncompensated",
                                                      "slip/compensated", "slip/exact")},
                           "paper-fit gains on the vehicle")

    figures = paper_figures(outdir, batch, names, veh_batch, veh_names)
    conv = substep_check([runs["noslip/paper"], runs["slip/uncompensated"], runs["slip/exact"]])
    return Reproduction(fit=fit, kanayama=kan, n_kanayama=n_kan, sigma=sigma, paper=res, batch=batch,
                        vehicle_fit=vfit, vehicle_kanayama=vkan, vehicle=vres, paper_gains_on_vehicle=sres,
                        figures=figures, substeps=conv, vehicle_scenario=veh_ns, limit=physical_limit(veh_ns))


def generate(outdir):
    """Run every simulation of the reproduction and write ``reproduction.md`` and ``figures/``."""
    outdir = Path(outdir)
    t_start = time.perf_counter()
    result = simulate_reproduction(outdir)
    write_atomic(outdir / "reproduction.md", render(result))
    online_estimation.generate(outdir)
    progress(f"[reproduce] wrote {outdir / 'reproduction.md'} and {len(result.figures)} figures "
             f"in {time.perf_counter() - t_start:.0f} s")


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m verify.paper.reproduce", description=__doc__.splitlines()[0])
    parser.add_argument("--outdir", default=str(OUTDIR), help="where to write (default verify/paper/generated)")
    args = parse_args(parser, argv)
    try:
        generate(Path(args.outdir))
    except OSError as err:
        raise UserError(f"{args.outdir}: cannot write: {err.strerror or err}") from None
    return 0


if __name__ == "__main__":
    sys.exit(run(main))
