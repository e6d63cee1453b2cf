"""Benchmark: the real-time factor of a closed-loop physics run (`verify.physics.run`: MuJoCo plus the
generated C controller, one period at a time) beside the bare ``mj_step`` rate of the same model, the
limit a closed loop cannot beat.

``python -m verify.bench.physics [--seconds 10] [--repeat 3] [SCENARIO.toml]``; registered in `make bench`.
Two baselines step the same MuJoCo model for the same simulated time in the same per-period calls the
closed loop makes (`Robot.advance`), without the controller: with the wheel commands held (a straight
run) and with the closed loop's own wheel commands replayed from its start, which passes through the very
states the loop did, so the same contacts and solver work. The difference to the second is the loop's own
work: the controller calls, the measurements and the log. Each figure is the best of ``--repeat`` wall
times, the three taken in turn in each repeat, so a change of the machine's load reaches all of them.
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


def replay_seconds(scenario, result):
    """(wall time, True if it ended where the loop did) of stepping the model through the wheel commands
    of a closed-loop run (``result``'s ``wl``, ``wr``), from the run's start, one period per command."""
    from verify.physics.closed_loop import start_robot

    sig = result.signals
    robot = start_robot(scenario, float(sig["vd"][0, 0]), float(sig["wd"][0, 0]))
    period = 1.0 / scenario.controller.rate_hz
    commands = list(zip(sig["wl"][0, :-1].tolist(), sig["wr"][0, :-1].tolist(), strict=True))
    t0 = time.perf_counter()
    for left, right in commands:
        robot.command(left, right)
        robot.advance(period)
    seconds = time.perf_counter() - t0
    x, y, _ = robot.pose()
    return seconds, (x, y) == (float(sig["x"][0, -1]), float(sig["y"][0, -1]))


def loop_seconds(scenario):
    """(wall time, result) of the closed-loop physics run of ``scenario`` (compiled controller already built)."""
    from verify.physics import run as physics_run

    t0 = time.perf_counter()
    result = physics_run(scenario)
    return time.perf_counter() - t0, result


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m verify.bench.physics", description=description(__doc__))
    p.add_argument("scenario", nargs="?", default=str(DEFAULT), help="a physics scenario TOML (default: the "
                   "5 m circle on a 10 deg slope)")
    p.add_argument("--seconds", type=option(low=0.1), default=10.0, help="simulated seconds per run (default 10)")
    p.add_argument("--repeat", type=option(integer=True, low=1), default=3, help="runs of each (best counts)")
    args = parse_args(p, argv)
    try:
        import mujoco  # noqa: F401
    except ImportError:
        raise UserError("the physics benchmark needs MuJoCo: pip install -e '.[physics]'") from None
    s = load_scenario(args.scenario).with_(duration=args.seconds, plant="physics")
    loop_seconds(s.with_(duration=0.1))  # warm-up: compiles the controller library, first imports
    loop = bare = replay = float("inf")
    same = True
    for _ in range(args.repeat):
        seconds, result = loop_seconds(s)
        loop = min(loop, seconds)
        bare = min(bare, bare_step_seconds(s, args.seconds))
        seconds, ended_alike = replay_seconds(s, result)
        replay, same = min(replay, seconds), same and ended_alike
    print(f"{s.name}, {args.seconds:g} s simulated at {s.controller.rate_hz:g} Hz, best of {args.repeat}")
    rows = (("bare mj_step, commands held", bare), ("bare mj_step, loop's commands replayed", replay),
            ("closed loop (verify.physics)", loop))
    for label, seconds in rows:
        print(f"  {label:39s} {seconds:7.3f} s wall   real-time factor {args.seconds / seconds:6.1f}x")
    print(f"  closed loop / bare rate: {bare / loop:.2f}x (commands held), {replay / loop:.2f}x (replayed"
          + ("" if same else "; the replay did not end where the loop did: not the same states") + ")")
    return 0


if __name__ == "__main__":
    sys.exit(run(main))
