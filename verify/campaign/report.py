"""A campaign's outputs: percentile tables, per-run CSV, worst cases as scenario files, plots."""
import csv
import io
import math

import numpy as np

from common.files import json_text, write_atomic
from verify.sim.scenario import dump_scenario
from verify.sim.summary import metric_column

from .spec import ALL_METRICS, PARAMETERS

PERCENTILES = (5, 25, 50, 75, 95, 99)


def percentile_table(rows, metrics):
    """{metric: {"p5": ..., ..., "max": ..., "nonfinite": count}} over the runs' finite values.

    Examples
    --------
    >>> t = percentile_table([{"ss_peak": 1.0}, {"ss_peak": 3.0}, {"ss_peak": float("inf")}], ["ss_peak"])
    >>> t["ss_peak"]["p50"], t["ss_peak"]["max"], t["ss_peak"]["nonfinite"]
    (2.0, 3.0, 1)
    """
    out = {}
    for m in metrics:
        values = np.array([r[m] for r in rows], dtype=float)
        finite = values[np.isfinite(values)]
        entry = {f"p{p}": (float(np.percentile(finite, p)) if finite.size else math.nan) for p in PERCENTILES}
        entry["max"] = float(finite.max()) if finite.size else math.nan
        entry["nonfinite"] = int(values.size - finite.size)
        out[m] = entry
    return out


def _fmt(x):
    if isinstance(x, str):
        return x
    if not math.isfinite(x):
        return str(x)
    return f"{x:.4g}"


def markdown_table(table):
    """summary.md's percentile table: each metric under the simulator's label and unit (`metric_column`),
    its key beside it (the spec's name, in percentiles.json in its own unit)."""
    cols = [f"p{p}" for p in PERCENTILES] + ["max"]
    lines = ["| metric | key | " + " | ".join(cols) + " | non-finite |", "|---|---|" + "---|" * (len(cols) + 1)]
    for m, entry in table.items():
        label, scale = metric_column(m, ALL_METRICS[m][0])
        lines.append(f"| {label} | `{m}` | " + " | ".join(_fmt(entry[c] * scale) for c in cols)
                     + f" | {entry['nonfinite']} |")
    return "\n".join(lines)


def worst_runs(spec, rows, failed, k):
    """Indices of the ``k`` worst runs: failed first, then by ``spec.worst_metric`` (inf worst)."""
    def key(i):
        v = rows[i][spec.worst_metric]
        return (not failed[i], -(v if not math.isnan(v) else math.inf))
    return sorted(rows, key=key)[:k]


