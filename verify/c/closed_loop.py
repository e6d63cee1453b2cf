"""Closed loop in C (``verify/c/sil_src/closed_loop.c``) against the Python simulation (`verify.sim.simulate`).

The C program runs ``asmc_slip_model_evaluate``, ``asmc_control`` and ``asmc_wheel_speeds`` (double
build) at the scenario's rate and steps the plant exactly as `verify.sim.plant` does (ZOH wheel
speeds, RK4 with ``substeps`` substeps, rhs = the slip model's plant: Eq. 8 with the effective track
chi b_w, then Eq. 11 with sigma's heading and speed terms). One RK4 substep and the IMU's gravity on
the plane are generated here by CasADi from the same builders and integrator the simulator and the
tuner use (`derivations.to_casadi.slip_model_plant_casadi`, `derivations.slope_model.plane_gravity`,
`verify.sim.plant.rk4`), so neither model nor integrator is retyped in C.

The controller's slip is the fixed slip model (`codegen.slip_model_scenario`: a scenario's
``[slip.model]`` on its ground, or its heading terms mapped onto a plane), with the chi the
controller believes (``scenario.believed_icr_expansion``); the C plant steps the true chi
(``scenario.true_icr_expansion``), both from `verify.sim.sampler.StepSampler`. Each period the C
side evaluates the model at the gravity of the scenario's plane at the measured heading and at the
reference's speeds, and passes ``track_width * track_scale`` to the wheel speeds; the Python side
believes the heading model at the same heading and speed, and the same model evaluated through
`derivations.slope_model.evaluate_numeric` must give that belief (``belief`` in `compare`). Every
slip `tuning/identify.py` writes is accepted: heading terms across the plane's fall line, which the
slope model has no input for, are removed from the checked scenario and the report says how large
they were. Python hands the C program the scenario's time tables from
`verify.sim.sampler.StepSampler` (reference at the ticks, the controller's slip estimate, pose
noise, true slip at the RK4 nodes) -- what a robot would get from its planner and sensors --
and compares the trajectories: they must agree to 1e-9 over 30 s.

``python -m verify.c.closed_loop [SCENARIO.toml ...] [--duration S]`` prints the deviations;
without files it runs every shipped ``exact``/``tanh`` scenario of ``tuning/scenarios``.
"""
import argparse
import subprocess
import sys
from pathlib import Path

import casadi as ca
import numpy as np

from codegen.casadi_c import mark_unused_parameters
from codegen.cbuild import GENERATED, compile_c, generated_sources
from codegen.slip_model import CONSTANTS
from codegen.slip_model_scenario import representable
from common.cli import run
from common.errors import UserError
from common.files import write_atomic
from derivations import slope_model
from derivations.to_casadi import lambdify_casadi, slip_model_plant_casadi
from verify.sim.plant import rk4
from verify.sim.run_outputs import with_gains
from verify.sim.sampler import StepSampler
from verify.sim.scenario import load_scenario
from verify.sim.simulate import simulate_batch

ROOT = Path(__file__).resolve().parents[2]
SOURCE = Path(__file__).resolve().parent / "sil_src" / "closed_loop.c"
DEFAULT_BUILD = ROOT / "build" / "sil"
TOLERANCE = 1e-9
"""Largest allowed |C - Python| of the pose (m, rad) and of the wheel speeds (rad/s) over the whole run."""
BELIEF_TOLERANCE = 1e-12
"""Largest allowed |slope model - simulator| of the controller's sigma per tick (`compare`'s ``belief``)."""
OUT_COLS = 11
DURATION = 30.0


def substep_casadi():
    """``casadi.Function`` (state[3], wheels[2], nodes[9], vehicle[2], model[6], h) -> state after one RK4 substep.

    nodes = the true (sigma_0, i_L, i_R) at the substep's start, middle and end; model = (chi,
    sigma_cos, sigma_sin, creep_cos, creep_sin, creep_v0) of `derivations.to_casadi.slip_model_plant_casadi`.
    The C program calls it ``substeps`` times per period with consecutive node triples.
    """
    plant = slip_model_plant_casadi()
    state, wheels, nodes = ca.SX.sym("state", 3), ca.SX.sym("wheels", 2), ca.SX.sym("nodes", 9)
    vehicle, model, h = ca.SX.sym("vehicle", 2), ca.SX.sym("model", 6), ca.SX.sym("h")
    nxt = rk4(lambda x, slip: plant(x, wheels, slip, vehicle, model), state, lambda j: nodes[3 * j:3 * j + 3], h, 1)
    return ca.Function("asmc_plant_substep", [state, wheels, nodes, vehicle, model, h], [nxt],
                       ["state", "wheels", "nodes", "vehicle", "model", "h"], ["next"])


