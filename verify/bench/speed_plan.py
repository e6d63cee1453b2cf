"""Benchmark: the convex speed plan (cvxpy + Clarabel, `verify.sim.speed_plan`) on 2,000 path points
beside the classic forward-backward pass on the same points (the independent check of
``tests/forward_backward.py``, loaded from the checkout: the baseline is never the module itself).

``python -m verify.bench.speed_plan [--points 2000] [--repeat 3]``; registered in `make bench`.
The case: the figure-eight (4 m, 0.45 rad/s) on a 10 deg slope with friction 0.4, where the wheel,
friction and speed limits are all active. Prints the best of ``--repeat`` wall times (problem
build + solve; the forward-backward pass is pure Python) and both traversal times.
"""
import argparse
import importlib.util
import sys
import time
from pathlib import Path

from common.cli import parse_args, run
from common.errors import UserError
from common.validate import option
from verify.sim import speed_plan
from verify.sim.scenario import parse_scenario

BASELINE = Path(__file__).resolve().parents[2] / "tests" / "forward_backward.py"
CASE = {"name": "bench_speed_plan", "duration": 30.0,
        "trajectory": {"kind": "figure_eight", "size": 4.0, "omega": 0.45},
        "initial_pose": {"x": 0.0, "y": 0.0, "theta_deg": 45.0}, "controller": {"variant": "exact"},
        "ground": {"slope_deg": 10.0, "friction": 0.4, "downhill_deg": -90.0}}


def _baseline():
    if not BASELINE.is_file():
        raise UserError(f"{BASELINE}: the forward-backward baseline is missing (run from a checkout)")
    spec = importlib.util.spec_from_file_location("forward_backward", BASELINE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _best(repeat, call):
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = call()
        times.append(time.perf_counter() - t0)
    return min(times), out


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m verify.bench.speed_plan", description=__doc__.splitlines()[0])
    p.add_argument("--points", type=option(integer=True, low=3, high=100000), default=2000)
    p.add_argument("--repeat", type=option(integer=True, low=1), default=3)
    args = parse_args(p, argv)
    fb = _baseline()
    sc = parse_scenario(CASE)
    settings = speed_plan.scenario_settings(sc, speed_plan.PlanSettings(n_points=args.points))
    path = speed_plan.path_from_trajectory(sc.trajectory, sc.duration, args.points)
    speed_plan.plan_speed(path, sc.vehicle, sc.ground, settings)  # warm-up: imports, first compilation
    t_plan, plan = _best(args.repeat, lambda: speed_plan.plan_speed(path, sc.vehicle, sc.ground, settings))
    ds = path.s[1:] - path.s[:-1]
    t_fb, fb_time = _best(args.repeat, lambda: fb.forward_backward_time(ds, path.theta, path.kappa, path.v_nom,
                                                                        sc.vehicle, sc.ground, None))
    print(f"speed plan, {args.points} path points (figure-eight, 10 deg, mu 0.4), best of {args.repeat}:")
    print(f"  cvxpy + Clarabel   {t_plan:7.3f} s   traversal {plan.time:.4f} s (target: <= 1 s)")
    print(f"  forward-backward   {t_fb:7.3f} s   traversal {fb_time:.4f} s (baseline, pure Python)")
    print(f"  plan / baseline: {t_plan / t_fb:.1f}x the time, traversal {100 * (plan.time / fb_time - 1):+.3f} %")
    return 0


if __name__ == "__main__":
    sys.exit(run(main))
