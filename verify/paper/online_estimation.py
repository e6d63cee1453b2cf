"""Online slip estimation on the default vehicle: what it buys, measured against the known-slip cases.

``python -m verify.paper.online_estimation [--outdir DIR]`` (also run by ``python -m verify.paper``)
simulates, on the default vehicle (100 Hz, 2.5 m/s wheels; the shipped gains and, for the online
runs, the shipped estimator settings of tuning/gains.json, i.e. ASMC_TUNED_GAINS and
ASMC_TUNED_ESTIMATOR_PARAMS of the generated C), the paper's circle with a constant 5 deg slip and the figure-eight
with sigma = 0.1 sin(0.3 t), each with five controllers: no compensation (Eq. 18 law), the
printed compensation (Eq. 25/26) told the true sigma, `exact` told the true sigma, `exact` told
a sigma 30 % low, and `exact` fed by the online estimator (`derivations.slip_estimator`, starting
from sigma = 0). Then every shipped ``online_*`` scenario beside its target. Writes
``online_estimation.md`` (from ``templates/online_estimation.md.j2``, `context` its numbers) and
``figures/online_*.png`` (`verify.paper.figures`). Steady state = the last third of the run
(`verify.sim.metrics.steady_mask`).
"""
import argparse
import sys
from pathlib import Path

import numpy as np

from codegen.gains_header import load_gains_file
from common.cli import run
from common.errors import UserError
from common.files import write_atomic
from common.templates import render
from verify.sim.metrics import STEADY_STATE, batch_metrics, position_error
from verify.sim.scenario import SCENARIO_DIR, load_scenario
from verify.sim.simulate import simulate

from .figures import online_figures
from .fits import progress

OUTDIR = Path(__file__).resolve().parent / "generated"
TEMPLATES = Path(__file__).resolve().parent / "templates"

CASES = {
    "uncompensated": ("no compensation (Eq. 18 law)", {"controller": {"variant": "paper_noslip"},
                                                        "estimate": {"mode": "none"}}),
    "printed": ("printed compensation (Eq. 25/26), true σ", {"controller": {"variant": "paper"},
                                                             "estimate": {"mode": "exact"}}),
    "exact_true": ("`exact`, true σ", {"estimate": {"mode": "exact"}}),
    "exact_low": ("`exact`, σ̂ 30 % low", {"estimate": {"mode": "scaled", "scale": 0.7}}),
    "exact_online": ("`exact`, online estimate", {}),
}
PATHS = {"circle": "online_circle_sigma5deg", "figure_eight": "online_figure_eight_sinusoid"}

TARGETS = [
    # (scenario, what, limit text, how measured, limit)
    ("online_circle_sigma5deg", "constant unknown 5° slip, circle", "≤ 2 mm (stretch 1 mm)", "ss_peak", 0.002),
    ("online_figure_eight_sinusoid", "figure-eight, σ = 0.1 sin 0.3t", "≤ 5 mm", "ss_peak", 0.005),
    ("online_circle_sigma5deg_noisy", "circle 5°, 2 mm / 0.2° pose noise", "≤ 4 mm", "ss_peak", 0.004),
    ("online_circle_sigma_step", "σ step 0 → 0.14 at 5 s", "under 5 mm within 5 s", "recover", 5.0),
    ("online_circle_longitudinal", "i_L = 0.1, i_R = 0.05, σ = 0.05", "≤ 3 mm", "ss_peak", 0.003),
    ("online_slope_circle_skid", "slope-like σ(heading), 5 m circle, track 2 m vs 1 m", "≤ 5 mm", "ss_peak", 0.005),
    ("online_circle_noslip", "no slip: what the estimator adds", "≤ 1 mm", "added", 0.001),
    ("online_circle_outlier", "one 0.5 m pose outlier at 15 s", "no divergence; under 5 mm within 2 s",
     "recover", 2.0),
]


def _recovery(t, e, t0, tol=0.005):
    """Seconds after t0 until the error stays below tol (inf if it ends above).

    Examples
    --------
    >>> t = np.arange(6.0)
    >>> _recovery(t, np.array([0, 0.01, 0.01, 0.001, 0.001, 0.001]), 1.0)
    2.0
    """
    after = t >= t0
    bad = np.flatnonzero(after & ~(e < tol))
    if bad.size == 0:
        return 0.0
    if bad[-1] == len(t) - 1:
        return float("inf")
    return float(t[bad[-1] + 1] - t0)


def shipped(scenario):
    """``scenario`` with the shipped gains and (online runs) the shipped estimator settings."""
    gains_file, _ = load_gains_file()
    change = {"controller": {"gains": gains_file.gains}}
    if scenario.estimate.mode == "online":
        change["estimate"] = {"online": gains_file.estimator_params()}
    return scenario.with_(**change)


