"""The domain-use metric and bounds relative to the start gains (tuning/requirements.py), and the default
any_robot.toml on a user's robot (tests/user_robot/): with the old defaults a tuning passed
every requirement while its wheel chattering and c rose many-fold; with the new ones it cannot pass
while it is worse than the start gains on chattering, commanded speed or domain use."""
import json
from pathlib import Path

import numpy as np
import pytest

from common.errors import UserError
from derivations.gains import DEFAULT_GAINS
from tuning import optimize
from tuning import requirements as R
from tuning.problem import load_set
from verify.sim import metrics
from verify.sim.simulate import simulate_batch

ROOT = Path(__file__).resolve().parents[1]
USER = sorted((Path(__file__).resolve().parent / "user_robot").glob("*.toml"))
OLD_ANY_ROBOT = ("steady_peak", 0.010, "soft"), ("steady_rms", 0.005, "soft"), ("singular_time", 0.01, "hard")
"""any_robot.toml before it bounded robustness: accuracy and the singular set only."""
HOT = (1.7346223, 1.088196, 23.412566, 41.155545, 1.2450696, 0.21288378, 16.615607)
"""What ``optimize.py --quick`` tuned on tests/user_robot with the old any_robot.toml (c 16.6: a 6 cm domain)."""


def test_domain_use_is_c_times_the_largest_along_track_error():
    """c max |X_e| with X_e of Eq. 20 (the robot frame turned by the controller's sigma), by hand."""
    s = load_set([ROOT / "tuning" / "scenarios" / "tune" / "circle_sigma5deg.toml"], horizon=2.0)[0]
    b = simulate_batch([s])
    th, sig = b.theta[0], b.sigma_est[0]
    along = (np.cos(th) + sig * np.sin(th)) * (b.xd[0] - b.x[0]) + (np.sin(th) - sig * np.cos(th)) * (b.yd[0] - b.y[0])
    value = metrics.domain_use(b)[0]
    assert value == pytest.approx(s.controller.gains.c * np.max(np.abs(along)), rel=1e-12)
    assert float(R.metric_value(R.Requirement("domain_use", 1.0), b)[0]) == value
    assert metrics.batch_metrics(b)["domain_use"][0] == value
    twice = simulate_batch([s], gains=np.array([[*s.controller.gains.as_tuple()[:6], 2 * s.controller.gains.c]]))
    assert metrics.domain_use(twice)[0] != value  # the run's own c, not the scenario file's


def test_relative_bounds_are_factors_on_the_start_gains():
    scenarios = load_set(USER)
    req = R.parse_requirements({"requirement": [{"metric": "chattering", "bound": 2.0, "relative": True}]})[0]
    assert req.label == "chattering all (<= 2 x start)"
    start = R.evaluate([R.Requirement("chattering", 1.0)], scenarios, DEFAULT_GAINS.as_tuple())[0, 0]
    [resolved] = R.resolve_relative([req], scenarios, DEFAULT_GAINS.as_tuple())
    assert not resolved.relative and resolved.bound == pytest.approx(2 * start, rel=1e-12)
    assert resolved.label == req.label
    with pytest.raises(UserError, match="the start gains give 0 s: a bound relative to them needs a finite, positive"):
        R.resolve_relative([R.Requirement("singular_time", 1.0, relative=True)], scenarios, DEFAULT_GAINS.as_tuple())


def test_gains_the_old_defaults_passed_fail_the_new_any_robot_file():
    """A user's case, reproduced on tests/user_robot: the gains --quick tuned with the old any_robot.toml
    meet all of its requirements, while the worst chattering rises 3.6x, the commanded speed 100x and the
    domain use 19x (to 3.6: start errors beyond the 6 cm domain) over the start; the
    new file's relative bounds fail them, and the start itself meets them (at exactly 1)."""
    scenarios = load_set(USER)
    old = [R.Requirement(m, b, k) for m, b, k in OLD_ANY_ROBOT]
    assert R.score(old, R.evaluate(old, scenarios, HOT))[0] <= 1  # "every requirement met"
    new, used = R.requirements_for(None, [s.name for s in scenarios])
    assert used == R.ANY_ROBOT_FILE
    new = R.resolve_relative(new, scenarios, DEFAULT_GAINS.as_tuple())
    start, hot = R.normalised(new, R.evaluate(new, scenarios, np.array([DEFAULT_GAINS.as_tuple(), HOT])))
    worse = {r.metric: h for r, h, s in zip(new, hot, start) if "x start" in r.label}
    assert set(worse) == {"chattering", "peak_command", "domain_use"}
    assert worse["chattering"] > 3 and worse["peak_command"] > 50 and worse["domain_use"] > 10
    assert R.score(new, hot[None])[0] > 1
    assert all(s == pytest.approx(1.0) for r, s in zip(new, start) if "x start" in r.label)


@pytest.mark.slow  # one --quick tuning (about a minute): `make verify` runs it
def test_quick_tuning_with_the_defaults_does_not_pass_while_worse_than_the_start(tmp_path):
    out = tmp_path / "gains.json"
    assert optimize.main(["--quick", "--quiet", "--no-figures", "--out", str(out), "--scenarios",
                          *map(str, USER)]) == 0
    rows = {q["requirement"]: q for q in json.loads(out.read_text())["requirements"]}
    relative = [q for label, q in rows.items() if "x start" in label]
    assert len(relative) == 3
    for q in relative:
        assert q["met"] == (q["after"] <= q["before"] * (1 + 1e-12))
