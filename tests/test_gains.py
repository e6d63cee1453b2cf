"""derivations/gains.py: the gains with the paper's bounds, the firmware gains file and its one loader."""
import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from common.cli import run
from common.errors import UserError
from derivations.estimator_numeric import DEFAULT_ESTIMATOR
from derivations.gains import GAIN_NAMES, Gains, GainsFile, load_gains
from derivations.law_hashes import recorded_law_sha256

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ROOT / "tuning" / "gains.json"
HAND_WRITTEN = {"law": "exact", "reaching": "tanh",
                "gains": {"xi1": 1.25, "xi2": 2.5, "k1": 0.75, "k2": 4.0, "alpha": 1.2, "beta": 0.3, "c": 1.5}}


def _write(tmp_path, data, name="my_gains.json"):
    path = tmp_path / name
    path.write_text(data if isinstance(data, str) else json.dumps(data))
    return path


def test_gains_keep_the_paper_order_and_their_bounds():
    assert GAIN_NAMES == ("xi1", "xi2", "k1", "k2", "alpha", "beta", "c")
    g = Gains(1.0, 2.0, 3.0, 4.0, 1.5, 0.5, 2.5)
    assert g.as_tuple() == (1.0, 2.0, 3.0, 4.0, 1.5, 0.5, 2.5) and list(g.as_dict()) == list(GAIN_NAMES)
    assert Gains(**g.as_dict()) == g and hash(Gains(**g.as_dict())) == hash(g)
    assert g.replaced(c=3.0).c == 3.0 and g.c == 2.5
    for name, bad, phrase in [("xi1", 0.0, "must be > 0"), ("k2", -1.0, "must be > 0"), ("c", 0.0, "must be > 0"),
                              ("alpha", 1.0, "must be > 1"), ("beta", 0.0, "must be > 0"), ("beta", 1.0, "must be < 1"),
                              ("xi2", math.nan, "must be finite"), ("k1", math.inf, "must be finite")]:
        with pytest.raises(UserError, match=f"^f.json: gains.{name}: {phrase}"):
            Gains.from_mapping({**g.as_dict(), name: bad}, "f.json: gains")


