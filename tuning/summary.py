"""What the tuner prints: its summary tables (every column with its unit) and the full requirement table.

The metric columns take their names and units from the simulator's table
(`verify.sim.summary.SUMMARY`), so "TV omega [rad/s]" means the same here and there; "chattering" is
only the requirement metric (wheel surface-speed total variation per second, m/s per s). How the IPOPT
runs ended is one line (`tuning.ipopt.status_line`), not a status per run.
"""
from derivations.symbols import GAIN_NAMES
from verify.sim.summary import SUMMARY

REQ_HEADER = ["requirement", "kind", "unit", "bound", "before (start gains)", "after (tuned)", "margin", "result"]
RE_EVALUATION = ("ss_peak", "pos_err_0.6", "peak_wheel_speed", "tv_w", "saturated_steps")
"""Metrics of the exact re-evaluation table, in `verify.sim.summary.SUMMARY`'s names and units."""
DIMENSIONLESS = "[-]"


def table(rows, header):
    """A plain-text table: the header, a rule, the rows (each cell left-aligned to its column).

    Examples
    --------
    >>> print(table([["ab", 1]], ["name", "x"]))
    name  x
    ----  -
    ab    1
    """
    widths = [max(len(str(r[i])) for r in [header] + rows) for i in range(len(header))]
    lines = ["  ".join(str(c).ljust(w) for c, w in zip(header, widths))]
    lines.append("  ".join("-" * w for w in widths))
    lines += ["  ".join(str(c).ljust(w) for c, w in zip(r, widths)) for r in rows]
    return "\n".join(lines)


def metric_column(name):
    """(header "label [unit]", scale from the metric's own unit) of a `verify.sim.metrics` metric, as
    the simulator prints it.

    Examples
    --------
    >>> metric_column("ss_peak"), metric_column("tv_w")
    (('ss peak [mm]', 1000.0), ('TV omega [rad/s]', 1.0))
    """
    label, unit, scale = next((label, unit, scale) for key, label, unit, scale in SUMMARY if key == name)
    return f"{label} [{unit}]", scale


def run_summary(result, results, seconds, out, ipopt_line):
    """The printed summary of a tuning run: the tuned gains, the IPOPT runs (``results``) and how they
    ended (``ipopt_line``), the exact re-evaluation, the targets, the mean costs and the time
    (``seconds``: build, IPOPT, total)."""
    g = result["gains"]
    lines = ["", f"tuned {result['law']}/{result['reaching']}: " + ", ".join(f"{k}={g[k]:.4g}" for k in GAIN_NAMES)]
    est = result.get("estimator") or {}
    if est.get("tuned"):
        lines.append("tuned online estimator (with the gains): " +
                     ", ".join(f"{k}={est['params'][k]:.6g}" for k in est["tuned"]))
    requirements = "requirements" in result
    value = "surrogate score" if requirements else "model cost"
    rows = [[f"{n + 1}", r["iterations"], f"{r['cost']:.5g}", f"{r['seconds']:.1f}"] for n, r in enumerate(results)]
    lines += ["", table(rows, ["polish" if requirements else "start", "iterations", f"{value} {DIMENSIONLESS}",
                               "time [s]"])]
    if ipopt_line:
        lines.append(ipopt_line)
    columns = [metric_column(name) for name in RE_EVALUATION]
    rows = []
    for part in ("scenarios", "heldout"):
        for name, e in result[part].items():
            b, a = e["before"], e["after"]

            def pair(key, scale=1.0, fmt=".3g"):
                return f"{b[key] * scale:{fmt}} -> {a[key] * scale:{fmt}}"

            rows.append([name + (" (held out)" if part == "heldout" else ""), pair("cost", fmt=".4g")] +
                        [pair(key, scale, ".0f" if key == "saturated_steps" else ".3g")
                         for key, (_, scale) in zip(RE_EVALUATION, columns)])
    lines += ["", "exact (unsmoothed) re-evaluation, each cell untuned -> tuned:",
              table(rows, ["scenario", f"cost {DIMENSIONLESS}"] + [header for header, _ in columns])]
    if not result["heldout"]:
        lines.append("held-out runs: none named (add --heldout FILE ... to check the gains on runs they were not "
                     "tuned on)")
    rows = [[n, t["what"], f"{t['goal'] * 1000:g}", f"{t['before'] * 1000:.4g}", f"{t['after'] * 1000:.4g}",
             "yes" if t["met"] else "NO"] for n, t in result["targets"].items()]
    if rows:
        lines += ["", "targets (the paper's goals on the named target runs):",
                  table(rows, ["run", "what", "goal [mm]", "untuned [mm]", "tuned [mm]", "met"])]
    c = result["cost_exact"]
    held = (f"; held out {c['heldout_before']:.5g} -> {c['heldout_after']:.5g}" if result["heldout"] else "")
    t_build, t_solve, t_total = seconds
    lines += ["", f"mean exact cost: tuning set {c['before']:.5g} -> {c['after']:.5g}{held}",
              f"time: build {t_build:.1f} s, IPOPT {t_solve:.1f} s, total {t_total:.1f} s; wrote {out}"]
    return "\n".join(lines)


