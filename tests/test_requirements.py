"""Requirements files (tuning/requirements.py): parsing errors are one line naming the field, the
default file fits the default tuning set, and the exact metrics agree with hand computations."""
from pathlib import Path

import numpy as np
import pytest

from common.errors import UserError
from tuning import requirements as R
from verify.sim import metrics

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("body, message", [
    ('[[requirement]]\nmetric = "overshoot"\nbound = 1.0\n', "unknown metric 'overshoot'"),
    ('[[requirement]]\nmetric = "steady_peak"\nbound = -0.001\n', "bound: must be > 0, got -0.001"),
    ('[[requirement]]\nmetric = "steady_peak"\nbound = 0\n', "bound: must be > 0"),
    ('[[requirement]]\nmetric = "steady_peak"\n', "bound: missing"),
    ('[[requirement]]\nmetric = "error_at"\nbound = 0.01\n', "at: missing"),
    ('[[requirement]]\nmetric = "steady_peak"\nbound = 0.01\nkind = "firm"\n', "kind: unknown kind 'firm'"),
    ('[[requirement]]\nmetric = "steady_peak"\nbound = 0.01\nband = 0.002\n', "only settle_time takes a band"),
    ('[[requirement]]\nmetric = "steady_peak"\nbound = 0.01\ncolour = 1\n', "colour: unknown key"),
    ('[[requirement]]\nmetric = "steady_peak"\nbound = "small"\n', "bound: expected a number, got 'small'"),
    ('[[requirement]\n', "malformed TOML"),
    ('title = "x"\n', "title: unknown key"),
])
def test_bad_requirement_files_are_one_line_errors(tmp_path, body, message):
    path = tmp_path / "req.toml"
    path.write_text(body)
    with pytest.raises(UserError) as err:
        R.load_requirements(path)
    text = str(err.value)
    assert message in text and str(path) in text and "\n" not in text


def test_default_requirements_name_scenarios_of_the_default_tuning_set():
    reqs = R.load_requirements()
    names = [p.stem for p in (ROOT / "tuning" / "scenarios" / "tune").glob("*.toml")]
    R.check_scenarios(reqs, names)
    assert {"hard", "soft"} == {r.kind for r in reqs}
    with pytest.raises(UserError, match="not in the tuning set"):
        R.check_scenarios(reqs, names[:1])


def test_chattering_is_total_variation_per_second_of_the_last_third():
    t = np.arange(31) * 0.1  # 0..3 s; window t >= 2 s
    rng = np.random.default_rng(0)
    ul, ur = rng.normal(size=31), rng.normal(size=31)
    w = t >= 2.0 - 1e-12
    expect = 0.0
    for k in range(30):
        if w[k] and w[k + 1]:
            expect += abs(ul[k + 1] - ul[k]) + abs(ur[k + 1] - ur[k])
    assert metrics.wheel_chattering(t, ul, ur) == pytest.approx(expect / 1.0)
    assert metrics.flagged_time(t, t > 2.45) == pytest.approx(0.6)


def test_score_is_minimax_of_soft_goals_when_hard_goals_hold():
    reqs = [R.Requirement("steady_peak", 0.01, "soft", "a"), R.Requirement("settle_time", 1.0, "soft", "a"),
            R.Requirement("chattering", 10.0, "hard", "a")]
    values = np.array([[0.005, 2.0, 9.0], [0.005, 0.5, 11.0], [0.02, 0.5, 5.0]])
    s = R.score(reqs, values)
    assert s[0] == pytest.approx(2.0) and s[2] == pytest.approx(2.0) and s[1] > 1e3
    dom = R.dominated_by(values[0], np.array([[0.004, 2.0, 9.0], [0.004, 2.1, 1.0], values[0]]))
    assert dom.tolist() == [True, False, False]
