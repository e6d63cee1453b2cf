"""The paper reproduction's report: the numbers of one run as plain data, rendered by a Markdown template.

`context` turns a `Reproduction` (what `verify.paper.reproduce` simulated) into one dict per section
of ``templates/reproduction.md.j2`` (setting, fits, headline, vehicle, figures, metrics, limit):
numbers, names and flags only, every derived number computed here. The prose, and which sentence a
flag selects, lives in the template; `render` fills it (`common.templates`).
"""
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from common.templates import render as render_template
from derivations.gains import Gains
from verify.sim.metrics import METRICS, STEADY_STATE

from .fits import (
    ADMISSIBLE_DEV,
    CHECK_RATE,
    FIT_DURATION,
    GAIN_GRID,
    KANAYAMA_GRID,
    LAWS,
    NOSLIP_CLAIMS,
    PAPER_CLAIMS,
    SIGMA_GRID,
    SLIP_FIT_DURATION,
    amplitude,
    bases_start,
    start_error,
)

TEMPLATES = Path(__file__).resolve().parent / "templates"
CLAIM_UNITS = {"pos_err_0.6": " m", "settle_2mm": " s"}
"""Unit suffix of each no-slip claim in the tables (the heading claims are in deg)."""


@dataclass
class Reproduction:
    """What one reproduction run found: the fits, the comparison runs' metrics and the extra checks.

    ``paper`` and ``vehicle`` map a run name (``noslip/paper``, ``slip/exact``, ...) to its metrics
    (`verify.sim.metrics.METRICS`); ``batch`` holds the paper cases' signals in the order of
    ``paper``; ``fit`` and ``vehicle_fit`` are `verify.paper.fits.fit_gains` results.
    """

    fit: dict
    kanayama: object
    n_kanayama: int
    sigma: float
    paper: dict
    batch: object
    vehicle_fit: dict
    vehicle_kanayama: object
    vehicle: dict
    paper_gains_on_vehicle: dict
    figures: list
    substeps: dict
    vehicle_scenario: object
    limit: dict


def _gains(g):
    return {k: float(v) for k, v in g.as_dict().items()}


def _claim_rows(results):
    """Each no-slip headline claim of the paper beside our three laws."""
    return [{"label": PAPER_CLAIMS[k][1], "paper": PAPER_CLAIMS[k][0], "unit": CLAIM_UNITS.get(k, " deg"),
             "values": [results[f"noslip/{v}"][k] for v in LAWS]} for k in NOSLIP_CLAIMS]


def _amplitudes(results):
    return {name.split("/")[1]: amplitude(m) for name, m in results.items() if name.startswith("slip/")}


def _ratio(a, b):
    return a / b if b > 0 else math.inf


def _fits(r):
    fit, kan = r.fit, r.kanayama
    m = fit["all"]
    per_c = []
    for c, j in fit["per_c"]:
        row = {"c": c, "admissible": j is not None}
        if j is not None:
            g = fit["grid"][j]
            row.update(xi=float(g[0]), k=float(g[2]), alpha=float(g[4]), beta=float(g[5]),
                       **{k: float(m[k][j]) for k in NOSLIP_CLAIMS})
        per_c.append(row)
    return {"grid": {k: list(v) for k, v in GAIN_GRID.items()}, "n": fit["n"], "checked": fit["checked"],
            "admissible": fit["admissible"], "duration": FIT_DURATION, "check_rate": CHECK_RATE,
            "admissible_change_pct": 100 * (math.exp(ADMISSIBLE_DEV) - 1), "gains": _gains(fit["gains"]),
            "best_score": fit["best_score"], "lowest_score": float(np.min(fit["score"])),
            "tenth_score": float(np.sort(fit["score"])[min(9, fit["n"] - 1)]), "per_c": per_c,
            "kanayama": {"n": r.n_kanayama, "grid": {k: list(v) for k, v in KANAYAMA_GRID.items()},
                         "kx": kan.kx, "ky": kan.ky, "ktheta": kan.ktheta},
            "slip": {"first": SIGMA_GRID[0], "last": SIGMA_GRID[-1], "duration": SLIP_FIT_DURATION,
                     "sigma": r.sigma, "angle_deg": math.degrees(math.atan(r.sigma))}}


