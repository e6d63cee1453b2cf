"""``asmc physics run`` (``python -m verify.physics run``): simulate's table with units, its options
(--gains, --json, --plot, --log), and a physics run's log identified by ``asmc identify``."""
import json
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("mujoco", reason="mujoco is not installed: pip install -e '.[physics]' (make does)")

from asmc.cli import main as asmc
from derivations.gains import Gains
from verify.physics.closed_loop import run
from verify.sim.scenario import dump_scenario, load_scenario
from verify.sim.summary import SUMMARY

ROOT = Path(__file__).resolve().parents[1]
CONTOUR = ROOT / "verify" / "physics" / "scenarios" / "contour_10deg_uncompensated.toml"


def _contour(tmp_path, seconds, name="contour.toml", **changes):
    path = tmp_path / name
    path.write_text(dump_scenario(load_scenario(CONTOUR).with_(duration=seconds, **changes)))
    return path


def test_physics_run_prints_simulates_table_and_writes_valid_json_plot_and_log(tmp_path, capsys):
    scenario = _contour(tmp_path, 6.0)
    js, png, log = tmp_path / "run.json", tmp_path / "run.png", tmp_path / "run.csv"
    assert asmc(["physics", "run", str(scenario), "--json", str(js), "--plot", str(png), "--log", str(log)]) == 0
    header, units, row, wrote = capsys.readouterr().out.splitlines()
    assert header.split("  ")[0] == "scenario" and units.split() == [u for _, _, u, _ in SUMMARY]
    metrics = json.loads(js.read_text(), parse_constant=pytest.fail)["contour_10deg_uncompensated"]  # no Infinity
    assert metrics["plant"] == "physics"
    assert metrics["ss_peak"] > 0.005 and metrics["settle_2mm"] is None  # 10 deg, uncompensated: never settles
    cells = row.split()
    column = 1 + [key for key, *_ in SUMMARY].index("ss_peak")
    assert float(cells[column]) == pytest.approx(metrics["ss_peak"] * 1000, rel=2e-3)  # mm, as simulate prints
    assert cells[1 + [key for key, *_ in SUMMARY].index("settle_2mm")] == "never"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and wrote == f"wrote {js}, {png}, {log}"


def test_gains_file_reaches_the_physics_controller(tmp_path, capsys):
    gains = json.loads((ROOT / "tuning" / "gains.json").read_text())
    gains["gains"]["k2"] *= 0.5
    gains.pop("tuning_record", None)
    gains_file = tmp_path / "half_k2.json"
    gains_file.write_text(json.dumps(gains))
    plain = _contour(tmp_path, 2.0)
    written = _contour(tmp_path, 2.0, "written.toml", controller={"gains": Gains(**gains["gains"])})
    tables = []
    for argv in (["physics", "run", str(plain), "--gains", str(gains_file), "--json", str(tmp_path / "a.json")],
                 ["physics", "run", str(written), "--json", str(tmp_path / "b.json")],
                 ["physics", "run", str(plain), "--json", str(tmp_path / "c.json")]):
        assert asmc(argv) == 0
        tables.append(json.loads(Path(argv[-1]).read_text())["contour_10deg_uncompensated"])
    capsys.readouterr()
    assert tables[0] == tables[1] != tables[2]


def test_a_physics_runs_log_identifies_the_slip_the_plant_showed(tmp_path, capsys):
    """Round trip: physics run -> --log -> asmc identify: the identified slip gives the sigma the plant showed
    (on a sloped ground identify fits the slip model, whose sigma the kinematic plant evaluates)."""
    scenario = _contour(tmp_path, 15.0)
    log, out = tmp_path / "run.csv", tmp_path / "slip.toml"
    assert asmc(["physics", "run", str(scenario), "--log", str(log)]) == 0
    assert asmc(["identify", str(log), "--template", str(scenario), "--skip", "5", "--bootstrap", "0",
                 "--out", str(out)]) == 0
    capsys.readouterr()
    plant = run(load_scenario(scenario))
    measured = float(np.mean(plant.sigma[0][plant.t >= 5.0]))  # what the plant showed, period by period
    identified = load_scenario(out)
    assert 0.02 < measured < 0.04  # the 10 deg creep at 1 m/s
    from verify.sim.simulate import simulate

    # on the physics plant the model is the field loop's prior; the kinematic plant steps it as the truth
    assert (identified.estimate.mode, identified.estimate.prior) == ("imu", "model")
    [(kin, j)] = simulate([identified.with_(plant="kinematic", duration=3.0, estimate={"mode": "exact"})])
    assert float(np.mean(kin.sigma[j])) == pytest.approx(measured, abs=1e-3)
    assert identified.plant == "physics" and identified.vehicle == load_scenario(scenario).vehicle
