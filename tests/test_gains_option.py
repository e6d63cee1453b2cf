"""``--gains FILE`` wherever gains are used: every command that runs scenarios takes a gains file
(read by `derivations.gains.load_gains`) and runs with its gains."""
import json
from pathlib import Path

import pytest

from asmc import cli
from derivations.gains import DEFAULT_GAINS

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "verify" / "sim" / "scenarios" / "paper_slip_exact.toml"


@pytest.mark.parametrize("command", ["simulate", "physics run", "closed-loop", "campaign"])
def test_every_command_that_runs_scenarios_takes_a_gains_file(command, capsys):
    with pytest.raises(SystemExit):
        cli.main([*command.split(), "--help"])
    assert "--gains GAINS.json" in capsys.readouterr().out


def test_closed_loop_runs_the_c_with_the_gains_files_gains(tmp_path, monkeypatch):
    from verify.c import closed_loop

    gains = {"law": "exact", "reaching": "tanh", "gains": {**DEFAULT_GAINS.as_dict(), "k1": 7.5}}
    path = tmp_path / "mine.json"
    path.write_text(json.dumps(gains))
    seen = []
    monkeypatch.setattr(closed_loop, "report", lambda build_dir, scenarios, c_dir=None: seen.extend(scenarios))
    assert cli.main(["closed-loop", str(SCENARIO), "--gains", str(path), "--duration", "1"]) == 0
    assert [s.controller.gains.k1 for s in seen] == [7.5] and seen[0].duration == 1.0
    assert cli.main(["closed-loop", str(SCENARIO), "--gains", str(tmp_path / "none.json")]) == 2
