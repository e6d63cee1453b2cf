"""The benchmark's hand-written law (the one independent copy) agrees with the generated code.

An independent cross-check of the generator: the same law typed by hand from the derivation
gives the same numbers and codes as the CasADi-generated C, in double and float.
"""
import numpy as np
import pytest

from tests.conftest import require_tool
from verify.bench import c_speed as bench_c
from verify.c.sil_inputs import edge_rows


@pytest.mark.parametrize("precision, tol", [("double", 1e-12), ("single", 1e-4)])
def test_hand_written_copy_agrees_with_generated(tmp_path, precision, tol):
    require_tool("gcc")
    exe = bench_c.build(tmp_path, precision)
    edges = edge_rows()
    rows = np.vstack([bench_c.bench_inputs(512, seed=1), edges["NaN/Inf in every field"], edges["invalid gains"],
                      edges["singular set"], edges["large errors"]])
    gen_ns, hand_ns, dv, dw, mismatches = bench_c.measure(exe, rows, reps=1)
    assert mismatches == 0
    assert dv <= tol and dw <= tol
    assert gen_ns > 0 and hand_ns > 0  # timed, but no timing is asserted
