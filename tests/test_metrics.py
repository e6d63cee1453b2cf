"""Metrics on synthetic signals whose answers are known in closed form."""
import math
from types import SimpleNamespace

import numpy as np
import pytest

from verify.sim import metrics


def test_value_at_interpolates():
    t = np.linspace(0, 2, 201)
    e = 3 * t + 1
    assert metrics.value_at(t, e, 0.6) == pytest.approx(2.8)
    assert metrics.value_at(t, e, 0.605) == pytest.approx(2.815)
    assert math.isnan(metrics.value_at(t, e, 5.0))


def test_settling_time_of_linear_decay():
    """e = 0.01 (1 - t): it enters 2 mm at t = 0.8 and stays."""
    t = np.linspace(0, 1, 101)
    assert metrics.settling_time(t, 0.01 * (1 - t)) == pytest.approx(0.8)


def test_settling_time_counts_the_last_excursion():
    t = np.linspace(0, 10, 1001)
    e = np.where((t > 5) & (t < 6), 0.01, 0.0)  # inside, a bump, inside again
    assert metrics.settling_time(t, e) == pytest.approx(6.0, abs=0.011)
    assert metrics.settling_time(t, np.zeros_like(t)) == 0.0
    assert metrics.settling_time(t, np.full_like(t, 0.01)) == math.inf
    assert metrics.settling_time(t, np.where(t > 9, 0.01, 0.0)) == math.inf


def test_settling_time_exponential():
    t = np.linspace(0, 5, 50001)
    e = 0.5 * np.exp(-2 * t)
    assert metrics.settling_time(t, e) == pytest.approx(math.log(0.5 / 0.002) / 2, abs=1e-4)


def test_steady_peak_and_rms_of_a_sine():
    """The last third of 0..30 s holds 5 whole periods of 2 s: RMS = A / sqrt(2)."""
    t = np.linspace(0, 30, 30001)
    e = 0.05 * np.sin(math.pi * t) + np.where(t < 10, 1.0, 0.0)  # transient before t = 10 excluded
    assert metrics.steady_peak(t, e) == pytest.approx(0.05, rel=1e-6)
    assert metrics.steady_rms(t, e) == pytest.approx(0.05 / math.sqrt(2), rel=1e-3)


def test_total_variation():
    assert metrics.total_variation(np.array([0.0, 1.0, -1.0, 2.0])) == pytest.approx(6.0)
    t = np.linspace(0, 1, 1001)
    assert metrics.total_variation(np.sin(2 * math.pi * t)) == pytest.approx(4.0, rel=1e-5)


def test_batch_metrics_on_a_synthetic_result():
    """A hand-made result: robot 0.01 m right of a circle for all time, heading 2 deg off, c = 2."""
    t = np.linspace(0, 3, 301)
    xd, yd = np.sin(t), np.cos(t)
    res = SimpleNamespace(
        t=t, xd=xd[None], yd=yd[None], x=(xd + 0.01)[None], y=yd[None], thetad=(-t)[None],
        theta=(-t + math.radians(2))[None], v=np.ones((1, 301)), w=np.where(t > 1.5, -1.0, 0.0)[None],
        wl=np.full((1, 301), 2.0), wr=np.full((1, 301), -3.0), wheel_radius=np.array([0.3]),
        singular=np.zeros((1, 301), bool), saturated=(t < 0.1)[None], sigma_est=np.zeros((1, 301)),
        gains=np.array([[1.5, 1.5, 3.0, 3.0, 1.5, 0.5, 2.0]]))
    m = metrics.batch_metrics(res)
    assert m["pos_err_0.6"][0] == pytest.approx(0.01)
    assert m["head_err_1.0"][0] == pytest.approx(2.0)
    assert m["settle_2mm"][0] == math.inf
    assert m["ss_peak_x"][0] == pytest.approx(0.01) and m["ss_peak_y"][0] == pytest.approx(0.0)
    assert m["ss_rms"][0] == pytest.approx(0.01)
    assert m["peak_wheel_speed"][0] == pytest.approx(0.9)
    assert m["tv_v"][0] == 0.0 and m["tv_w"][0] == pytest.approx(1.0)
    assert m["saturated_steps"][0] == 10 and m["singular_steps"][0] == 0
    assert m["domain_use"][0] == pytest.approx(2.0 * 0.01, rel=1e-4)  # c |X_e|, the 1 cm error along the heading
    assert set(m) == set(metrics.METRICS)


def test_wrap():
    assert metrics.wrap(np.array([3 * math.pi / 2]))[0] == pytest.approx(-math.pi / 2)


def test_a_run_passing_through_the_band_at_its_end_never_settles():
    """66 mm off over the steady window, within 2 mm for its last 0.1 s (a physics run once reported 19.89 s)."""
    t = np.linspace(0, 20, 401)
    e = np.where(t < 19.9, 0.066 * np.abs(np.sin(t)) + 0.003, 0.0005)
    assert metrics.settling_time(t, e) == math.inf
    assert metrics.settling_time(t, e, hold=0.0) == pytest.approx(19.9, abs=0.05)  # what the old rule said
    assert metrics.settling_time(t, np.where(t < 17.9, 0.066, 0.0005)) == pytest.approx(17.9, abs=0.05)


@pytest.mark.parametrize("freq", [0.6, 1.234, 3.3])
def test_oscillation_is_the_amplitude_of_a_sine_not_of_an_offset_or_a_drift(freq):
    from verify.sim.metrics import oscillation

    t = np.arange(0.0, 30.0, 0.01)
    sine = 0.003 * np.sin(2 * np.pi * freq * t + 0.4)
    values = oscillation(t, np.stack([0.02 + sine, 0.02 + 0.001 * t, 0.02 + 0.001 * t + sine]))
    assert values[0] == pytest.approx(0.003, rel=0.01) and values[1] == pytest.approx(0.0, abs=1e-9)
    assert values[2] == pytest.approx(0.003, rel=0.01)
    assert oscillation(t, np.where(t > 25, np.nan, sine)) == np.inf
