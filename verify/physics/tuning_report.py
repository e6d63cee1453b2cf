"""The physics tuning stage's record and its printed tables (`verify.physics.tuning_stage` writes both)."""
import numpy as np

from derivations.gains import GAIN_NAMES
from tuning import requirements as R
from tuning.objective import z_from_gains

BOUND_MARGIN = 1e-3
"""A gain is on a bound when its decision value z is within this share of the box's width of an edge."""


def on_bound(gains, lower, upper):
    """Names of the gains on a bound of the box [lower, upper] of z, e.g. ``['xi2 (lower)']``.

    Examples
    --------
    >>> from tuning.problem import bounds
    >>> from tuning.settings import TuningSettings
    >>> on_bound([1e3, 1e-3, 3.0, 3.0, 1.001, 0.5, 2.0], *bounds(TuningSettings()))
    ['xi1 (upper)', 'xi2 (lower)', 'alpha (lower)']
    """
    z, lower, upper = z_from_gains(gains), np.asarray(lower), np.asarray(upper)
    tol = BOUND_MARGIN * (upper - lower)
    return [f"{n} ({'lower' if zi <= lo + t else 'upper'})"
            for n, zi, lo, hi, t in zip(GAIN_NAMES, z, lower, upper, tol) if zi <= lo + t or zi >= hi - t]


def dominating(candidates, start):
    """How many rows of ``candidates`` (normalised values) dominate ``start``: no worse on every requirement,
    better on one (a non-finite value is worse than any).

    Examples
    --------
    >>> int(dominating(np.array([[0.5, 1.0], [0.5, 2.0], [1.0, 1.0], [np.nan, 0.1]]), np.array([1.0, 1.0])))
    1
    """
    c = np.where(np.isfinite(candidates), candidates, np.inf)
    return int(np.sum(np.all(c <= start, axis=1) & np.any(c < start, axis=1)))


def make_record(requirements, req_file, best, found, held, start_path, args, start_score, box, stats):
    """The stage's record: per method (start, cma, random) gains, raw and normalised values, score, held-out worst,
    candidate counts and the gains on a bound of ``box``; ``stats`` (counts, wall time) merged in."""
    norm = lambda v: R.normalised(requirements, v).tolist()
    rec = {"requirements": [{"label": r.label, "kind": r.kind, "bound": r.bound, "unit": r.unit} for r in requirements],
           "requirements_file": str(req_file), "start_gains_file": str(start_path), "seed": args.seed,
           "files": [str(f) for f in args.files], **stats}
    n = len(GAIN_NAMES)
    for i, (name, (g, v)) in enumerate(best.items()):
        rec[name] = {"gains": dict(zip(GAIN_NAMES, map(float, g))), "values": list(map(float, v)),
                     "estimator": dict(zip(getattr(args, "estimator", ()), map(float, g[n:]))),
                     "on_bound": on_bound(g[:n], *box),
                     "normalised": norm(v), "score": float(R.score(requirements, v[None])[0])}
        if held is not None:
            rec[name]["heldout_worst_normalised"] = norm(held[i])
        if name in found:
            values = np.array([x for _, x in found[name]])
            scores = R.score(requirements, values)
            rec[name]["candidates"] = len(scores)
            rec[name]["better_than_start"] = int(np.sum(scores < start_score))
            rec[name]["dominating_start"] = dominating(R.normalised(requirements, values),
                                                       R.normalised(requirements, best["start"][1][None])[0])
            rec[name]["failed"] = int(np.sum(~np.isfinite(scores)))
    return rec


def report(record):
    """Markdown tables of a record: normalised values per requirement, held-out worst, gains."""
    methods = ("start", "cma", "random")
    held = "heldout_worst_normalised" in record["start"]
    head = "| requirement | kind | bound | " + " | ".join(methods) + (
        " | held-out " + " | held-out ".join(methods) + " |" if held else " |")
    lines = [f"Normalised values (<= 1 met) on {len(record['tuning'])} tuning runs"
             + (f", worst over {len(record['heldout'])} held-out runs" if held else "") + ":", "", head,
             "|" + "---|" * (head.count("|") - 1)]
    for i, r in enumerate(record["requirements"]):
        cells = [f"{record[m]['normalised'][i]:.3g}" for m in methods]
        if held:
            cells += [f"{record[m]['heldout_worst_normalised'][i]:.3g}" for m in methods]
        lines.append(f"| {r['label']} | {r['kind']} | {r['bound']:.4g} {r['unit']} | " + " | ".join(cells) + " |")
    lines.append("| **score** | | | " + " | ".join(f"**{record[m]['score']:.4g}**" for m in methods)
                 + (" | | | |" if held else " |"))
    lines += ["", "| gain | start | cma | random |", "|---|---|---|---|"]
    lines += [f"| {n} | " + " | ".join(f"{record[m]['gains'][n]:.4g}" for m in methods) + " |" for n in GAIN_NAMES]
    lines += [f"| {n} (estimator) | " + " | ".join(f"{record[m]['estimator'][n]:.4g}" for m in methods) + " |"
              for n in record["start"].get("estimator", {})]
    lines += ["", "; ".join(f"{m}: {record[m]['candidates']} candidates, {record[m]['better_than_start']} better than "
                            f"the start ({record[m].get('dominating_start', 0)} dominate it: no worse on any "
                            f"requirement), {record[m]['failed']} failed" for m in ("cma", "random"))
              + f"; {record['runs']} runs in {record['seconds']:.0f} s ({record['reused_runs']} reused)",
              "On a bound of the tuner's box: " + "; ".join(f"{m}: {', '.join(record[m]['on_bound']) or 'none'}"
                                                              for m in methods)]
    return "\n".join(lines)
