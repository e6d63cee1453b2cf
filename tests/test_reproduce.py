"""Structure of the committed reproduction (fast); its staleness is checked by
tests/test_generated_current.py, which regenerates it (about 40 s)."""
import re
from pathlib import Path

import numpy as np
import pytest

from derivations.gains import Gains
from verify.paper.fits import FIT_DURATION, PAPER_CLAIMS, base_scenarios
from verify.sim.metrics import batch_metrics
from verify.sim.simulate import simulate_batch

GEN = Path(__file__).resolve().parents[1] / "verify" / "paper" / "generated"
REPORT = GEN / "reproduction.md"


@pytest.fixture(scope="module")
def report():
    if not REPORT.exists():
        pytest.fail("verify/paper/generated/reproduction.md missing: run `make reproduce`")
    return REPORT.read_text()


def test_every_figure_is_linked_and_exists(report):
    # every figure is linked from one of the reports in the folder (the reproduction, the online estimation)
    linked = [name for md in sorted(GEN.glob("*.md"))
              for name in re.findall(r"!\[[^\]]*\]\(figures/([^)]+)\)", md.read_text(encoding="utf-8"))]
    on_disk = sorted(p.name for p in (GEN / "figures").glob("*.png"))
    assert sorted(linked) == on_disk
    for n in range(3, 16):
        assert any(name.startswith(f"fig{n:02d}_") for name in on_disk), f"paper Fig. {n} not re-drawn"
    for name in on_disk:
        assert (GEN / "figures" / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_every_paper_claim_is_tabled(report):
    for _value, text in PAPER_CLAIMS.values():
        assert text in report
    assert "| claim | paper | ours (paper's law) | exact law | Kanayama (1990) |" in report
    assert "1 kHz" in report and "no wheel-speed limit" in report


def test_reported_number_comes_from_the_simulation(report):
    """Re-run the no-slip paper case with the reported gains: its 0.6 s error is the tabled one."""
    m = re.search(r"\*\*Chosen gains: ([^*]+)\*\*", report)
    gains = Gains.from_mapping({k.strip(): float(v) for k, v in (kv.split("=") for kv in m.group(1).split(","))})
    s = base_scenarios()["paper_noslip_circle"].with_(duration=FIT_DURATION, controller={"gains": gains})
    ours = batch_metrics(simulate_batch([s]))["pos_err_0.6"][0]
    row = next(line for line in report.splitlines() if line.startswith(f"| {PAPER_CLAIMS['pos_err_0.6'][1]} |"))
    tabled = float(row.split("|")[3].strip().split()[0])
    assert ours == pytest.approx(tabled, rel=5e-3)
    assert np.isfinite(ours)
