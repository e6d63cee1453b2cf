"""Software-in-the-loop: the compiled C against the Python reference (verify.c.sil and its inputs,
reference and comparison modules)."""
import math

import numpy as np
import pytest
import sympy as sp

from codegen.binding import CODES
from derivations.control_law import control_law, in_pose_coordinates
from derivations.numeric import LAW_ARGS
from tests.conftest import require_tool, run_main
from verify.c import sil, sil_compare, sil_inputs, sil_reference


def test_edge_rows_are_what_they_claim():
    edges = sil_inputs.edge_rows()
    law = control_law("exact", "tanh")
    surface = sp.lambdify(LAW_ARGS, [in_pose_coordinates(s, law.frame_slip) for s in law.surface], "numpy")
    s1, s2 = surface(*edges["s = 0 exactly"].T)
    assert len(edges["s = 0 exactly"]) >= 3 and np.all(s1 == 0.0) and np.all(s2 == 0.0)
    for precision in ("double", "single"):
        codes = {k: sil_reference.law_reference(v, precision)[2] for k, v in edges.items()}
        assert np.all(codes["NaN/Inf in every field"] == CODES["ASMC_ERR_NONFINITE"])
        assert np.all(codes["invalid gains"] == CODES["ASMC_ERR_GAINS"])
        assert np.all(codes["overflow"] == CODES["ASMC_ERR_NONFINITE"])
        singular = codes["singular set"] == CODES["ASMC_ERR_SINGULAR"]
        assert singular.any() and (~singular).any()
        assert np.all(codes["zero xi, k, beta"] == CODES["ASMC_OK"])
    d = edges["theta_e near +-pi"][:, 5] - edges["theta_e near +-pi"][:, 2]
    assert np.all(np.abs(np.abs(d) - math.pi) <= 1e-3 + 1e-12)


def test_relative_error_metric():
    assert sil_compare.relative_error(np.array([1e-13]), np.array([0.0]))[0] == pytest.approx(1e-13)
    assert sil_compare.relative_error(np.array([2e6 + 2]), np.array([2e6]))[0] == pytest.approx(1e-6)


def test_random_inputs_are_seeded_and_cover_what_they_claim():
    """The one sampler: the same seed gives the same rows, another seed others; the law's draws reach
    every error scale, both sides of the wrap cut and mostly the law's domain (mirrored draws)."""
    a, b = sil_inputs.draw(sil_inputs.LAW, 4000, seed=3), sil_inputs.draw(sil_inputs.LAW, 4000, seed=3)
    assert np.array_equal(a, b) and not np.array_equal(a, sil_inputs.draw(sil_inputs.LAW, 4000, seed=4))
    error = np.hypot(a[:, 3] - a[:, 0], a[:, 4] - a[:, 1])
    assert (error < 1e-7).sum() > 300 and (error > 1.0).sum() > 2000  # scales 1e-9 and 1
    wrapped = np.abs(np.abs(np.angle(np.exp(1j * (a[:, 5] - a[:, 2])))) - math.pi)
    assert 500 < (wrapped < 1e-3).sum() < 1500  # a quarter of the draws near the +-pi cut
    _, _, den = sil_reference.control_function("exact", "tanh")(*a.T)
    assert np.mean(den > 0) > 0.8
    for kind in sil_inputs.KINDS:
        sets = sil_inputs.input_sets(kind, 10, seed=1)
        assert all(rows.shape[1] == kind.width for rows in sets.values()), kind.name
        assert len(sets) > 4 and f"{kind.name}: NaN/Inf in every field" in sets

def _run(n, sanitize_n, build_dir):
    require_tool("gcc")
    results, extra = sil.check(n=n, seed=0, sanitize_n=sanitize_n, build_dir=build_dir,
                               log=lambda *a: None)
    failures = [f for r in results if not r.ok for f in (r.failures or [r.label])]
    assert not failures, "\n".join(failures[:10])
    for name, (ok, tail) in extra.items():
        assert ok, f"{name}: {tail}"
    assert any(r.label.startswith("sanitized") for r in results)
    for precision in ("double", "single"):
        compared = sum(r.compared for r in results if r.precision == precision and r.label.startswith("law: random"))
        assert compared >= 0.8 * n, (precision, compared)  # most draws are really compared, not skipped
    return results


def test_sil_sample_double_and_float_and_sanitized(tmp_path):
    """2,000 random inputs + every edge, double and float; 300 + edges under the sanitizers
    (the full 100,000 are `test_sil_full`)."""
    _run(2000, 300, tmp_path)


@pytest.mark.slow
def test_sil_full(tmp_path):
    """The full check: 100,000 random inputs, 5,000 of them under the sanitizers."""
    _run(100_000, 5000, tmp_path)


def _closed_loop(names, build_dir):
    require_tool("gcc")
    from verify.c import closed_loop as cl

    scenarios = cl.default_scenarios(30.0, names)
    assert len(scenarios) == (len(names) if names else len(scenarios)) and scenarios
    exe = cl.build(build_dir)
    for s in scenarios:
        r = cl.compare(exe, s)
        assert r["steps"] == round(30.0 * s.controller.rate_hz)  # 30 s at the scenario's rate
        assert r["pose"] <= cl.TOLERANCE, (s.name, r)
        assert r["c_errors"] == r["py_singular"], (s.name, r)