def test_committed_gains_file_loads_without_sympy_in_milliseconds():
    """No timing assertion (make bench reports the figure): the loader must not derive the law."""
    code = (f"import sys\nfrom derivations.gains import load_gains\nf = load_gains({str(SHIPPED)!r})\n"
            "print('sympy' in sys.modules, f.law, f.reaching, len(f.gains.as_tuple()))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out == ["False", "exact", "tanh", "7"]


def test_committed_gains_file_is_the_small_firmware_file():
    f = load_gains(SHIPPED)
    assert f.law_sha256 == recorded_law_sha256("exact", "tanh")
    assert f.estimator is not None and f.tuned_for is not None and f.tuning_record == "tuning_record.json"
    assert f.record_path(SHIPPED).is_file()
    assert sorted(json.loads(SHIPPED.read_text())) == sorted(f.as_json())  # nothing else in it


def test_a_hand_written_file_holds_the_gains_and_the_law_alone(tmp_path):
    f = load_gains(_write(tmp_path, HAND_WRITTEN))
    assert f.gains.as_dict() == HAND_WRITTEN["gains"] and f.law_sha256 is None and f.tuned_for is None
    assert f.estimator_params() == DEFAULT_ESTIMATOR and f.record_path(tmp_path / "x.json") is None
    partial = load_gains(_write(tmp_path, {**HAND_WRITTEN, "estimator": {"lambda_sigma": 0.9}}))
    assert partial.estimator_params() == DEFAULT_ESTIMATOR.__class__(**{**DEFAULT_ESTIMATOR.as_dict(),
                                                                        "lambda_sigma": 0.9})
    assert GainsFile.model_validate(partial.as_json()) == partial  # as_json round-trips


@pytest.mark.parametrize("change, message", [
    ({"gains": {**HAND_WRITTEN["gains"], "alpha": 0.5}}, "gains.alpha: must be > 1, got 0.5"),
    ({"gains": {**HAND_WRITTEN["gains"], "beta": 1.5}}, "gains.beta: must be < 1, got 1.5"),
    ({"gains": {k: v for k, v in HAND_WRITTEN["gains"].items() if k != "c"}}, "gains.c: missing"),
    ({"gains": {**HAND_WRITTEN["gains"], "k3": 1.0}}, "gains.k3: unknown key"),
    ({"gain": HAND_WRITTEN["gains"]}, "gain: unknown key"),
    ({"law": "nonsense"}, "law/reaching: nonsense/tanh is not a derived law"),
    ({"law_sha256": "0" * 64}, "law_sha256: the gains were tuned for other expressions of exact/tanh"),
    ({"estimator": {"lambda_sigma": 1.5}}, "estimator.lambda_sigma: must be <= 1, got 1.5"),
    ({"estimator": {"lambda_x": 0.9}}, "estimator.lambda_x: unknown key"),
    ({"estimator": {"i_min": 0.5, "i_max": 0.2}}, "estimator: need i_min < i_max < 1, got 0.5, 0.2"),
    ({"gains": {**HAND_WRITTEN["gains"], "xi1": "3"}}, "gains.xi1: expected a number, got '3'"),
    ({"tuned_for": {"rates_hz": [], "vehicles": [], "scenarios": []}}, "tuned_for.rates_hz: expected at least 1"),
])
def test_bad_file_is_one_line_naming_the_field(tmp_path, change, message):
    path = _write(tmp_path, {**HAND_WRITTEN, **change})
    with pytest.raises(UserError) as err:
        load_gains(path)
    assert str(err.value).startswith(f"{path}: {message}") and "\n" not in str(err.value), str(err.value)


def test_nan_and_a_missing_key_are_one_line_errors(tmp_path):
    text = json.dumps(HAND_WRITTEN).replace('"xi2": 2.5', '"xi2": NaN')
    with pytest.raises(UserError, match=r"gains.xi2: must be finite, got nan"):
        load_gains(_write(tmp_path, text))
    with pytest.raises(UserError, match=r": reaching: missing$"):
        load_gains(_write(tmp_path, {"law": "exact", "gains": HAND_WRITTEN["gains"]}))


def test_codegen_turns_a_hand_written_seven_gain_file_into_c(tmp_path):
    path = _write(tmp_path, HAND_WRITTEN)
    out = tmp_path / "c"
    proc = subprocess.run([sys.executable, "-m", "codegen", "--gains", str(path), "--out", str(out)],
                          capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr
    header = (out / "antislip_smc_gains.h").read_text()
    initializer = header.split("#define ASMC_TUNED_GAINS {")[1].split("}")[0]
    assert [float(v) for v in initializer.split("ASMC_LITERAL(")[1:] for v in [v.split(")")[0]]] == \
        list(HAND_WRITTEN["gains"].values())
    assert "Tuned for: not recorded in my_gains.json" in header and "DEFAULT_ESTIMATOR" in header


@pytest.mark.parametrize("gains, field", [({"alpha": 1.0}, "gains.alpha: must be > 1"),
                                          ({"xi1": float("nan")}, "gains.xi1: must be finite"),
                                          ({"k4": 1.0}, "gains.k4: unknown key"), ({"c": None}, "gains.c: missing")])
def test_codegen_refuses_bad_gains_with_one_line_and_exit_2(tmp_path, capsys, gains, field):
    from codegen.generate import main

    values = {k: v for k, v in {**HAND_WRITTEN["gains"], **gains}.items() if v is not None}
    path = _write(tmp_path, json.dumps({**HAND_WRITTEN, "gains": values}))  # json.dumps writes NaN
    assert run(main, ["--gains", str(path), "--out", str(tmp_path / "c")]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error: {path}: {field}") and err.count("\n") == 1, err
    assert not (tmp_path / "c").exists()
