"""tuning/gains_file.py: the tuner's result splits into the firmware gains file and its tuning record,
the record validator, and the committed pair."""
import math
from pathlib import Path

import pytest
from test_optimize import POOR

from common.errors import UserError
from derivations.gains import load_gains
from tuning.gains_file import SHIPPED_GAINS, load_record, split, validate_record


def test_record_validator_rejects_a_record_without_what_the_tuner_records():
    good = {"solver": {"status": "Solve_Succeeded"}, "scenario_set": ["a"], "heldout_set": [], "weights": {},
            "settings": {}, "scenarios": {"a": {"before": {}, "after": {}}}, "heldout": {},
            "wheel_speed_limit_handling": "x", "singular_set_handling": "y"}
    assert validate_record(good) is good
    for change, word in [({"solver": {}}, "solver.status"), ({"scenario_set": []}, "scenario_set: empty"),
                         ({"scenarios": {}}, "scenarios.a"), ({"heldout_set": [1]}, "heldout_set")]:
        with pytest.raises(UserError, match=word):
            validate_record({**good, **change})
    with pytest.raises(UserError, match=r"missing keys \['weights'\]"):
        validate_record({k: v for k, v in good.items() if k != "weights"})


def test_the_tuners_result_splits_into_the_gains_file_and_its_record():
    """What the tuner writes: the firmware keys (and the estimator's parameters) in the gains file,
    everything else in the record, nothing in both but the names that link them."""
    result = {"law": "exact", "reaching": "tanh", "law_sha256": "h", "gains": dict(POOR), "tuned_for": {"x": 1},
              "estimator": {"params": {"lambda_p": 0.99}, "tuned": ["lambda_p"], "bounds": {}}, "solver": {"s": 1}}
    firmware, record = split(result, Path("robot/my_gains.json"))
    assert firmware == {"law": "exact", "reaching": "tanh", "law_sha256": "h", "gains": POOR, "tuned_for": {"x": 1},
                        "estimator": {"lambda_p": 0.99}, "tuning_record": "my_gains_tuning_record.json"}
    assert record == {"solver": {"s": 1}, "estimator": {"tuned": ["lambda_p"], "bounds": {}},
                      "gains_file": "my_gains.json"}


def test_committed_gains_file_validates():
    """By what the committed gains must satisfy, not by which scenario names they were tuned on:
    a full run of the shipped law with no singular step in any tuning scenario; tuned on
    requirements, every hard requirement met on the exact law and no random gain set of the
    audit better on every requirement; tuned on weights, every scenario's cost improved."""
    gains_file = load_gains(SHIPPED_GAINS)
    data = load_record(gains_file.record_path(SHIPPED_GAINS))
    assert (gains_file.law, gains_file.reaching) == ("exact", "tanh") and data["settings"]["quick"] is False
    assert math.isfinite(gains_file.gains.k1) and data["gains_file"] == "gains.json"
    for name in data["scenario_set"]:
        assert data["scenarios"][name]["after"]["singular_steps"] == 0, name
    if "requirements" in data:
        hard = [r for r in data["requirements"] if r["kind"] == "hard"]
        assert hard and all(r["met"] for r in hard), [r["requirement"] for r in hard if not r["met"]]
        assert data["audit"]["dominated"] is False
    else:
        for name in data["scenario_set"]:
            entry = data["scenarios"][name]
            assert entry["after"]["cost"] <= entry["before"]["cost"], name
