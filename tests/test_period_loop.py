"""Every form of the control period runs the stages of `derivations.period_loop` in its order.

The firmware loops of the docs and the C examples are parsed for their calls; the physics plant's loop is
run with a recording proxy around the ctypes binding; the kinematic simulator and the tuner's CasADi loop
with their stage functions wrapped to record and forward. Each compares what ran, period by period, with
`period_loop.calls` / `period_loop.order` of the configuration it ran (the optional stages present exactly
when enabled). The prose order lists of the docs are checked against the stages' labels.
"""
import inspect
import math
import re
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from derivations import numeric, period_loop
from derivations.period_loop import Loop, call_groups, calls, loop_of, order, rank
from tests.test_doc_c_blocks import c_blocks

ROOT = Path(__file__).resolve().parents[1]
FIELD_LOOP = Loop(estimate="imu", law="blend", turn_limit=True, ramp="turn_first")


def stage_calls(code):
    """The stage C functions ``code`` calls, in the order written (comments removed)."""
    code = re.sub(r"/\*.*?\*/", " ", code, flags=re.S)
    code = re.sub(r"//[^\n]*", " ", code)
    return [m[1] for m in re.finditer(r"\b(asmc_\w+)\s*\(", code) if m[1] in period_loop.C_FUNCTIONS]


# --- the description itself ----------------------------------------------------------------------------------

def _argument_names(form):
    """The argument names the derivation of ``form`` takes (None where it does not list them)."""
    from derivations.field_loop import AID_INPUTS, LOOKAHEAD_ARGS
    from derivations.slip_estimator import MEASUREMENT as ONLINE_MEASUREMENT
    from derivations.slip_model import body_to_wheel_eff
    from derivations.slope_estimator import MEASUREMENT

    fn = period_loop.derivation_function(form)
    known = {
        "derivations.control_law.control_law": numeric.LAW_ARGS,
        "derivations.recovery.recovery_law": numeric.RECOVERY_ARGS,
        "derivations.field_loop.lookahead_gain": LOOKAHEAD_ARGS,
        "derivations.field_loop.aid_rule_update": AID_INPUTS,
        "derivations.slope_estimator.estimator_update": MEASUREMENT,
        "derivations.slip_estimator.estimator_update": ONLINE_MEASUREMENT,
        "derivations.slope_model.evaluate": [p.default for p in inspect.signature(fn).parameters.values()][:4],
        "derivations.slip_model.body_to_wheel_eff": set().union(*(e.free_symbols for e in body_to_wheel_eff())),
    }
    if form.derivation.startswith("derivations.command_limits."):
        return {str(a) for a in fn()[0]}
    return {str(a) for a in known[form.derivation]} if form.derivation in known else None


@pytest.mark.parametrize("stage", period_loop.STAGES, ids=period_loop.STAGE_NAMES)
def test_each_stage_names_a_derivation_and_declared_c_functions(stage):
    headers = "\n".join(p.read_text() for p in (ROOT / "codegen" / "generated").glob("*.h"))
    for form in stage.forms:
        assert callable(period_loop.derivation_function(form))
        for name in form.c_calls:
            assert re.search(rf"\bint {name}\s*\(", headers), f"{name} is not declared in codegen/generated"
        names = _argument_names(form)
        if names is not None:
            assert set(form.inputs) <= names, f"{stage.name}/{form.key}: {set(form.inputs) - names}"


def test_optional_stages_run_exactly_when_enabled():
    assert order(Loop()) == ("law", "wheel_speeds", "saturation")
    full = order(FIELD_LOOP)
    assert full == period_loop.STAGE_NAMES
    assert "lookahead" not in order(Loop(estimate="online", turn_limit=True, ramp=True))
    assert calls(Loop(estimate="model")) == ("asmc_slip_model_evaluate", "asmc_control", "asmc_wheel_speeds")
    assert loop_of(calls(FIELD_LOOP)) == FIELD_LOOP


