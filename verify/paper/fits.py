"""The runs of the paper reproduction: the searches for what the paper does not give, and the comparison runs.

The paper gives neither gains nor slip, so both are searched here on documented grids with a
stated rule: `fit_gains` and `fit_kanayama` against the paper's no-slip claims (`PAPER_CLAIMS`, the
only numbers typed in), `fit_slip` against its uncompensated amplitude. `paper_runs` builds the
eight comparison runs, `run_named` simulates them, `substep_check` and `physical_limit` add the
integration check and the minimum-time intercept the report quotes. Progress goes to stderr.
"""
import itertools
import math
import sys
import time

import numpy as np
import sympy as sp

from derivations.error_dynamics import tracking_error
from derivations.gains import Gains, load_gains
from derivations.symbols import X_d, X_p, Y_d, Y_p, theta_d, theta_p
from derivations.symbols import sigma as s_sym
from tuning.gains_file import SHIPPED_GAINS
from tuning.physical_limit import scenario_minimum_time
from verify.sim.kanayama import KanayamaGains
from verify.sim.metrics import batch_metrics
from verify.sim.scenario import SCENARIO_DIR, load_scenario
from verify.sim.simulate import simulate_batch
from verify.sim.slip_profiles import Profile

PAPER_CLAIMS = {
    # metric: (paper value, where the paper says it)
    "pos_err_0.6": (0.002, "no slip: position error 0.002 m within 0.6 s (Sec. 4.1, Fig. 7)"),
    "head_err_0.6": (1.5, "no slip: heading error 1.5 deg within 0.6 s (Sec. 4.1, Fig. 5)"),
    "head_err_1.0": (0.05, "no slip: heading error 0.05 deg within 1 s (Sec. 4.1, Fig. 5)"),
    "settle_2mm": (0.6, "no slip: within 0.002 m from 0.6 s on (Sec. 4.1, Figs. 3, 4, 7)"),
    "uncompensated": (0.065, "slip, no compensation: periodic error amplitude 0.065 m (Fig. 12)"),
    "compensated": (0.03, "slip, with compensation (Eq. 26): error about 0.03 m (Fig. 15)"),
}
NOSLIP_CLAIMS = ("pos_err_0.6", "head_err_0.6", "head_err_1.0", "settle_2mm")
LAWS = ("paper", "exact", "kanayama")
"""The three laws of the comparison tables: the paper's, the derivation's exact one, Kanayama's."""

# The search grids (documented in the report). xi1 = xi2 and k1 = k2: the paper treats both
# surfaces alike and its claims cannot separate them.
GAIN_GRID = {"xi": (0.1, 0.3, 1.0, 3.0), "k": (1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0),
             "c": (2.0, 3.0, 4.0, 6.0, 8.0, 10.0),
             "alpha": (1.1, 2.0), "beta": (0.1, 0.5, 0.9)}
KANAYAMA_GRID = {"kx": (2.0, 5.0, 10.0, 20.0, 50.0), "ky": (10.0, 25.0, 64.0, 100.0, 400.0), "zeta": (0.5, 1.0, 2.0)}
SIGMA_GRID = tuple(round(0.01 * i, 2) for i in range(1, 61))
FIT_DURATION = 3.0      # s: the no-slip claims are at 0.6 s and 1 s; settling is capped at this
SLIP_FIT_DURATION = 10.0  # s: the steady-state window of `verify.sim.metrics` is the last third of it
CHECK_RATE = 5000.0     # Hz: re-run of the best candidates, to reject rate-dependent (chaotic) fits
ADMISSIBLE_DEV = 0.1    # max |ln(metric at 1 kHz / metric at 5 kHz)| of an admissible candidate
N_CHECK = 20


def progress(msg):
    """One progress line on stderr (the paper reproduction's and the online-estimation study's)."""
    print(msg, file=sys.stderr, flush=True)


def base_scenarios():
    """The shipped paper scenarios (trajectory, start, rate, vehicle); gains and slip are set here."""
    names = ("paper_noslip_circle", "paper_slip_uncompensated", "paper_slip_compensated", "paper_slip_exact")
    return {n: load_scenario(SCENARIO_DIR / f"{n}.toml") for n in names}


def _capped(m, k):
    """A metric for scoring: a run not settled within the fit window counts as settling at its end."""
    return np.minimum(m[k], FIT_DURATION) if k == "settle_2mm" else m[k]


def claim_score(m, keys=NOSLIP_CLAIMS):
    """Sum of squared log ratios ours/paper over the no-slip claims (inf if not finite).

    Examples
    --------
    >>> on_claim = {k: np.array([PAPER_CLAIMS[k][0]]) for k in NOSLIP_CLAIMS}
    >>> float(claim_score(on_claim)[0])
    0.0
    """
    s = sum(np.log(np.maximum(_capped(m, k), 1e-12) / PAPER_CLAIMS[k][0]) ** 2 for k in keys)
    return np.where(np.isfinite(s), s, np.inf)


