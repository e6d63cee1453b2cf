"""``python -m tuning.speed_plan SCENARIO.toml --out plan.csv``: the minimum-time speed profile along the
scenario's path, written as the table a scenario's ``trajectory.speed_plan`` reads.

``[--plot plan.png] [--eta 0.7] [--ltr-max 0.6] [--accel-limit A] [--accel-per-speed K] [--chi X]
[--wheel-use 1] [--start-speed V] [--points N] [--path-duration T]`` plans the path the scenario's trajectory covers
over its duration on the scenario's vehicle and ground (the planner and its model:
`verify.sim.speed_plan`), prints the traversal time and where each limit is active, and writes the
table ``t, s, x, y, theta, v, omega`` (s, m, m, m, rad, m/s, rad/s), one row per path point. The
settings start from the scenario's ``[trajectory.plan]`` table if it has one; an option overrides its
field.
"""
import argparse
import sys

from common.cli import description, parse_args, run
from common.files import check_writable
from common.validate import option
from derivations.slip_model import CHI_MAX, CHI_MIN
from verify.sim.plan_settings import PlanSettings
from verify.sim.scenario import load_scenario
from verify.sim.speed_plan import LIMITS, plan_scenario, write_plan

OPTIONS = {  # option: (PlanSettings field, argparse type, help)
    "--eta": ("eta", option(low=0, low_open=True, high=1), "friction-use fraction eta (default 0.7)"),
    "--ltr-max": ("ltr_max", option(low=0, low_open=True, high=1), "largest load-transfer ratio (default 0.6)"),
    "--accel-limit": ("accel_limit", option(low=0, low_open=True, finite=False),
                      "drive acceleration limit A, m/s^2 (default: controller.accel_limit, else none)"),
    "--accel-per-speed": ("accel_per_speed", option(low=0),
                          "growth k of the drive limit with speed, A + k v, 1/s (default 0)"),
    "--chi": ("chi", option(low=CHI_MIN, high=CHI_MAX),
              "effective-track scale (default: the scenario's estimate.icr_expansion)"),
    "--wheel-use": ("wheel_use", option(low=0, low_open=True, high=1),
                    "share rho of the wheel-speed limit the plan may use (default 1)"),
    "--start-speed": ("start_speed", option(low=0),
                      "v_0 in m/s (default: 0 for a physics run starting at rest, else free)"),
    "--points": ("n_points", option(integer=True, low=3, high=100000), "path points N (default 500)"),
    "--path-duration": ("path_duration", option(low=0, low_open=True),
                        "plan the stretch of path the nominal reference covers in this time, s (default: the "
                        "scenario's duration)"),
}


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m tuning.speed_plan", description=description(__doc__))
    p.add_argument("scenario", help="scenario TOML (trajectory, vehicle, ground)")
    p.add_argument("--out", required=True, help="plan CSV to write (t, s, x, y, theta, v, omega)")
    p.add_argument("--plot", help="PNG of the speed profile, its limits and the path")
    for flag, (name, kind, text) in OPTIONS.items():
        p.add_argument(flag, dest=name, type=kind, help=text)
    args = parse_args(p, argv)
    for out in (args.out, args.plot):
        if out is not None:
            check_writable(out)
    scenario = load_scenario(args.scenario)
    base = scenario.trajectory.plan or PlanSettings()
    given = {name: getattr(args, name) for name, _, _ in OPTIONS.values() if getattr(args, name) is not None}
    plan = plan_scenario(scenario, base.replaced(**given) if given else base)
    write_plan(plan, args.out)
    print(f"traversal {plan.time:.3f} s over {plan.path.s[-1]:.4g} m (nominal {plan.nominal_time:g} s, "
          f"{plan.time / plan.nominal_time:.3f}x); {plan.path.s.size} points, solved in {plan.solve_seconds:.2f} s")
    for limit in LIMITS:
        print(f"  {limit:9s} active: {plan.active_text(limit)}")
    if args.plot:
        from .plots import plot_speed_plan

        plot_speed_plan(plan, scenario.vehicle, scenario.ground, args.plot)
        print(f"wrote {args.out}, {args.plot}")
    else:
        print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(run(main))
