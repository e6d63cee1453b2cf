"""The generated online estimator (C) against its Python reference: rows, error codes, closed loop."""
import pytest

from verify.c import estimator_sil


@pytest.fixture(scope="module")
def libraries(binding_library):
    return {p: binding_library(p) for p in ("double", "single")}


@pytest.mark.parametrize("precision", ["double", "single"])
def test_rows_agree_and_errors_leave_state_unchanged(libraries, precision):
    r = estimator_sil.compare_rows(libraries[precision], precision, 5000, seed=1)
    assert r["codes_equal"] and r["unchanged_on_error"]
    assert r["errors"] > 0 and r["outliers"] > 0  # the draw reaches the error and gate branches
    assert r["worst"] <= r["tolerance"], r
    assert r["code_only"] <= 0.001 * r["rows"]


@pytest.mark.parametrize("precision", ["double", "single"])
def test_null_arguments(libraries, precision):
    assert libraries[precision].null_checks("estimator") == 0


def test_closed_loop_run_agrees(libraries):
    runs = estimator_sil.closed_loop_runs(quick=True)[:1]
    for precision in ("double", "single"):
        for c in estimator_sil.compare_closed_loop(libraries[precision], precision, runs):
            assert c["passed"], c
            if precision == "double":
                assert c["vs_simulator"] <= 1e-12


@pytest.mark.slow
@pytest.mark.parametrize("precision", ["double", "single"])
def test_full_sil(libraries, precision):
    r = estimator_sil.compare_rows(libraries[precision], precision, 100_000, seed=2)
    assert r["passed"] and r["code_only"] <= 0.001 * r["rows"], r
    for c in estimator_sil.compare_closed_loop(libraries[precision], precision,
                                               estimator_sil.closed_loop_runs(quick=False)):
        assert c["passed"], c