def gravity_casadi():
    """``casadi.Function`` (plane[2] = (slope, downhill), heading) -> the IMU's body gravity[3] (`plane_gravity`)."""
    plane, heading = ca.SX.sym("plane", 2), ca.SX.sym("heading")
    f = lambdify_casadi((slope_model.phi_s, slope_model.psi_s, slope_model.theta_p), slope_model.plane_gravity())
    return ca.Function("asmc_plant_gravity", [plane, heading], [ca.vertcat(*f(plane[0], plane[1], heading))],
                       ["plane", "heading"], ["gravity"])


def build(build_dir=DEFAULT_BUILD, c_dir=None):
    """Generate the plant C, compile the closed-loop program (double, strict flags); its path.

    ``c_dir``: a folder written by ``python -m codegen --out`` (default the committed copy).
    """
    build_dir = Path(build_dir)
    plant_dir = build_dir / "plant"
    plant_dir.mkdir(parents=True, exist_ok=True)
    cg = ca.CodeGenerator("asmc_plant.c", {"with_header": True, "casadi_real": "double", "casadi_int": "int",
                                           "with_export": False, "static_aux": True, "prefix": "asmc_plant_cg_"})
    cg.add(substep_casadi())
    cg.add(gravity_casadi())
    cg.generate(str(plant_dir) + "/")
    src = plant_dir / "asmc_plant.c"
    write_atomic(src, mark_unused_parameters(src.read_text(encoding="utf-8")))
    generated = GENERATED if c_dir is None else Path(c_dir)
    return compile_c([*generated_sources(generated), src, SOURCE], build_dir / "closed_loop", "double",
                     include=[plant_dir], generated=generated)


def checked_scenario(scenario):
    """(scenario the C and Python sides run, `codegen.slip_model_scenario.PlaneModel`); `UserError` if unfit."""
    c = scenario.controller
    if (c.variant, c.reaching) != ("exact", "tanh"):
        raise UserError(f"{scenario.name}: controller: the C code implements exact/tanh, not {c.variant}/{c.reaching}")
    if scenario.actuator.active:
        raise UserError(f"{scenario.name}: actuator: the C closed-loop example's wheels follow each command at once "
                        "(no lag, rate limit or delay); drop the [actuator] table")
    return representable(scenario)


def scenario_tables(scenario):
    """The byte stream closed_loop.c reads for ``scenario`` (a `checked_scenario`): the simulator's own tables."""
    scenario, fit = checked_scenario(scenario)
    sampler = StepSampler([scenario])
    n = sampler.n_steps
    v = scenario.vehicle
    head = [n, sampler.substeps, sampler.period, *scenario.controller.gains.as_tuple(), v.wheel_radius,
            v.track_width, v.wheel_speed_limit, *scenario.initial_pose, fit.slope, fit.downhill,
            *fit.model.as_tuple(), float(sampler.icr_expansion[0]), *scenario.slip_heading.coefficients()]
    parts = [np.array(head, dtype=float), sampler.reference_table(0).ravel(), sampler.estimate_table(0).ravel(),
             sampler.noise_table(0).ravel(), sampler.slip_nodes(0).ravel()]
    return np.concatenate(parts).astype(np.float64).tobytes(), n


def run_c(exe, scenario):
    """(N+1, 11) array from the C program: x, y, theta, v, omega, w_left, w_right, code, sigma, track_scale,
    slip-model code."""
    data, n = scenario_tables(scenario)
    proc = subprocess.run([str(exe)], input=data, capture_output=True)
    if proc.returncode != 0:
        raise RuntimeError(f"closed_loop failed: {proc.stderr.decode(errors='replace')}")
    return np.frombuffer(proc.stdout, dtype=np.float64).reshape(n + 1, OUT_COLS)


