"""The online estimator cross-built for a Cortex-M4F and run under QEMU agrees with the Python reference."""
import shutil

import pytest

from verify.c import estimator_pil
from verify.c.pil import run_qemu

pytestmark = [pytest.mark.needs_arm, pytest.mark.needs_qemu, pytest.mark.slow,
              pytest.mark.skipif(shutil.which("arm-none-eabi-gcc") is None or shutil.which("qemu-system-arm") is None,
                                 reason="needs arm-none-eabi-gcc and qemu-system-arm")]


def test_estimator_pil_agrees(tmp_path):
    rows, labels = estimator_pil.inputs(40)
    codes, expected = estimator_pil.reference(rows)
    _, elf, _ = estimator_pil.build(rows, tmp_path)
    got = estimator_pil.parse(run_qemu(elf, 120.0), len(rows))
    assert [g[0] for g in got] == codes
    assert set(codes) == {0, -1, -4}  # the error rows reach both codes
    for (_code, est, _), exp in zip(got, expected):
        assert max(abs(a - b) / max(1.0, abs(b)) for a, b in zip(est, exp)) <= estimator_pil.TOLERANCE