def _headline(r):
    res, fit, batch, c = r.paper, r.fit, r.batch, r.fit["gains"].c
    amp = _amplitudes(res)
    m = fit["all"]
    j_min = int(np.nanargmin(np.where(np.isfinite(m["pos_err_0.6"]), m["pos_err_0.6"], np.inf)))
    names = list(res)
    turns = {}
    for v in LAWS:
        j = names.index(f"noslip/{v}")
        turns[v] = int(round((np.unwrap(batch.theta[j])[-1] - batch.thetad[j][-1]) / (2 * math.pi)))
    jp = names.index("noslip/paper")
    dth = np.degrees(np.arctan2(np.sin(batch.theta[jp] - batch.thetad[jp]), np.cos(batch.theta[jp] - batch.thetad[jp])))
    k_max = int(np.argmax(np.abs(dth[batch.t <= 1.0])))
    xe0 = start_error(bases_start(), r.sigma)
    co = amp["compensated"]
    return {"claims": _claim_rows(res), "paper": {k: PAPER_CLAIMS[k] for k in ("uncompensated", "compensated")},
            "amplitude": amp, "improvement": _ratio(amp["uncompensated"], co),
            "improvement_exact": _ratio(amp["uncompensated"], amp["exact"]),
            "compensated_reproduced": co > 0 and abs(math.log(co / PAPER_CLAIMS["compensated"][0])) < math.log(1.5),
            "fastest": {"error": float(m["pos_err_0.6"][j_min]), "gains": _gains(Gains(*fit["grid"][j_min])),
                        "admissible": bool(fit["ok"][j_min]),
                        "change_pct": 100 * (math.exp(fit["deviation"][j_min]) - 1)},
            "check_rate": CHECK_RATE, "c": c, "s2_start": -math.pi / 4 + math.sqrt(0.5) * c,
            "heading_peak_deg": float(abs(dth[k_max])), "heading_peak_t": float(batch.t[k_max]), "turns": turns,
            "kanayama_peak_wheel_speed": res["noslip/kanayama"]["peak_wheel_speed"],
            "slip_angle_deg": math.degrees(math.atan(r.sigma)),
            "start": {"xe0": xe0, "denominator": 1 + c * xe0, "singular": 1 + c * xe0 < 0,
                      "c_bound": -1 / xe0 if xe0 != 0 else math.inf,
                      "exact_singular_steps": int(res["slip/exact"]["singular_steps"]),
                      "exact_settle": res["slip/exact"]["settle_2mm"], "vehicle_c": r.vehicle_fit["gains"].c}}


def _vehicle(r):
    batch = r.batch
    early = batch.t <= 0.6
    turn = abs(math.radians(45.0) + 0.6)  # from +45 deg to theta_d(0.6) = -0.6 rad
    (x0, y0, _), _ref0 = bases_start()
    dist = math.hypot(math.sin(0.6) - x0, math.cos(0.6) - y0)
    rows = [{"name": name, "pos_err_0.6": m["pos_err_0.6"], "head_err_1.0": m["head_err_1.0"],
             "settle_2mm": m["settle_2mm"], "amplitude": amplitude(m), "saturated_steps": int(m["saturated_steps"]),
             "singular_steps": int(m["singular_steps"])} for name, m in r.paper_gains_on_vehicle.items()]
    kan = r.vehicle_kanayama
    return {"peak_wheel_speed": r.paper["noslip/paper"]["peak_wheel_speed"],
            "v_peak": float(np.max(np.abs(batch.v[0][early]))), "w_peak": float(np.max(np.abs(batch.w[0][early]))),
            "turn": turn, "turn_time": turn / 5.0, "distance": dist, "distance_time": dist / 2.5,
            "best_error": min(r.vehicle[f"noslip/{v}"]["pos_err_0.6"] for v in LAWS), "paper_gains": rows,
            "gains": _gains(r.vehicle_fit["gains"]), "kanayama": {"kx": kan.kx, "ky": kan.ky, "ktheta": kan.ktheta},
            "claims": _claim_rows(r.vehicle), "amplitude": _amplitudes(r.vehicle)}


def _metrics(r):
    keys = list(METRICS)
    header = [f"{k} ({METRICS[k][0]})" if METRICS[k][0] else k for k in keys]
    tables = [{"title": title, "rows": [{"name": n, "values": [m[k] for k in keys]} for n, m in table.items()]}
              for title, table in (("Paper cases (1 kHz, no limit)", r.paper),
                                   ("Vehicle defaults (100 Hz, 2.5 m/s, re-fitted gains)", r.vehicle))]
    return {"header": header, "tables": tables}


def _limit(r):
    vehicle, pose = r.vehicle_scenario.vehicle, r.limit["pose"]
    rows = [("exact law, committed tuned gains (tuning/gains.json)", r.limit["tuned_settle"])]
    rows += [(f"{v} law, gains fitted above for the vehicle", r.vehicle[f"noslip/{v}"]["settle_2mm"]) for v in LAWS]
    return {"wheel_radius": vehicle.wheel_radius, "track_width": vehicle.track_width,
            "wheel_speed_limit": vehicle.wheel_speed_limit, "pose": pose, "position": r.limit["position"],
            "rows": [{"label": label, "settle": settle, "ratio": settle / pose if math.isfinite(settle) else None}
                     for label, settle in rows]}


def context(r):
    """The template's context: one dict of plain data per section of the report."""
    return {"steady_state": STEADY_STATE, "setting": {"substeps": r.substeps, "fit_duration": FIT_DURATION},
            "fits": _fits(r),
            "headline": _headline(r), "vehicle": _vehicle(r), "figures": list(r.figures), "metrics": _metrics(r),
            "limit": _limit(r)}


def render(r):
    """``reproduction.md`` of a `Reproduction`."""
    return render_template(TEMPLATES, "reproduction.md.j2", context(r))
