"""Logs as robots write them (tabs, semicolons, a NaN row, rows out of order, a repeated time) and the
vehicle ``tuning/identify.py`` identifies with: refused with one line naming the option that accepts
the log, or read with one line saying what was dropped or moved."""
import numpy as np
import pytest

from common.errors import UserError
from tuning import identify
from verify.sim.run_log import read_log, write_log

ROWS = 30
HEADER = "t,x,y,theta,omega_L,omega_R"


def _rows():
    return [f"{0.01 * k!r},{0.02 * k!r},0.5,0.1,3.0,{3.0 + k!r}" for k in range(ROWS)]


def _write(path, rows, delimiter=",", header=HEADER):
    path.write_text("\n".join([header] + rows).replace(",", delimiter) + "\n")
    return path


@pytest.mark.parametrize("delimiter, name", [("\t", "tab"), (";", "semicolon")])
def test_tab_and_semicolon_logs_read_as_the_comma_log(tmp_path, delimiter, name):
    comma = read_log(_write(tmp_path / "a.csv", _rows()))
    said = []
    other = read_log(_write(tmp_path / "b.csv", _rows(), delimiter), report=said.append)
    assert all(np.array_equal(comma[k], other[k]) for k in comma)
    assert said == [f"{tmp_path / 'b.csv'}: read as {name}-separated"]


def test_a_nan_row_is_refused_naming_the_option_or_dropped_and_counted(tmp_path):
    rows = _rows()
    rows[7] = rows[7].replace("0.5", "nan", 1)
    rows[9] = rows[9].replace(",3.0,", ",inf,", 1)
    path = _write(tmp_path / "log.csv", ["# logger v2", *rows])
    with pytest.raises(UserError) as err:
        read_log(path)
    assert str(err.value) == (f"{path}: line 10, column y: nan is not a finite number (2 such rows; "
                              "--drop-nonfinite drops them)")  # header, comment, rows 0..7: the file's line 10
    said = []
    data = read_log(path, drop_nonfinite=True, report=said.append)
    assert len(data["t"]) == ROWS - 2 and np.all(np.isfinite(data["omega_L"])) and 0.07 not in data["t"]
    assert said == [f"{path}: --drop-nonfinite: dropped 2 rows holding NaN or inf (first at line 10)"]


def test_rows_out_of_order_are_refused_naming_the_option_or_sorted_and_counted(tmp_path):
    rows = _rows()
    rows[4], rows[5] = rows[5], rows[4]
    path = _write(tmp_path / "log.csv", rows)
    with pytest.raises(UserError, match=r"line 7, column t: time not strictly increasing \(0.04 s is earlier "
                                        r"than line 6; --sort sorts"):
        read_log(path)
    said = []
    data = read_log(path, sort=True, report=said.append)
    assert np.array_equal(data["omega_R"], 3.0 + np.arange(ROWS))  # every column moved with its time
    assert said == [f"{path}: --sort: moved 1 row out of time order into place, dropped 0 rows repeating an "
                    "earlier time (the first row of each time kept)"]


def test_a_repeated_time_is_refused_or_the_later_row_dropped(tmp_path):
    rows = _rows()
    rows.insert(6, rows[5].replace(",3.0,", ",9.0,"))  # the logger wrote t = 0.05 twice, different wheels
    path = _write(tmp_path / "log.csv", rows)
    with pytest.raises(UserError, match=r"line 8, column t: .*0.05 s repeats the time of line 7"):
        read_log(path)
    said = []
    data = read_log(path, sort=True, report=said.append)
    assert len(data["t"]) == ROWS and 9.0 not in data["omega_L"]  # the first of the two is kept
    assert "dropped 1 row repeating an earlier time" in said[0] and "moved 0 rows" in said[0]


def test_written_log_round_trips_exactly(tmp_path):
    t = np.linspace(0, 1, 25)
    write_log(tmp_path / "log.csv", t, np.sin(t), np.cos(t), t / 3, t + 1, t + 2)
    assert np.array_equal(read_log(tmp_path / "log.csv")["y"], np.cos(t))


# ------------------------------------------------------------------------- the vehicle
SMALL = {"wheel_radius": 0.15, "track_width": 0.55, "wheel_speed_limit": 2.0}
SLIP = {"sigma": {"kind": "constant", "value": 0.02}, "i_L": {"kind": "constant", "value": 0.05},
        "i_R": {"kind": "constant", "value": 0.03}}


@pytest.fixture(scope="module")
def small_robot_log(tmp_path_factory):
    path = tmp_path_factory.mktemp("log") / "run.csv"
    identify.simulate_example_log(path, slip=SLIP, duration=10.0, vehicle=SMALL, noise=(0.0, 0.0, 0.0))
    return path


def test_no_vehicle_is_refused_before_the_log_is_read(tmp_path):
    with pytest.raises(UserError, match="no vehicle: give --template my_robot.toml .* or --wheel-radius R "
                                        "--track-width B"):
        identify.main([str(tmp_path / "absent.csv"), "--wheel-radius", "0.15"])


def test_the_vehicle_from_its_sizes_identifies_the_truth_and_says_what_it_assumed(small_robot_log, tmp_path, capsys):
    out = tmp_path / "slip.toml"
    assert identify.main([str(small_robot_log), "--wheel-radius", "0.15", "--track", "0.55", "--bootstrap", "0",
                          "--sigma-model", "constant", "--icr-expansion", "1", "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assumed = [line for line in err.splitlines() if line.startswith("assumed")]
    assert len(assumed) == 1 and "paper_circle_noslip.toml" in assumed[0] and "2.5 m/s wheel-speed limit" in assumed[0]
    from verify.sim.scenario import load_scenario

    s = load_scenario(out)
    assert (s.vehicle.wheel_radius, s.vehicle.track_width) == (0.15, 0.55)
    for key, truth in (("sigma", 0.02), ("i_L", 0.05), ("i_R", 0.03)):
        assert s.slip[key].params["value"] == pytest.approx(truth, abs=1e-6), key


def test_a_tab_log_with_a_nan_row_and_a_repeated_time_identifies_with_both_options(small_robot_log, tmp_path,
                                                                                   capsys):
    lines = small_robot_log.read_text().splitlines()
    fields = lines[50].split(",")
    lines[50] = ",".join([fields[0], "nan", *fields[2:]])  # a lost fix: x is NaN
    lines.insert(80, lines[80])
    messy = tmp_path / "messy.tsv"
    messy.write_text("\n".join(lines).replace(",", "\t") + "\n")
    args = [str(messy), "--template", str(tmp_path / "robot.toml"), "--bootstrap", "0", "--sigma-model", "constant",
            "--icr-expansion", "1", "--out", str(tmp_path / "slip.toml")]
    from verify.sim.scenario import dump_scenario, parse_scenario

    robot = parse_scenario({"name": "robot", "duration": 10.0, "trajectory": {"kind": "circle"},
                            "initial_pose": {"x": 0, "y": 0, "theta_deg": 0}, "controller": {"variant": "exact"},
                            "vehicle": SMALL})
    (tmp_path / "robot.toml").write_text(dump_scenario(robot))
    with pytest.raises(UserError, match="--drop-nonfinite"):
        identify.main(args)
    with pytest.raises(UserError, match="--sort"):
        identify.main(args + ["--drop-nonfinite"])
    capsys.readouterr()
    assert identify.main(args + ["--drop-nonfinite", "--sort"]) == 0
    err = capsys.readouterr().err
    assert "read as tab-separated" in err and "dropped 1 row holding NaN" in err
    assert "dropped 1 row repeating an earlier time" in err and "assumed" not in err