def write_outputs(spec, rows, out):
    """Write every output of a finished campaign into ``out``; returns a summary dict.

    Files: ``summary.md`` (percentiles, failures, worst cases), ``percentiles.json``,
    ``runs.csv`` (parameters and metrics of every run), ``worst/*.toml`` (scenario files that
    reproduce the worst runs with ``python -m verify.sim.simulate``), ``histograms.png`` and
    ``failure_region.png``.
    """
    order = sorted(rows)
    run_list = [rows[i] for i in order]
    failed = {i: spec.rule.failed(rows[i]) for i in order}
    table = percentile_table(run_list, spec.report_metrics)
    n_fail = sum(failed.values())
    worst = worst_runs(spec, rows, failed, spec.worst)

    (out / "worst").mkdir(parents=True, exist_ok=True)
    for old in (out / "worst").glob("*.toml"):
        old.unlink()
    worst_files = []
    for rank, i in enumerate(worst, 1):
        run = spec.runs[i]
        value = rows[i][spec.worst_metric]
        what = ", ".join(f"{k} = {_fmt(v)}" for k, v in run.params.items())
        s = run.scenario.with_(name=f"{spec.name}_worst{rank}_run{i:05d}",
                               description=f"campaign {spec.name}, run {i} ({what}): {spec.worst_metric} = "
                                           f"{_fmt(value)} {ALL_METRICS[spec.worst_metric][0]}"
                                           f"{' (failed)' if failed[i] else ''}; plant {spec.plant}")
        path = out / "worst" / f"{rank:02d}_run{i:05d}.toml"
        write_atomic(path, dump_scenario(s))
        worst_files.append((i, path, value))

    buf = io.StringIO()
    params = list(spec.parameters)
    metrics = list(ALL_METRICS)
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["run", *params, *metrics, "failed"])
    for i in order:
        w.writerow([i, *[spec.runs[i].params[p] for p in params], *[repr(rows[i][m]) for m in metrics], int(failed[i])])
    write_atomic(out / "runs.csv", buf.getvalue())
    write_atomic(out / "percentiles.json", json_text(table))
    rule = spec.rule
    lines = [f"# Campaign {spec.name}", "", spec.description, "",
             f"{len(order)} runs ({spec.kind}, plant {spec.plant}); failed: {n_fail} "
             f"(rule: {rule.metric} non-finite or > {_fmt(rule.limit)} {ALL_METRICS[rule.metric][0]}, "
             f"or more than {rule.max_singular_steps:g} stuck steps)", "",
             markdown_table(table), "", "Worst runs (scenario files in `worst/`):", ""]
    for i, path, value in worst_files:
        given = ", ".join(f"{k} = {_fmt(v)}" for k, v in spec.runs[i].params.items())
        lines.append(f"- run {i}: {spec.worst_metric} = {_fmt(value)}; {given} (`worst/{path.name}`)")
    write_atomic(out / "summary.md", "\n".join(lines) + "\n")
    plots = plot_outputs(spec, rows, failed, out)
    return {"runs": len(order), "failed": n_fail, "table": table, "worst": worst_files, "plots": plots}


def _label(name):
    unit = PARAMETERS.get(name, ALL_METRICS.get(name, ("", "")))[0]
    return f"{name} ({unit})" if unit else f"{name} (-)"


def plot_outputs(spec, rows, failed, out):
    """histograms.png (one panel per report metric) and failure_region.png; their paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    order = sorted(rows)
    metrics = spec.report_metrics
    cols = min(3, len(metrics))
    nrows = math.ceil(len(metrics) / cols)
    fig, axes = plt.subplots(nrows, cols, figsize=(4.2 * cols, 3.2 * nrows), squeeze=False)
    for ax, m in zip(axes.ravel(), metrics):
        values = np.array([rows[i][m] for i in order], dtype=float)
        finite = values[np.isfinite(values)]
        if finite.size:
            ax.hist(finite, bins=40, color="C0")
        bad = values.size - finite.size
        ax.set(xlabel=_label(m), ylabel="runs", title=f"{m}" + (f" ({bad} non-finite)" if bad else ""))
    for ax in axes.ravel()[len(metrics):]:
        ax.axis("off")
    fig.suptitle(f"campaign {spec.name}: {len(order)} runs, plant {spec.plant}")
    fig.tight_layout()
    hist = out / "histograms.png"
    fig.savefig(hist, dpi=100)
    plt.close(fig)
    paths = [hist]
    if len(spec.plot) == 2:
        px, py = spec.plot
        x = np.array([spec.runs[i].params[px] for i in order], dtype=float)
        y = np.array([spec.runs[i].params[py] for i in order], dtype=float)
        f = np.array([failed[i] for i in order])
        fig, ax = plt.subplots(figsize=(6.4, 4.8))
        ax.scatter(x[~f], y[~f], s=12, c="C0", label=f"pass ({int((~f).sum())})")
        ax.scatter(x[f], y[f], s=28, c="C3", marker="x", label=f"fail ({int(f.sum())})")
        ax.set(xlabel=_label(px), ylabel=_label(py),
               title=f"{spec.name}: failure region ({spec.rule.metric} > {_fmt(spec.rule.limit)} or stuck)")
        ax.legend(loc="best")
        fig.tight_layout()
        region = out / "failure_region.png"
        fig.savefig(region, dpi=100)
        plt.close(fig)
        paths.append(region)
    return paths