def requirement_rows(result):
    rows = []
    for q in result["requirements"]:
        rows.append([q["requirement"], q["kind"], q["unit"], f"{q['bound']:.4g}", f"{q['before']:.4g}",
                     f"{q['after']:.4g}", f"{q['margin_percent']:+.1f} %", "pass" if q["met"] else "FAIL"])
    return rows


def requirement_summary(result, table_path):
    """The requirement part of the printed summary (and of the Markdown table's tail)."""
    lines = ["", "requirements on the exact, unsmoothed law (margin = (bound - after) / bound):",
             table(requirement_rows(result), REQ_HEADER)]
    a = result["audit"]
    if a.get("samples"):
        lines.append(f"dominance audit: {a['samples']} random gain sets; "
                     + (f"{a['dominating']} beat the tuned gains on every requirement" if a["dominated"]
                        else "none beats the tuned gains on every requirement")
                     + (" (the best such sample was adopted)" if a.get("adopted_dominating_sample") else ""))
    flags = result["bound_flags"]
    lines.append("gains within 1 % of a bound: " + (", ".join(f"{f['gain']}={f['value']:.4g} ({f['side']} bound "
                                                             f"{f['bound']:.4g})" for f in flags) or "none"))
    for name, p in result.get("physical_limit", {}).items():
        lines.append(f"physical limit ({name}): minimum time {p['min_time_pose']:.3f} s to the pose, "
                     f"{p['min_time_position']:.3f} s to the position; tuned settle {p['settle_time']:.3f} s = "
                     f"{p['settle_over_min_time_pose']:.2f}x the pose limit")
    front = result.get("pareto")
    if front:
        mark = front.get("written_row")
        lines += ["", f"Pareto front ({len(front['rows'])} of {front['pool_size']} exactly evaluated sets; "
                  "--pick K writes row K" + (f"; row {mark} is the written gains" if mark is not None else
                                             "; the written gains are not on it") + "):",
                  table([[str(n), f"{q['transient']:.3f}", f"{q['chattering']:.3g}", f"{q['robustness'] * 1000:.3g}"]
                         for n, q in enumerate(front["rows"])],
                        ["row", front["labels"][0], front["labels"][1], front["labels"][2] + " [mm]"])]
    eps = result.get("epsilon_front")
    if eps:
        lines += ["", f"epsilon-constraint trade-off: the best {eps['objective']} with {eps['constrained']} <= bound "
                  "(and every other hard requirement; exact law):",
                  table([[f"{q['bound']:.4g}", f"{q['constrained']:.4g}", f"{q['objective']:.4g}",
                          "yes" if q["feasible"] else "NO (a hard requirement missed)"] for q in eps["rows"]],
                        [f"bound [{eps['constrained_unit']}]", f"{eps['constrained']} [{eps['constrained_unit']}]",
                         f"{eps['objective']} [{eps['objective_unit']}]", "feasible"])]
    lines.append(f"full table: {table_path}")
    return "\n".join(lines)


def requirement_markdown(result):
    """The full requirement table as Markdown (written beside the gains file)."""
    g = result["gains"]
    lines = [f"# Requirements: {result['law']}/{result['reaching']}", "",
             "Values on the exact, unsmoothed law (verify.sim.simulate); margin = (bound - after) / bound.", "",
             "tuned gains: " + ", ".join(f"{k} = {g[k]:.6g}" for k in GAIN_NAMES), "",
             "| " + " | ".join(REQ_HEADER) + " |", "|" + "---|" * len(REQ_HEADER)]
    lines += ["| " + " | ".join(r) + " |" for r in requirement_rows(result)]
    return "\n".join(lines) + "\n" + requirement_summary(result, "this file").split("\n", 3)[-1] + "\n"


def reaching_table(requirements, compared):
    """The ``--reaching all`` comparison: each requirement's value (in its unit) under each law's tuned gains."""
    laws = list(compared)
    rows = [[q.label, q.kind, q.unit, f"{q.bound:.4g}"] + [f"{compared[f]['values'][q.label]:.4g}" for f in laws]
            for q in requirements]
    rows.append(["score (max normalised soft; > 1e3: a hard one missed)", "", DIMENSIONLESS, ""] +
                [f"{compared[f]['score']:.4g}" for f in laws])
    return ("\nreaching laws compared (exact law, same requirements, scenarios and search):\n"
            + table(rows, ["requirement", "kind", "unit", "bound"] + laws))