def _grid_gains():
    rows = itertools.product(GAIN_GRID["xi"], GAIN_GRID["k"], GAIN_GRID["c"], GAIN_GRID["alpha"], GAIN_GRID["beta"])
    return np.array([[xi, xi, k, k, a, b, c] for xi, k, c, a, b in rows])


def _admissible(scenario, gains, m, order, keys=NOSLIP_CLAIMS):
    """Re-run the best candidates at `CHECK_RATE`; keep those whose claim metrics agree."""
    fine = scenario.with_(controller={"rate_hz": CHECK_RATE}, simulation={"substeps": 2})
    m5 = batch_metrics(simulate_batch([fine] * len(order), gains=gains[order]))
    dev = np.max([np.abs(np.log(np.maximum(_capped(m, k)[order], 1e-12) / np.maximum(_capped(m5, k), 1e-12)))
                  for k in keys], axis=0)
    return np.where(np.isfinite(dev), dev, np.inf)


def fit_gains(scenario, label):
    """Grid search of the SMC gains against the paper's no-slip claims.

    Returns
    -------
    dict
        ``gains`` (Gains), ``metrics`` of the chosen run, ``per_c`` best admissible per c,
        ``n`` grid size, ``checked``/``admissible`` counts.
    """
    gains = _grid_gains()
    short = scenario.with_(duration=FIT_DURATION)
    progress(f"[reproduce] {label}: {len(gains)} gain sets at {short.controller.rate_hz:g} Hz")
    m = batch_metrics(simulate_batch([short] * len(gains), gains=gains))
    score = claim_score(m)
    if math.isinf(short.vehicle.wheel_speed_limit):
        order = np.argsort(score, kind="stable")
        per_c_order = [np.argsort(np.where(gains[:, 6] == c, score, np.inf), kind="stable")[:3] for c in GAIN_GRID["c"]]
        fastest = np.argmin(np.where(np.isfinite(m["pos_err_0.6"]), m["pos_err_0.6"], np.inf))
        order = np.unique(np.concatenate([order[:N_CHECK], [fastest]] + per_c_order))
        dev = _admissible(short, gains, m, order)
        ok = np.full(len(gains), False)
        ok[order[dev <= ADMISSIBLE_DEV]] = True
        deviation = np.full(len(gains), np.nan)
        deviation[order] = dev
        checked = len(order)
    else:  # the 100 Hz vehicle case is the real controller, not a continuous-time proxy
        ok = (m["singular_steps"] == 0) & np.isfinite(score)
        deviation = np.full(len(gains), np.nan)
        checked = len(gains)
    masked = np.where(ok, score, np.inf)
    best = int(np.argmin(masked))
    per_c = []
    for c in GAIN_GRID["c"]:
        sel = np.where(gains[:, 6] == c, masked, np.inf)
        j = int(np.argmin(sel))
        per_c.append((c, j if np.isfinite(sel[j]) else None))
    return {"gains": Gains(*gains[best]), "metrics": {k: v[best] for k, v in m.items()}, "all": m,
            "score": score, "per_c": per_c, "grid": gains, "n": len(gains), "checked": checked,
            "admissible": int(ok.sum()), "best_score": float(masked[best]), "deviation": deviation, "ok": ok}


def fit_kanayama(scenario):
    """Grid search of Kanayama's gains (K_theta = 2 zeta sqrt(K_y)) against the same claims."""
    rows = list(itertools.product(*KANAYAMA_GRID.values()))
    short = scenario.with_(duration=FIT_DURATION, controller={"variant": "kanayama"})
    runs = [short.with_(controller={"kanayama": KanayamaGains(kx, ky, 2 * z * math.sqrt(ky))}) for kx, ky, z in rows]
    m = batch_metrics(simulate_batch(runs))
    score = np.where(m["singular_steps"] == 0, claim_score(m), np.inf)
    best = int(np.argmin(score))
    return runs[best].controller.kanayama, len(rows)


def amplitude(m):
    """The paper's "periodic error amplitude": steady-state peak of the X error (Fig. 12)."""
    return m["ss_peak_x"]