@pytest.mark.slow  # make verify; a cheaper test covers this hop in make test
def test_closed_loop_c_matches_python_simulation_over_30s(tmp_path):
    """Random-walk sigma, i_L, i_R (the most general slip of the sample): C and Python agree to
    1e-9 over 30 s. `make verify` runs every shipped scenario (below)."""
    _closed_loop(("figure8_random_walk",), tmp_path)


@pytest.mark.slow
def test_closed_loop_every_shipped_scenario(tmp_path):
    _closed_loop(None, tmp_path)


def test_closed_loop_rejects_other_laws():
    from common.errors import UserError
    from verify.c.closed_loop import default_scenarios, scenario_tables

    s = default_scenarios(1.0)[0]
    with pytest.raises(UserError, match="exact/tanh"):
        scenario_tables(s.with_(controller={"variant": "paper"}))


@pytest.mark.parametrize("argv, message", [(["verify.c.sil", "--n", "0"], "--n"),
                                           (["verify.c.closed_loop", "--duration", "-1"], "--duration"),
                                           (["verify.c.closed_loop", "/nonexistent.toml"], "nonexistent"),
                                           (["verify.bench.c_speed", "--reps", "0"], "--reps")])
def test_cli_bad_input_is_one_line(argv, message, capsys):
    import importlib

    code, _, err = run_main(importlib.import_module(argv[0]).main, argv[1:], capsys)
    assert code == 2 and err.startswith("error: ") and message in err
    assert err.count("\n") == 1


def _limit_builds(library, sets, name, compare, prefix, invalid):
    """For the double and the float build: every set of ``sets`` matches Python, NaN/Inf gives
    ASMC_ERR_NONFINITE and the ``invalid`` set ASMC_ERR_ARGUMENT with a zeroed output; yields
    (precision, the library's ``name`` call) for the limit's own checks."""
    for precision in ("double", "single"):
        call = getattr(library(precision), name)
        for label, rows in sets.items():
            r = compare(label, rows, *call(rows), precision)
            assert r.ok, r.failures
        _, codes = call(sets[f"{prefix}: NaN/Inf in every field"])
        assert np.all(codes == CODES["ASMC_ERR_NONFINITE"])
        out, codes = call(sets[f"{prefix}: {invalid}"])
        assert np.all(codes == CODES["ASMC_ERR_ARGUMENT"]) and np.all(out == 0)
        yield precision, call


def test_turn_limit_c_matches_the_python_turn_limit(binding_library):
    """asmc_turn_limit against verify.sim.plant.turn_limit: 1,000 draws and the edges, double 1e-12 and
    float 1e-4; NaN/Inf -> ASMC_ERR_NONFINITE, a negative rate or per_speed, or an infinite per_speed
    -> ASMC_ERR_ARGUMENT (zeroed); at rest with no rate no correction is left."""
    sets = sil_inputs.input_sets(sil_inputs.TURN, 1000)
    for precision, turn in _limit_builds(binding_library, sets, "turn_limit", sil_compare.compare_turn, "turn limit",
                                         "invalid rate, per_speed"):
        rows = sets["turn limit: standing start"]
        out, codes = turn(rows)
        v_passed = sil_reference._rounded(rows, precision)[:, 0]
        assert np.all(out[:, 1] == 0.0) and np.all(out[:, 0] == v_passed)  # v passes
        assert set(codes[rows[:, 1] != 0]) == {CODES["ASMC_TURN_LIMITED"]}  # no turn at rest
        _, codes = turn(sets["turn limit: random (seed 0)"])
        assert 100 < np.sum(codes == CODES["ASMC_TURN_LIMITED"]) < 900  # both sides of the bound drawn


def test_ramp_c_matches_the_python_ramp(binding_library):
    """asmc_ramp against verify.sim.plant.ramp: 1,000 draws and the edges, double 1e-12 and float 1e-4;
    NaN/Inf -> ASMC_ERR_NONFINITE, a non-positive accel_limit, radius or dt -> ASMC_ERR_ARGUMENT (zeroed)."""
    sets = sil_inputs.input_sets(sil_inputs.RAMP, 1000)
    for precision, ramp in _limit_builds(binding_library, sets, "ramp", sil_compare.compare_ramp, "ramp",
                                         "invalid accel, radius, dt"):
        start = sets["ramp: standing start"]
        out, codes = ramp(start)
        assert np.all(codes == CODES["ASMC_RAMPED"])
        # one common factor: the ratio of the two commands (the turn) is kept from rest
        np.testing.assert_allclose(out[:, 0] * start[:, 1], out[:, 1] * start[:, 0], rtol=1e-6)
        draws = sets["ramp: random (seed 0)"]
        assert sil_compare.compare_ramp("draws", draws, *ramp(draws), precision).compared == 1000


def test_the_sil_needs_no_dev_extra():
    """``python -m verify.c.sil`` is a `make demo` step: its inputs come from NumPy, not hypothesis."""
    import subprocess
    import sys

    code = ("import sys\nfrom verify.c import sil\nsets = sil.draw_sets(50)\n"
            "print('hypothesis' in sys.modules, sorted(sets))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False ['law', 'ramp', 'turn limit', 'wheels']"
