"""The pose filter cross-built for a Cortex-M4F and run under QEMU agrees with the NumPy reference."""
import shutil

import pytest

from verify.c import pose_filter_pil as pil
from verify.c.pil_build import compare_rows

pytestmark = [pytest.mark.needs_arm, pytest.mark.needs_qemu, pytest.mark.slow,
              pytest.mark.skipif(shutil.which("arm-none-eabi-gcc") is None or shutil.which("qemu-system-arm") is None,
                                 reason="needs arm-none-eabi-gcc and qemu-system-arm")]


def test_pose_filter_pil_agrees(tmp_path):
    rows, labels = pil.inputs(1.0)
    codes, expected = pil.reference(rows)
    _, elf, _ = pil.build(rows, tmp_path)
    got = pil.parse(pil.run_qemu(elf, 300.0), len(rows))
    worst, bad = compare_rows(got, codes, expected, labels, pil.TOLERANCE)
    assert not bad, bad[:5]
    assert {0, -1, -4} <= set(codes)  # the error rows reach every code
    assert max(s for _, _, s in got) > 0  # the painted stack was read