def fit_slip(scenario, gains):
    """The constant lateral slip sigma at which the uncompensated law shows the paper's 0.065 m."""
    short = scenario.with_(duration=SLIP_FIT_DURATION, controller={"gains": gains})
    runs = [short.with_(slip={"sigma": Profile("constant", {"value": s})}) for s in SIGMA_GRID]
    progress(f"[reproduce] slip: {len(runs)} sigma values, uncompensated law")
    amp = amplitude(batch_metrics(simulate_batch(runs)))
    target = PAPER_CLAIMS["uncompensated"][0]
    err = np.where(np.isfinite(amp), np.abs(np.log(np.maximum(amp, 1e-12) / target)), np.inf)
    best = int(np.argmin(err))
    return SIGMA_GRID[best], amp


def bases_start():
    """Start pose and reference at t = 0 of the paper's circle."""
    s = load_scenario(SCENARIO_DIR / "paper_slip_compensated.toml")
    return s.initial_pose, s.trajectory.reference(np.array(0.0))


def start_error(start, sigma):
    """X_e at t = 0 in the slip frame of Eq. 20 (from derivations.error_dynamics, not retyped)."""

    f = sp.lambdify((X_p, Y_p, theta_p, X_d, Y_d, theta_d, s_sym), tracking_error(s_sym)[0], "math")
    (x, y, th), ref = start
    return float(f(x, y, th, ref[0], ref[1], ref[2], sigma))


def paper_runs(bases, gains, kan, sigma, rate=None, limit=None):
    """The eight runs of the comparison: no slip (paper law, exact, Kanayama) and slip
    (uncompensated, compensated Eq. 26, paper_fixed, exact, Kanayama)."""
    slip = {"sigma": Profile("constant", {"value": sigma})}
    runs = {}
    ns = bases["paper_noslip_circle"]
    runs["noslip/paper"] = ns
    runs["noslip/exact"] = ns.with_(controller={"variant": "exact"})
    runs["noslip/kanayama"] = ns.with_(controller={"variant": "kanayama"})
    runs["slip/uncompensated"] = bases["paper_slip_uncompensated"]
    runs["slip/compensated"] = bases["paper_slip_compensated"]
    runs["slip/paper_fixed"] = bases["paper_slip_compensated"].with_(controller={"variant": "paper_fixed"})
    runs["slip/exact"] = bases["paper_slip_exact"]
    runs["slip/kanayama"] = bases["paper_slip_uncompensated"].with_(controller={"variant": "kanayama"})
    out = {}
    for name, s in runs.items():
        s = s.with_(controller={"gains": gains, "kanayama": kan})
        if name.startswith("slip/"):
            s = s.with_(slip=slip)
        if rate is not None:  # the vehicle cases: the contract's 10 RK4 substeps per period
            s = s.with_(controller={"rate_hz": rate}, simulation={"substeps": 10})
        if limit is not None:
            s = s.with_(vehicle={"wheel_speed_limit": limit})
        out[name] = s
    return out


def run_named(runs, label):
    """Simulate ``{name: Scenario}`` as one batch: (batch, {name: {metric: float}}, names in batch order)."""
    t0 = time.perf_counter()
    names = list(runs)
    batch = simulate_batch([runs[n] for n in names],
                           progress=lambda f: progress(f"[reproduce] {label}: {100 * f:3.0f} %"))
    progress(f"[reproduce] {label}: {len(names)} runs in {time.perf_counter() - t0:.1f} s")
    m = batch_metrics(batch)
    return batch, {n: {k: float(v[j]) for k, v in m.items()} for j, n in enumerate(names)}, names


def substep_check(runs, fine=10):
    """Largest position difference between the shipped substeps and ``fine`` substeps (short runs)."""
    short = [r.with_(duration=FIT_DURATION) for r in runs]
    a = simulate_batch(short)
    b = simulate_batch([r.with_(simulation={"substeps": fine}) for r in short])
    diff = float(np.max(np.hypot(a.x - b.x, a.y - b.y)))
    return {"substeps": runs[0].simulation.substeps, "fine": fine, "diff": diff}


def physical_limit(scenario):
    """The minimum-time intercept on the vehicle and the 2 mm settle time of the shipped gains.

    The fastest any controller can bring the robot onto the paper's reference from the paper's
    start within the wheel limit (`tuning.physical_limit`), to the exact pose and to the position
    alone (s), and the settle time of the committed tuned gains (`tuning/gains.json`) with the
    exact law on the same vehicle (s).
    """
    progress("[reproduce] minimum-time intercept (CasADi + IPOPT) ...")
    pose = scenario_minimum_time(scenario, "pose").time
    position = scenario_minimum_time(scenario, "position").time
    tuned = load_gains(SHIPPED_GAINS).gains
    run = scenario.with_(controller={"variant": "exact", "reaching": "tanh", "gains": tuned}, duration=5.0)
    tuned_settle = float(batch_metrics(simulate_batch([run]))["settle_2mm"][0])
    return {"pose": pose, "position": position, "tuned_settle": tuned_settle}
