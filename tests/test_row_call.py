"""The one-row calls of the closed loop (`codegen.row_call`) give what the batch calls give, bit for bit: the
same C, other buffers. The IMU estimator stepped with its state carried in the buffers agrees with the C
keeping the state itself over a whole sequence (``asmc_slope_sil_sequence``)."""
import numpy as np
import pytest

from codegen import binding
from codegen.binding import OnlineSlopeEstimator, load
from derivations.slope_estimator_numeric import DEFAULT_PARAMS

WIDTHS = {"control": binding.LAW_WIDTH, "recover": binding.RECOVER_WIDTH, "wheels": binding.WHEEL_WIDTH,
          "turn_limit": binding.TURN_WIDTH, "ramp": binding.RAMP_WIDTH, "aid": binding.AID_WIDTH,
          "lookahead": binding.LOOKAHEAD_WIDTH}


@pytest.fixture(scope="module")
def lib():
    return load()


@pytest.mark.parametrize("name", sorted(WIDTHS))
def test_one_row_calls_equal_the_batch_calls(lib, name):
    rng = np.random.default_rng(7)
    rows = rng.uniform(-2.0, 2.0, (200, WIDTHS[name]))
    rows[::3, :] = np.abs(rows[::3, :])  # positive gains, radii, limits on some rows: ok codes as well as errors
    out, codes = getattr(lib, name)(rows)
    out = np.asarray(out).reshape(len(rows), -1)
    call = getattr(lib.row_calls(), name)
    for row, want, code in zip(rows.tolist(), out, codes, strict=True):
        got, got_code = call(row)
        got = got[1:] if name == "aid" else got  # the batch call drops the code the C writes in front
        assert got_code == code
        assert np.array(got).tobytes() == want.tobytes()
    assert len({int(c) for c in codes}) > 1  # both ok and error rows were met


def test_imu_estimator_stepped_from_python_equals_the_c_sequence(lib):
    rng = np.random.default_rng(3)
    n = 300
    t = np.arange(n) * 0.01
    pose = np.column_stack([np.cos(0.2 * t) * 5, np.sin(0.2 * t) * 5, 0.2 * t + np.pi / 2])
    pose += rng.normal(0, 2e-3, (n, 3))
    gravity = np.tile([0.05, -0.17, -0.98], (n, 1)) + rng.normal(0, 1e-3, (n, 3))
    wheels = np.column_stack([np.full(n, 3.2), np.full(n, 3.5)]) + rng.normal(0, 0.01, (n, 2))
    reference = np.tile([1.0, 0.2], (n, 1))
    rows = np.column_stack([pose, gravity, wheels, np.full(n, 0.01), reference])
    vehicle = (0.3, 1.0)
    _, sequence = lib.slope_sequence(np.array(DEFAULT_PARAMS.as_tuple()), np.array(vehicle), rows)
    est = OnlineSlopeEstimator(lib, DEFAULT_PARAMS, vehicle)
    stepped = [est.update(p, g, w, r, 0.01) for p, g, w, r in zip(pose, gravity, wheels, reference, strict=True)]
    assert [code for code, _ in stepped] == sequence[:, 0].astype(int).tolist()
    assert np.array([out for _, out in stepped]).tobytes() == sequence[:, 1:6].tobytes()
    assert np.array(est.state).tobytes() == sequence[-1, 6:].tobytes()
    assert np.ptp(sequence[:, 1]) > 0  # the estimate moved: the state was carried
