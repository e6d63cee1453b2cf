"""The pose filter cross-built for a Cortex-M4F and run under QEMU agrees with the NumPy reference."""
import shutil

import pytest

from verify.c import pil_check
from verify.c import pose_filter_pil as pil

pytestmark = [pytest.mark.needs_arm, pytest.mark.needs_qemu, pytest.mark.slow,
              pytest.mark.skipif(shutil.which("arm-none-eabi-gcc") is None or shutil.which("qemu-system-arm") is None,
                                 reason="needs arm-none-eabi-gcc and qemu-system-arm")]


def test_pose_filter_pil_agrees(tmp_path):
    rows, labels = pil.inputs(1.0)
    codes, expected = pil.reference(rows)
    r = pil_check.run_against(rows, labels, codes, expected, lambda rows: pil.build(rows, tmp_path), pil.parse,
                              pil.TOLERANCE, 300.0, "asmc_pose_filter_update")
    assert not r.bad, r.bad[:5]
    assert {0, -1, -4} <= set(codes)  # the error rows reach every code
    assert r.painted > 0 and r.stack.total >= r.painted  # the painted stack was read, within the static bound