def model_belief(scenario, fit, measured_theta, reference, sigma_0):
    """(sigma, chi) per tick of the fixed model through `derivations.slope_model.evaluate_numeric` (Python side)."""
    gx, gy, _ = slope_model.plane_gravity_numeric()(fit.slope, fit.downhill, measured_theta)
    coef = np.broadcast_to(np.array(fit.model.as_tuple()), (len(measured_theta), len(fit.model.as_tuple()))).copy()
    coef[:, 0] = sigma_0
    sigma, _, chi, _ = slope_model.evaluate_numeric()(gx, gy, reference[:, 3], reference[:, 4], *coef.T,
                                                      *CONSTANTS.values())
    return np.asarray(sigma, dtype=float), np.broadcast_to(np.asarray(chi, dtype=float), sigma.shape)


def compare(exe, scenario):
    """{pose, command, wheels: max |C - Python|, belief, ...} for one scenario.

    ``belief``: max |slope model (NumPy) - simulator| of the controller's sigma and chi per tick, the
    check that the Python side's heading model and the C side's slip model are the same belief;
    ``dropped``: the heading terms the model cannot carry (removed from the run).
    """
    from verify.sim.metrics import steady_peak

    c_out = run_c(exe, scenario)
    scenario, fit = checked_scenario(scenario)
    py = simulate_batch([scenario])
    sampler = StepSampler([scenario])
    measured = py.theta[0] + sampler.noise_table(0)[:, 2]
    sigma, chi = model_belief(scenario, fit, measured, sampler.reference_table(0), sampler.estimate_table(0)[:, 0])
    pose = np.stack([py.x[0], py.y[0], py.theta[0]], axis=1)
    cmd = np.stack([py.v[0], py.w[0]], axis=1)
    wheels = np.stack([py.wl[0], py.wr[0]], axis=1)
    return {"pose": float(np.max(np.abs(c_out[:, :3] - pose))),
            "command": float(np.max(np.abs(c_out[:, 3:5] - cmd))),
            "wheels": float(np.max(np.abs(c_out[:, 5:7] - wheels))),
            "belief": float(max(np.max(np.abs(sigma - py.sigma_est[0])),
                                np.max(np.abs(chi - sampler.icr_expansion_est[0])))),
            "c_sigma": float(np.max(np.abs(c_out[:, 8] - py.sigma_est[0]))),
            "dropped": fit.dropped, "note": fit.note,
            "steps": len(c_out) - 1, "c_errors": int(np.sum(c_out[:, 7] != 0)),
            "slip_errors": int(np.sum(c_out[:, 10] != 0)),
            "c_ss_peak": float(steady_peak(py.t, np.hypot(py.xd[0] - c_out[:, 0], py.yd[0] - c_out[:, 1]))),
            "py_singular": int(np.sum(py.singular[0]))}


QUICK = ("paper_circle_sigma5deg", "circle_large_noisy", "figure8_random_walk")
"""The sample `make test` runs: constant slip; pose noise; random-walk sigma, i_L, i_R."""


def default_scenarios(duration=DURATION, names=None):
    """Shipped exact/tanh scenarios (tuning/scenarios; all, or those in ``names``), ``duration`` s each.

    Online-estimate scenarios are left out: this harness runs the law and the fixed slip model; the
    estimator's closed loops are `verify.c.estimator_sil`'s. So are scenarios with a wheel drive
    (``[actuator]``), which the C example's plant does not model, and the physics plant's files
    (``tuning/scenarios/physics/``: `verify.physics` runs those)."""
    out = []
    for path in sorted((ROOT / "tuning" / "scenarios").rglob("*.toml")):
        s = load_scenario(path)
        if s.estimate.mode == "online" or s.actuator.active or s.plant == "physics":
            continue
        if (s.controller.variant, s.controller.reaching) == ("exact", "tanh") and (names is None or s.name in names):
            out.append(s.with_(duration=duration))
    return out


