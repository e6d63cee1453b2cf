"""The bad input a user with their own robot meets first, through the ``asmc`` command: each gives one
line ``error: ...`` and exit 2, naming what to change, or succeeds where an option asks for it.

Each command runs the console script's code (`asmc.cli.dispatch` under `common.cli.run`) in this process,
from the robot's folder (tests/test_cli.py starts the installed script itself).

The robot: 0.15 m wheels, 0.55 m track, 20 Hz; its log simulated with known slip."""
import json
from pathlib import Path

import pytest

from tests.conftest import run_main
from verify.sim.scenario import dump_scenario, parse_scenario

ROBOT = {"name": "field_robot", "duration": 12.0, "trajectory": {"kind": "figure_eight", "size": 2.0, "omega": 0.3},
         "initial_pose": {"x": 0.0, "y": 0.0, "theta_deg": 45.0},
         "controller": {"variant": "exact", "reaching": "tanh", "rate_hz": 20.0},
         "slip": {"sigma": {"kind": "constant", "value": 0.05}, "i_L": {"kind": "constant", "value": 0.04},
                  "i_R": {"kind": "constant", "value": 0.02}},
         "vehicle": {"wheel_radius": 0.15, "track_width": 0.55, "wheel_speed_limit": 2.0},
         "simulation": {"noise_std": 0.001}}
SEVEN = {"xi1": 2.0, "xi2": 1.0, "k1": 1.5, "k2": 2.0, "alpha": 1.2, "beta": 0.5, "c": 1.5}
IDENTIFY = ["--sigma-model", "constant", "--icr-expansion", "1", "--bootstrap", "0"]


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    """robot.toml, its log run.csv, and every bad variant of them a case below names."""
    from verify.sim import simulate

    d = tmp_path_factory.mktemp("robot")
    (d / "robot.toml").write_text(dump_scenario(parse_scenario(ROBOT)))
    text = (d / "robot.toml").read_text()
    (d / "typo.toml").write_text(text.replace("duration = ", "durration = "))
    (d / "negative_rate.toml").write_text(text.replace("rate_hz = 20.0", "rate_hz = -20.0"))
    assert simulate.main([str(d / "robot.toml"), "--log", str(d / "run.csv")]) == 0  # 1 mm, 1 mrad pose noise
    lines = (d / "run.csv").read_text().splitlines()
    nan = list(lines)
    nan[40] = ",".join([nan[40].split(",")[0], "nan", *nan[40].split(",")[2:]])
    (d / "nan.csv").write_text("\n".join(nan) + "\n")
    unsorted = list(lines)
    unsorted[60], unsorted[61] = unsorted[61], unsorted[60]
    (d / "unsorted.csv").write_text("\n".join(unsorted) + "\n")
    (d / "tabs.csv").write_text("\n".join(lines).replace(",", "\t") + "\n")
    (d / "bare_gains.json").write_text(json.dumps(SEVEN))
    (d / "hand_gains.json").write_text(json.dumps({"law": "exact", "reaching": "tanh", "gains": SEVEN}))
    return d


CASES = [  # (id, arguments after asmc, exit code, words the one error line (or the output) must hold)
    ("typo in a scenario key", ["simulate", "typo.toml"], 2, ["typo.toml", "durration", "unknown key"]),
    ("negative rate", ["simulate", "negative_rate.toml"], 2, ["controller.rate_hz", "must be > 0", "-20"]),
    ("missing file", ["simulate", "absent.toml"], 2, ["absent.toml", "cannot read"]),
    ("NaN row", ["identify", "nan.csv", "--template", "robot.toml", *IDENTIFY], 2,
     ["line 41, column x", "not a finite number", "--drop-nonfinite"]),
    ("NaN row, --drop-nonfinite", ["identify", "nan.csv", "--template", "robot.toml", *IDENTIFY, "--drop-nonfinite"],
     0, ["dropped 1 row holding NaN or inf", "wrote nan_slip.toml"]),
    ("unsorted time", ["identify", "unsorted.csv", "--template", "robot.toml", *IDENTIFY], 2,
     ["line 62, column t", "time not strictly increasing", "--sort"]),
    ("unsorted time, --sort", ["identify", "unsorted.csv", "--template", "robot.toml", *IDENTIFY, "--sort"], 0,
     ["moved 1 row out of time order", "wrote unsorted_slip.toml"]),
    ("tab-separated log", ["identify", "tabs.csv", "--template", "robot.toml", *IDENTIFY], 0,
     ["read as tab-separated", "wrote tabs_slip.toml"]),
    ("no template", ["identify", "run.csv", *IDENTIFY], 2, ["no vehicle", "--template", "--wheel-radius"]),
    ("seven gains alone", ["codegen", "--gains", "bare_gains.json", "--out", "c_bare"], 2,
     ["bare_gains.json", "the gains need the law", '"law": "exact"']),
    ("seven gains with their law", ["codegen", "--gains", "hand_gains.json", "--out", "c_hand"], 0,
     ["files to c_hand: antislip_smc.h"]),
]


def _asmc(argv, folder, capsys, monkeypatch):
    """(exit code, stdout, stderr) of ``asmc ARGV`` run in ``folder``."""
    from asmc.cli import dispatch

    monkeypatch.chdir(folder)
    return run_main(dispatch, argv, capsys)


@pytest.mark.parametrize("argv, code, words", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_input_is_one_line_or_the_option_accepts_it(folder, argv, code, words, capsys, monkeypatch):
    returncode, out, err = _asmc(argv, folder, capsys, monkeypatch)
    assert returncode == code, (returncode, out[-2000:], err[-2000:])
    assert "Traceback" not in err
    if code:
        assert err.startswith("error: ") and err.count("\n") == 1 and not out, err
        text = err
    else:
        text = out + err
    missing = [w for w in words if w not in text]
    assert not missing, f"{missing} not in: {text[-2000:]}"
    if code and argv[0] == "identify":
        assert not list(folder.glob(f"{Path(argv[1]).stem}_slip.toml")), "a refused log wrote its scenario"


def test_identified_slip_of_the_accepted_logs_is_the_truth(folder, capsys, monkeypatch):
    """What the options accepted is still the robot's log: each scenario holds the simulated slip."""
    from verify.sim.scenario import load_scenario

    for stem in ("nan", "unsorted", "tabs"):
        path = folder / f"{stem}_slip.toml"
        if not path.exists():  # its case ran on another xdist worker
            argv = ["identify", f"{stem}.csv", "--template", "robot.toml", *IDENTIFY, "--drop-nonfinite", "--sort"]
            assert _asmc(argv, folder, capsys, monkeypatch)[0] == 0
        s = load_scenario(path)
        for key in ("sigma", "i_L", "i_R"):
            assert s.slip[key].params["value"] == pytest.approx(ROBOT["slip"][key]["value"], abs=3e-3), (stem, key)
        assert (s.vehicle.wheel_radius, s.vehicle.track_width, s.controller.rate_hz) == (0.15, 0.55, 20.0)
