"""Benchmark: the real-time factor of a closed-loop physics run (`verify.physics.run`: MuJoCo plus the
generated C controller, one period at a time) beside the bare ``mj_step`` rate of the same model, the
limit a closed loop cannot beat.

``python -m verify.bench.physics [--seconds 10] [--repeat 2] [SCENARIO.toml]``; registered in `make bench`.
The baseline steps the same MuJoCo model for the same simulated time with the wheel commands held, in
the same per-period calls the closed loop makes (`Robot.advance`), so the difference is the loop's own
work: the controller calls, the measurements and the log. Both are the best of ``--repeat`` wall times.
"""
import argparse
import sys
import time
from pathlib import Path

from common.cli import description, parse_args, run
from common.errors import UserError
from common.validate import option
from verify.sim.scenario import load_scenario

DEFAULT = Path(__file__).resolve().parents[1] / "physics" / "scenarios" / "circle5m_slope10deg_uncompensated.toml"


def bare_step_seconds(scenario, seconds):
    """Wall time of ``seconds`` of simulated time of the scenario's MuJoCo model, commands held, stepped in
    the controller's periods (the closed loop's limit)."""
    from verify.physics.model import Robot

    robot = Robot(scenario.vehicle, scenario.ground, scenario.physics)
    robot.reset(scenario.initial_pose, 1.0, 0.0)
    wheel = 1.0 / scenario.vehicle.wheel_radius
    robot.command(wheel, wheel)
    period = 1.0 / scenario.controller.rate_hz
    t0 = time.perf_counter()
    for _ in range(int(round(seconds / period))):
        robot.advance(period)
    return time.perf_counter() - t0


def loop_seconds(scenario):
    """Wall time of the closed-loop physics run of ``scenario`` (compiled controller already built)."""
    from verify.physics import run as physics_run

    t0 = time.perf_counter()
    physics_run(scenario)
    return time.perf_counter() - t0


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m verify.bench.physics", description=description(__doc__))
    p.add_argument("scenario", nargs="?", default=str(DEFAULT), help="a physics scenario TOML (default: the "
                   "5 m circle on a 10 deg slope)")
    p.add_argument("--seconds", type=option(low=0.1), default=10.0, help="simulated seconds per run (default 10)")
    p.add_argument("--repeat", type=option(integer=True, low=1), default=2, help="runs of each (best counts)")
    args = parse_args(p, argv)
    try:
        import mujoco  # noqa: F401
    except ImportError:
        raise UserError("the physics benchmark needs MuJoCo: pip install -e '.[physics]'") from None
    s = load_scenario(args.scenario).with_(duration=args.seconds, plant="physics")
    loop_seconds(s.with_(duration=0.1))  # warm-up: compiles the controller library, first imports
    loop = min(loop_seconds(s) for _ in range(args.repeat))
    bare = min(bare_step_seconds(s, args.seconds) for _ in range(args.repeat))
    print(f"{s.name}, {args.seconds:g} s simulated at {s.controller.rate_hz:g} Hz, best of {args.repeat}")
    print(f"  bare mj_step (commands held)  {bare:7.3f} s wall   real-time factor {args.seconds / bare:6.1f}x")
    print(f"  closed loop (verify.physics)  {loop:7.3f} s wall   real-time factor {args.seconds / loop:6.1f}x")
    print(f"  closed loop / bare rate: {bare / loop:.2f}x")
    return 0


if __name__ == "__main__":
    sys.exit(run(main))