# --- the C: docs, example, SIL closed loop, header comments --------------------------------------------------

def loop_blocks():
    """(where, code) of every doc C block that runs the law each period."""
    laws = set(period_loop.stage("law").forms[0].c_calls + period_loop.stage("law").forms[1].c_calls)
    return [(w, code) for w, code in c_blocks() if laws & set(stage_calls(code))]


@pytest.mark.parametrize("where, code", loop_blocks(), ids=[w for w, _ in loop_blocks()])
def test_doc_c_loops_call_the_stages_in_order(where, code):
    found = stage_calls(code)
    assert found == list(calls(loop_of(found))), where


def test_the_docs_hold_the_field_loop_and_the_loop_without_an_imu():
    loops = {loop_of(stage_calls(code)) for _, code in loop_blocks()}
    assert FIELD_LOOP in loops
    assert Loop(estimate="online") in loops and Loop(law="blend") in loops
    readme = [w for w, _ in loop_blocks() if w.startswith("README.md")]
    assert readme and [loop_of(stage_calls(c)) for w, c in loop_blocks() if w in readme] == [FIELD_LOOP]


@pytest.mark.parametrize("path", ["codegen/example/main.c", "verify/c/sil_src/closed_loop.c"])
def test_c_closed_loop_examples_call_the_stages_in_order(path):
    found = stage_calls((ROOT / path).read_text())
    assert found and found == list(calls(loop_of(found)))


@pytest.mark.parametrize("path", sorted(str(p.relative_to(ROOT)) for p in (ROOT / "codegen" / "api").glob("*.h")))
def test_header_call_order_comments_follow_the_stages(path):
    for m in re.finditer(r"[Cc]all\s+order each period:(.*?)\.(\s|$)", (ROOT / path).read_text(), flags=re.S):
        named = [n for n in re.findall(r"asmc_\w+", m[1]) if n in period_loop.C_FUNCTIONS]
        assert named == sorted(named, key=rank), f"{path}: {named}"


# --- prose order lists -----------------------------------------------------------------------------------------

PROSE = [("README.md", FIELD_LOOP), ("docs/firmware.md", FIELD_LOOP),
         ("verify/physics/closed_loop.py", Loop(estimate="online", law="blend", turn_limit=True, ramp=True))]


def arrow_lists(text):
    """Every list ``a → b → c`` (or ``->``) of ``text``, line breaks joined, as lists of segments."""
    flat = re.sub(r"\s+", " ", text)
    return [re.split(r" (?:→|->) ", m[0]) for m in re.finditer(r"[^.:;(]+(?: (?:→|->) [^.:;→,]+)+", flat)]


def segment_stage(segment):
    """The stage whose label ``segment`` names (the first in the description's order), or None."""
    return next((s.name for s in period_loop.STAGES if s.label in segment), None)


@pytest.mark.parametrize("path, loop", PROSE, ids=[p for p, _ in PROSE])
def test_prose_order_lists_name_each_call_in_order(path, loop):
    lists = [seg for seg in arrow_lists((ROOT / path).read_text()) if len(seg) >= 4]
    assert lists, f"{path}: no order list"
    heads = [names[0] for names, _ in call_groups(loop)]
    for seg in lists:
        assert [segment_stage(s) for s in seg] == heads, f"{path}: {' -> '.join(seg)}"


# --- the physics plant around the generated C ------------------------------------------------------------------