def comparison_runs():
    """{(path, case): Scenario} of the five controllers on both paths."""
    out = {}
    for path, name in PATHS.items():
        base = load_scenario(SCENARIO_DIR / f"{name}.toml")
        for case, (_, change) in CASES.items():
            out[(path, case)] = shipped(base.with_(name=f"{path}/{case}", **change))
    return out


def target_runs():
    """{scenario name: Scenario} of every target, plus the known-slip baselines the table quotes."""
    out = {}
    for name, *_ in TARGETS:
        s = shipped(load_scenario(SCENARIO_DIR / f"{name}.toml"))
        out[name] = s
        out[name + "/exact"] = s.with_(name=name + "/exact", estimate={"mode": "exact"})
    return out


def _target(name, what, limit_text, how, limit, res, scenario):
    """One row of the targets table: what was measured (s or m), beside the run told the true slip."""
    b, j, m = res[name]
    bx, jx, mx = res[name + "/exact"]
    row = {"scenario": name, "what": what, "limit_text": limit_text, "how": how}
    if how == "recover":
        t0 = scenario.simulation.outlier.time if np.isfinite(scenario.simulation.outlier.time) else \
            scenario.slip["sigma"].params["time"]
        value = _recovery(b.t, position_error(b)[j], t0)
        known = _recovery(bx.t, position_error(bx)[jx], t0)
        met = value <= limit
        row["peak_after"] = float(np.max(position_error(b)[j][b.t >= t0]))
        row["sigma_est_end"] = float(b.sigma_est[j][-1])
    else:  # "ss_peak": the steady peak itself; "added": what the estimator adds to the known-slip run's
        value, known = float(m["ss_peak"][j]), float(mx["ss_peak"][jx])
        met = (value if how == "ss_peak" else value - known) <= limit
    return {**row, "value": value, "known": known, "met": bool(met)}


def context(res, targets):
    """The template's context: the comparison table, the targets and the final estimates, as plain data.

    ``res`` maps a run key (``(path, case)``, a target name, ``name + "/exact"``) to ``(batch, index,
    metrics)``; ``targets`` maps a target name to its scenario.
    """
    def steady(key):
        b, j, m = res[key]
        return {"ss_peak": float(m["ss_peak"][j]), "ss_rms": float(m["ss_rms"][j])}

    comparison = [{"label": label, "circle": steady(("circle", case)), "figure_eight": steady(("figure_eight", case))}
                  for case, (label, _) in CASES.items()]
    rows = [_target(*target, res, targets[target[0]]) for target in TARGETS]
    estimates = []
    for name, *_ in TARGETS:
        b, j, _ = res[name]
        estimates.append({"scenario": name, **{k: float(getattr(b, k)[j][-1])
                                               for k in ("sigma_est", "sigma", "i_L_est", "i_L", "i_R_est", "i_R")}})
    return {"steady_state": STEADY_STATE, "comparison": comparison, "targets": rows, "estimates": estimates}


def generate(outdir=OUTDIR):
    """Simulate everything and write ``online_estimation.md`` and the figures; returns the targets' rows."""
    outdir = Path(outdir)
    comp = comparison_runs()
    targets = target_runs()
    scenarios = list(comp.values()) + list(targets.values())
    progress(f"[online] simulating {len(scenarios)} runs ...")
    results = simulate(scenarios, progress=lambda f: progress(f"[online] {100 * f:3.0f} %"))
    res = {key: (batch, j, batch_metrics(batch)) for key, (batch, j) in zip(list(comp) + list(targets), results)}
    ctx = context(res, targets)
    write_atomic(outdir / "online_estimation.md", render(TEMPLATES, "online_estimation.md.j2", ctx))
    online_figures(outdir, res, PATHS, CASES)
    progress(f"[online] wrote {outdir / 'online_estimation.md'}")
    return [{"scenario": r["scenario"], "measured": r["value"], "met": r["met"]} for r in ctx["targets"]]


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m verify.paper.online_estimation",
                                     description=__doc__.splitlines()[0])
    parser.add_argument("--outdir", default=str(OUTDIR), help="where to write (default verify/paper/generated)")
    args = parser.parse_args(argv)
    try:
        rows = generate(Path(args.outdir))
    except OSError as err:
        raise UserError(f"{args.outdir}: cannot write: {err.strerror or err}") from None
    met = sum(r["met"] for r in rows)
    print(f"online estimation: {met}/{len(rows)} targets met; see {Path(args.outdir) / 'online_estimation.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(run(main))