def plot_deviation(exe, scenario, path):
    """|C - Python| of the pose along one run (log scale), beside the tolerance."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    c_out = run_c(exe, scenario)
    py = simulate_batch([checked_scenario(scenario)[0]])
    fig, ax = plt.subplots(figsize=(8, 4))
    for i, (name, sig) in enumerate((("X", py.x), ("Y", py.y), ("theta", py.theta))):
        ax.semilogy(py.t, np.maximum(np.abs(c_out[:, i] - sig[0]), 1e-18), label=name)
    ax.axhline(TOLERANCE, color="k", ls="--", label=f"tolerance {TOLERANCE:g}")
    ax.set(xlabel="t (s)", ylabel="|C - Python|", title=f"closed loop in C vs verify.sim.simulate: {scenario.name}")
    ax.legend()
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def report(build_dir=DEFAULT_BUILD, scenarios=None, log=print, c_dir=None):
    """Run and print the comparison; True if every scenario is within `TOLERANCE`, None if none ran."""
    scenarios = default_scenarios() if scenarios is None else scenarios
    if not scenarios:
        log("closed loop: no exact/tanh scenarios found; skipped")
        return None
    log(f"closed loop in C vs verify.sim.simulate ({len(scenarios)} scenarios) ...")
    exe = build(build_dir, c_dir)
    ok = True
    log(f"| {'scenario':<34} | steps | max |dpose| | max |dcmd| | max |dwheel| | belief | C errors | Py singular | "
        f"C ss peak mm |")
    log(f"|{'-' * 36}|-------|-------------|------------|--------------|--------|----------|-------------|"
        "--------------|")
    notes = []
    for s in scenarios:
        r = compare(exe, s)
        ok &= (r["pose"] <= TOLERANCE and r["wheels"] <= TOLERANCE and r["c_errors"] == r["py_singular"]
               and r["belief"] <= BELIEF_TOLERANCE and r["slip_errors"] == 0)
        log(f"| {s.name[:34]:<34} | {r['steps']:>5} | {r['pose']:>11.2e} | {r['command']:>10.2e} | "
            f"{r['wheels']:>12.2e} | {r['belief']:>6.0e} | {r['c_errors']:>8} | {r['py_singular']:>11} | "
            f"{r['c_ss_peak'] * 1000:>12.3g} |")
        if r["note"]:
            notes.append(f"{s.name}: {r['note']}")
        if r["dropped"] > 0:
            notes.append(f"{s.name}: heading terms across the fall line (up to {r['dropped']:.3g}) have no gravity "
                         "input in the slip model; checked without them")
    for line in notes:
        log(line)
    png = plot_deviation(exe, scenarios[0], Path(build_dir) / "closed_loop_deviation.png")
    log(f"closed loop: {'pass' if ok else 'FAIL'} (pose and wheel tolerance {TOLERANCE:g} over "
        f"{scenarios[0].duration:g} s, belief {BELIEF_TOLERANCE:g}); program {exe}; plot {png}")
    return ok


def main(argv=None):
    from common import cli
    from common.validate import option

    parser = argparse.ArgumentParser(prog="python -m verify.c.closed_loop", description=__doc__.splitlines()[0])
    parser.add_argument("scenarios", nargs="*", metavar="FILE.toml",
                        help="scenario TOML files (default: shipped exact/tanh ones)")
    parser.add_argument("--duration", type=option(low=0, low_open=True), default=DURATION,
                        help="seconds to run each (default 30)")
    parser.add_argument("--c-dir", type=Path, metavar="DIR",
                        help="C folder written by `python -m codegen --out DIR` (default codegen/generated)")
    parser.add_argument("--gains", type=Path, metavar="GAINS.json",
                        help="run the scenarios with the gains of this gains file (default: each file's own)")
    parser.add_argument("--build-dir", type=Path, default=None,
                        help="where to compile (default build/sil, or DIR/build with --c-dir)")
    args = cli.parse_args(parser, argv)
    if args.c_dir is not None and not (args.c_dir / "antislip_smc.h").is_file():
        raise UserError(f"{args.c_dir}: no antislip_smc.h there; write it with `python -m codegen --out {args.c_dir}`")
    build_dir = args.build_dir or (DEFAULT_BUILD if args.c_dir is None else args.c_dir / "build")
    scenarios = [load_scenario(p).with_(duration=args.duration) for p in args.scenarios] or \
        default_scenarios(args.duration)
    for s in scenarios:  # the C driver has no estimator; verify.c.estimator_sil checks it in closed loop
        if s.estimate.mode == "online":
            raise UserError(f"{s.name}: estimate.mode online: use python -m verify.c.estimator_sil for the estimator")
    scenarios = with_gains(scenarios, args.gains)  # derivations.gains.load_gains; None: each file's own
    ok = report(build_dir, scenarios, c_dir=args.c_dir)
    return 0 if ok in (True, None) else 1


if __name__ == "__main__":
    sys.exit(run(main))