class Recording:
    """A `codegen.binding.Library` that logs each call's C functions (and its output) before returning: the batch
    calls and the one-row calls (`Library.row_calls`) by `codegen.binding.C_CALLS`, the estimators' C steps (which
    reach the raw library, ``.lib``) by `ESTIMATOR_STEPS`."""

    ESTIMATOR_STEPS = {"asmc_est_sil_rows": "estimator_rows", "asmc_slope_sil_rows": "slope_rows"}

    def __init__(self, lib, log):
        self._lib, self._log = lib, log

    def _logged(self, name, fn):
        from codegen.binding import C_CALLS

        def call(*args):
            out = fn(*args)
            self._log.append((C_CALLS[name], out))
            return out
        return call

    def __getattr__(self, name):
        from codegen.binding import C_CALLS

        attr = getattr(self._lib, name)
        if name == "lib":  # the raw library: its estimator steps logged, the rest as it is
            return _RawRecording(attr, self)
        if name == "row_calls":
            return lambda: SimpleNamespace(**{k: self._logged(k, f) for k, f in vars(attr()).items()})
        return self._logged(name, attr) if name in C_CALLS else attr


class _RawRecording:
    """The raw ctypes library of a `Recording`: the estimators' per-period C steps logged."""

    def __init__(self, raw, recording):
        self._raw, self._recording = raw, recording

    def __getattr__(self, name):
        fn = getattr(self._raw, name)
        step = Recording.ESTIMATOR_STEPS.get(name)
        return fn if step is None else self._recording._logged(step, fn)


def physics_periods(scenario, lib, monkeypatch):
    """[(C calls of the period, aid rule engaged or None)] of one physics run, split where the plant advances."""
    pytest.importorskip("mujoco")
    from verify.physics import closed_loop
    from verify.physics.model import Robot

    log = []
    advance = Robot.advance
    monkeypatch.setattr(closed_loop, "controller_library", lambda build_dir=None: Recording(lib, log))
    monkeypatch.setattr(Robot, "advance", lambda self, dt: (log.append(None), advance(self, dt))[1])
    closed_loop.run(scenario)
    periods, current, engaged = [], [], None
    for entry in log + [None]:
        if entry is None:
            periods.append((current, engaged))
            current, engaged = [], None
            continue
        names, out = entry
        current += names
        if names == ("asmc_aid_rule_update",):  # the one-row call's out: the code, then engaged
            engaged = bool(out[0][1] > 0.5)
    return periods


def _physics_scenarios():
    from verify.sim.scenario import load_scenario

    folder = "verify/physics/scenarios/"
    rolling = load_scenario(folder + "circle5m_flat_imu.toml").with_(duration=0.1)
    from_rest = rolling.with_(physics={"rolling_start": False}, trajectory={"start_accel": 0.5})
    aids = load_scenario(folder + "standing_start_15deg_mu04_aids.toml").with_(duration=0.1)
    return [rolling, from_rest, aids]


def test_physics_loop_calls_the_generated_c_in_the_stages_order(binding_library, monkeypatch):
    engaged_seen = set()
    for scenario in _physics_scenarios():
        c = scenario.controller
        estimate = {"imu": "imu", "online": "online"}.get(scenario.estimate.mode, "")
        periods = physics_periods(scenario, binding_library(), monkeypatch)
        assert len(periods) == round(scenario.duration * c.rate_hz) + 1
        for k, (found, engaged) in enumerate(periods):
            if estimate == "imu":
                turn, ramp = engaged, "turn_first" if engaged else False
                engaged_seen.add(engaged)
            else:
                turn, ramp = math.isfinite(c.turn_limit), math.isfinite(c.accel_limit)
            loop = Loop(estimate=estimate, law=c.recovery.mode, turn_limit=turn, ramp=ramp)
            assert found == list(calls(loop)), f"{scenario.name}, period {k}"
    assert engaged_seen == {True, False}  # the field loop ran with the aids engaged and released


# --- the kinematic simulator and the tuner's CasADi loop -------------------------------------------------------

def _recorded(log, stage, fn):
    def call(*args, **kwargs):
        log.append(stage)
        return fn(*args, **kwargs)
    return call


def _recording_factory(log, stage, factory):
    """``factory`` whose products log ``stage`` each time they are called."""
    return lambda *args, **kwargs: _recorded(log, stage, factory(*args, **kwargs))


def _reference_law(*args):
    """(v, omega, denominator) = (v_d, omega_d, 1) on the law's arguments (`derivations.numeric.LAW_ARGS`)."""
    return args[6], args[7], np.ones_like(args[6])


def test_kinematic_simulator_runs_the_stages_in_order(monkeypatch):
    from verify.sim import simulate
    from verify.sim.scenario import load_scenario

    log = []
    for name, stage in (("estimator_update", "estimate"), ("turn_limit", "turn_limit"),
                        ("wheel_commands", "wheel_speeds"), ("saturate", "saturation"), ("ramp", "ramp")):
        monkeypatch.setattr(simulate, name, _recorded(log, stage, getattr(simulate, name)))
    # the law (its SymPy derivation takes seconds) replaced by the reference's own command: the order is checked
    monkeypatch.setattr(numeric, "control_function", lambda *key: _recorded(log, "law", _reference_law))
    monkeypatch.setattr(numeric, "recovery_function",
                        lambda *key: _recorded(log, "law", lambda *a: (*_reference_law(*a), np.ones_like(a[6]))))
    monkeypatch.setattr(simulate, "integrate_period", _recorded(log, None, simulate.integrate_period))
    base = load_scenario("verify/sim/scenarios/online_circle_sigma5deg.toml").with_(duration=0.05)
    limited = base.with_(controller={"turn_limit": 0.0, "turn_limit_per_speed": 0.05, "accel_limit": 0.5,
                                     "recovery": {"mode": "blend"}})
    plain = load_scenario("verify/sim/scenarios/paper_slip_exact.toml").with_(duration=0.05)
    for scenario, loop in ((limited, Loop(estimate="online", law="blend", turn_limit=True, ramp=True)),
                           (base, Loop(estimate="online")), (plain, Loop())):
        log.clear()
        result = simulate.simulate_batch([scenario])
        periods = " ".join(map(str, log)).split("None")
        assert len(periods) == len(result.t)
        for k, period in enumerate(periods):
            assert period.split() == list(order(loop)), f"{scenario.name}, period {k}"


def test_tuner_casadi_period_runs_the_stages_in_order(monkeypatch):
    import casadi as ca

    from tuning import closed_loop

    log = []
    pose, reference, slip, gains = ca.SX.sym("pose", 3), ca.SX.sym("reference", 5), ca.SX.sym("s"), ca.SX.sym("g", 7)
    reference_law = ca.Function("law", [pose, reference, slip, gains], [reference[3], reference[4], 1])
    monkeypatch.setattr(closed_loop, "law_function", lambda *key: _recorded(log, "law", reference_law))
    for name, stage in (("estimator_casadi", "estimate"), ("turn_limit_function", "turn_limit"),
                        ("wheel_inverse_casadi", "wheel_speeds"), ("ramp_function", "ramp")):
        monkeypatch.setattr(closed_loop, name, _recording_factory(log, stage, getattr(closed_loop, name)))
    monkeypatch.setattr(closed_loop, "_saturate", _recorded(log, "saturation", closed_loop._saturate))
    for online, actuated in ((True, True), (False, False), (True, False)):
        log.clear()
        step = closed_loop.step_function.__wrapped__("exact", "tanh", 1, online=online, actuated=actuated)
        assert step.n_out() == 2
        loop = Loop(estimate="online" if online else "", turn_limit=actuated, ramp=actuated)
        assert log == list(order(loop)), (online, actuated)


def test_a_misordered_loop_fails_the_comparison():
    swapped = list(calls(FIELD_LOOP))
    i, j = swapped.index("asmc_lookahead_gain"), swapped.index("asmc_aid_rule_update")
    swapped[i], swapped[j] = swapped[j], swapped[i]
    assert swapped != list(calls(loop_of(swapped)))
    assert np.argsort([rank(n) for n in swapped]).tolist() != list(range(len(swapped)))
