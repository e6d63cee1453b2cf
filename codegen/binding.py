"""The one ctypes binding of the generated C: a shared library of ``codegen/generated/`` and typed batch calls.

`build` compiles the generated C with the batch harnesses of ``codegen/harness/`` (strict flags,
double or float with ``-DASMC_SINGLE``) into a shared library; `Library` calls it on batches of
rows of doubles (a float build converts at the boundary, as firmware would receive them);
`load` builds once per process and folder. The SIL check (`verify.c.sil`), the estimator SIL,
the physics plant's controller (`verify.physics`) and the campaigns on it use this, nothing else.

Row layouts (one row per call; ``out`` and the return codes per row):

``control``   `LAW_WIDTH`: `derivations.numeric.LAW_ARGS` (pose 3, reference 5, sigma, gains 7)
              -> (v, omega), ``asmc_control``
``recover``   `RECOVER_WIDTH`: the law row, the recovery mode (0 stop, 1 blend) and its 9
              parameters (`derivations.recovery.RECOVERY_PARAMS`) -> (v, omega), ``asmc_control_recover``
``wheels``    `WHEEL_WIDTH`: v, omega, i_L, i_R, wheel_radius, track_width, wheel_speed_limit
              -> (left, right, scale), ``asmc_wheel_speeds``
``turn_limit`` `TURN_WIDTH`: v, omega, omega_ref, v_applied, rate, per_speed -> (v, omega), ``asmc_turn_limit``
``ramp``      `RAMP_WIDTH`: command left, right, scale, previous left, right, accel_limit,
              wheel_radius, dt -> (left, right, scale), ``asmc_ramp``; ``ramp_turn_first`` the same rows,
              ``asmc_ramp_turn_first``
``slip_model`` `SLIP_MODEL_WIDTH`: gravity_body[3], v, omega, the 13 coefficients
              (`derivations.slope_model.COEFFICIENT_NAMES`) -> (sigma, i_left, i_right, track_scale,
              x_eff), ``asmc_slip_model_evaluate`` (on error the row keeps 42, what *out held before)
estimator     ``asmc_estimator_init`` / ``asmc_estimator_update`` (`estimator_rows`,
              `estimator_sequence`, `estimator_init`; `OnlineEstimator` steps it period by period)
``aid``       `AID_WIDTH`: `derivations.field_loop.AID_ARGS` (state, inputs, parameters; binding 0/1)
              -> (engaged, turn_rate, turn_per_speed, accel_limit, new state 5), ``asmc_aid_rule_update``
``pose_filter`` `POSE_FILTER_WIDTH`: `derivations.pose_filter.POSE_FILTER_ARGS` (state, inputs with b_eff as the
              track and track_scale 1, gains) -> (filtered x, y, theta, new state 4), ``asmc_pose_filter_update``
``lookahead`` `LOOKAHEAD_WIDTH`: `derivations.field_loop.LOOKAHEAD_ARGS` (c0, x_eff) -> c_k,
              ``asmc_lookahead_gain`` (on error the row keeps 42, what *c held before)
IMU estimator ``asmc_estimator_init_imu`` / ``_set_reference`` / ``_update_imu`` (`slope_rows`,
              `slope_sequence`, `slope_init`; `OnlineSlopeEstimator` steps it period by period)

Examples
--------
>>> lib = load()
>>> out, codes = lib.wheels([[1.0, 0.0, 0.0, 0.0, 0.5, 1.0, 10.0]])   # 1 m/s straight on 0.5 m wheels
>>> out.tolist(), codes.tolist()
([[2.0, 2.0, 1.0]], [0])
"""
import ctypes
import os
import re
import tempfile
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from codegen.row_call import EstimatorStep, RowCall
from common.errors import UserError
from derivations.field_loop import AID_ARGS, AID_PARAM_NAMES, LOOKAHEAD_ARGS
from derivations.numeric import LAW_ARGS
from derivations.pose_filter import POSE_FILTER_ARGS
from derivations.recovery import RECOVERY_PARAMS
from derivations.slope_estimator import PARAM_NAMES as SLOPE_PARAMS
from derivations.slope_estimator import STATE_NAMES

from .cbuild import GENERATED, compile_c, generated_sources, write_law_row_header

ROOT = Path(__file__).resolve().parents[1]
HARNESS_DIR = Path(__file__).resolve().parent / "harness"
"""Batch entry points of the library: ``harness.c`` (law, wheels, ramp, turn limit; with
``-DASMC_SIL_MAIN`` a stdin/stdout program for sanitizer builds), ``recover_harness.c``,
``estimator_harness.c``, ``slope_estimator_harness.c``, ``aid_rule_harness.c``, ``lookahead_harness.c``,
``slip_model_harness.c``, ``pose_filter_harness.c``."""
HARNESSES = ("harness.c", "recover_harness.c", "estimator_harness.c", "slope_estimator_harness.c",
             "aid_rule_harness.c", "lookahead_harness.c", "slip_model_harness.c", "pose_filter_harness.c")
DEFAULT_BUILD = ROOT / "build" / "binding"
LAW_WIDTH, WHEEL_WIDTH, RAMP_WIDTH, TURN_WIDTH = len(LAW_ARGS), 7, 8, 6
RECOVER_WIDTH = LAW_WIDTH + 1 + len(RECOVERY_PARAMS)
SLIP_MODEL_WIDTH, SLIP_MODEL_OUT = 5 + 13, 5
ESTIMATOR_IN, ESTIMATOR_OUT, ESTIMATOR_SEQUENCE_IN = 17, 15, 6
"""Estimator rows: in = state (11, `derivations.estimator_numeric.STATE_FIELDS`), pose now (3),
wheels (2), dt; out = code, sigma, i_left, i_right, new state (11); a sequence row = pose,
wheels, dt (from init, the state carried in C)."""
AID_WIDTH, LOOKAHEAD_WIDTH, POSE_FILTER_WIDTH = len(AID_ARGS), len(LOOKAHEAD_ARGS), len(POSE_FILTER_ARGS)
SLOPE_STATE = len(STATE_NAMES)
SLOPE_SEQUENCE_IN = 11
SLOPE_IN, SLOPE_OUT = SLOPE_STATE + SLOPE_SEQUENCE_IN, 6 + SLOPE_STATE
"""IMU estimator rows: a sequence row = pose now (3), gravity now (3), wheels held (2), dt, reference
(v_d, omega_d); a row = state (`derivations.slope_estimator.STATE_NAMES`), then a sequence row; out =
code, sigma, i_left, i_right, track_scale, x_eff, new state."""
_DP, _IP = ctypes.POINTER(ctypes.c_double), ctypes.POINTER(ctypes.c_int)
BATCH_CALLS = {"control": ("asmc_sil_control_batch", LAW_WIDTH, 2),
               "recover": ("asmc_sil_recover_batch", RECOVER_WIDTH, 2),
               "wheels": ("asmc_sil_wheels_batch", WHEEL_WIDTH, 3),
               "turn_limit": ("asmc_sil_turn_batch", TURN_WIDTH, 2), "ramp": ("asmc_sil_ramp_batch", RAMP_WIDTH, 3),
               "ramp_turn_first": ("asmc_sil_ramp_turn_first_batch", RAMP_WIDTH, 3),
               "aid": ("asmc_aid_sil_rows", AID_WIDTH, 10),
               "lookahead": ("asmc_lookahead_sil_rows", LOOKAHEAD_WIDTH, 1),
               "pose_filter": ("asmc_pose_filter_sil_rows", POSE_FILTER_WIDTH, 7),
               "slip_model": ("asmc_slip_sil_evaluate_batch", SLIP_MODEL_WIDTH, SLIP_MODEL_OUT)}
"""`Library` call -> (its batch entry point ``void f(int n, const double *in, double *out, int *codes)``,
numbers per input row, numbers per output row): the one layout the batch and the one-row calls share."""
NULL_CHECKS = {"aid": "asmc_aid_sil_null_checks", "pose_filter": "asmc_pose_filter_sil_null_checks",
               "lookahead": "asmc_lookahead_sil_null_checks", "slip_model": "asmc_slip_sil_null_checks",
               "slope": "asmc_slope_sil_null_checks", "estimator": "asmc_est_sil_null_checks"}
"""`Library.null_checks` key -> the harness function that calls that part of the C API with each NULL argument
(and the checks named in the harness), returning the number of calls that misbehaved."""
DEFAULT_PARAMS = {"aid": ("asmc_aid_sil_default_params", len(AID_PARAM_NAMES)),
                  "pose_filter": ("asmc_pose_filter_sil_default_params", 2)}
"""`Library.default_params` key -> (harness function, count): ``ASMC_DEFAULT_AID_RULE``, ``..._POSE_FILTER``."""
C_CALLS = {"control": ("asmc_control",), "recover": ("asmc_control_recover",), "wheels": ("asmc_wheel_speeds",),
           "turn_limit": ("asmc_turn_limit",), "ramp": ("asmc_ramp",),
           "ramp_turn_first": ("asmc_ramp_turn_first",), "aid": ("asmc_aid_rule_update",),
           "lookahead": ("asmc_lookahead_gain",), "pose_filter": ("asmc_pose_filter_update",),
           "slip_model": ("asmc_slip_model_evaluate",),
           "estimator_rows": ("asmc_estimator_update",),
           "slope_rows": ("asmc_estimator_set_reference", "asmc_estimator_update_imu")}
"""The generated C functions each per-row `Library` call makes, in order (the table above)."""


def header_constants(generated=GENERATED):
    """({return-code name: value}, {precision: ASMC_SINGULAR_EPS}) read from the generated header."""
    text = (Path(generated) / "antislip_smc.h").read_text(encoding="utf-8")
    codes = {m[1]: int(m[2]) for m in
             re.finditer(r"#define (ASMC_(?:OK|ERR_\w+|RECOVERING|RAMPED|TURN_LIMITED))\s+\(?(-?\d+)\)?", text)}
    block = re.search(r"#ifdef ASMC_SINGLE\n#define ASMC_SINGULAR_EPS (\S+)f\n#else\n#define ASMC_SINGULAR_EPS (\S+)\n",
                      text)
    return codes, {"single": float(block[1]), "double": float(block[2])}


CODES, SINGULAR_EPS = header_constants()
"""The C API's return codes (``ASMC_OK``, ``ASMC_ERR_*``, ...) and its singular-set threshold per precision."""


def build(build_dir=DEFAULT_BUILD, precision="double", generated=GENERATED):
    """The generated C (of ``generated``) plus `HARNESSES` as a shared library; returns its path."""
    build_dir = Path(build_dir)
    out = build_dir / f"libasmc_binding_{precision}.so"
    return compile_c([*generated_sources(generated), *(HARNESS_DIR / h for h in HARNESSES)], out, precision,
                     shared=True, include=[write_law_row_header(build_dir)], generated=generated)


_LOADED = {}


def load(build_dir=None, precision="double"):
    """`Library` of `build`, compiled once per process and folder (default ``build/binding``).

    Compiled in a private temporary folder and moved into ``build_dir`` in one rename, so
    processes building at the same time (campaign workers, tests) never load a half-written
    library.
    """
    build_dir = Path(build_dir or DEFAULT_BUILD)
    key = (str(build_dir), precision)
    if key not in _LOADED:
        build_dir.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(dir=build_dir) as tmp:
            built = build(tmp, precision)
            final = build_dir / built.name
            os.replace(built, final)
        _LOADED[key] = Library(final)
    return _LOADED[key]


def _doubles(a):
    return np.ascontiguousarray(a, dtype=np.float64)


def _rows(rows, width):
    """``rows`` as a C-contiguous (N, width) double array; ValueError on another width."""
    rows = np.atleast_2d(_doubles(rows))
    if rows.ndim != 2 or rows.shape[1] != width:
        raise ValueError(f"expected rows of {width} numbers, got shape {rows.shape}")
    return rows


class Library:
    """Typed calls of a library `build` made; every batch call takes rows (N, width) of numbers."""

    def __init__(self, path):
        self.path = Path(path)
        self.lib = ctypes.CDLL(str(path))
        for name, _, _ in BATCH_CALLS.values():
            getattr(self.lib, name).argtypes = [ctypes.c_int, _DP, _DP, _IP]
            getattr(self.lib, name).restype = None
        for name in ("asmc_est_sil_rows", "asmc_est_sil_sequence"):
            getattr(self.lib, name).argtypes = [_DP, _DP, ctypes.c_int, _DP, _DP]
            getattr(self.lib, name).restype = ctypes.c_int
        for name in ("asmc_slope_sil_rows", "asmc_slope_sil_sequence"):
            getattr(self.lib, name).argtypes = [_DP, _DP, ctypes.c_int, _DP, _DP]
            getattr(self.lib, name).restype = ctypes.c_int
        for name in NULL_CHECKS.values():
            getattr(self.lib, name).restype = ctypes.c_int
        for name, _ in DEFAULT_PARAMS.values():
            getattr(self.lib, name).argtypes = [_DP]
            getattr(self.lib, name).restype = None
        self.lib.asmc_slope_sil_init.argtypes = [_DP, _DP, _DP]
        self.lib.asmc_slope_sil_init.restype = ctypes.c_int
        self.lib.asmc_slope_sil_header_params.argtypes = [_DP]
        self.lib.asmc_slope_sil_header_params.restype = None
        self.lib.asmc_est_sil_init.argtypes = [_DP, _DP, _DP]
        self.lib.asmc_est_sil_init.restype = ctypes.c_int
        self.lib.asmc_sil_default_recovery.argtypes = [_DP]
        self.lib.asmc_sil_default_recovery.restype = None

    def _batch(self, call, rows):
        fn, width_in, width_out = BATCH_CALLS[call]
        fn = getattr(self.lib, fn)
        rows = _rows(rows, width_in)
        out = np.empty((len(rows), width_out))
        codes = np.empty(len(rows), dtype=np.intc)
        fn(len(rows), rows.ctypes.data_as(_DP), out.ctypes.data_as(_DP), codes.ctypes.data_as(_IP))
        return out, codes.astype(int)

    def control(self, rows):
        """(out[N, 2] = (v, omega), codes[N]) of ``asmc_control`` on rows of `LAW_WIDTH`."""
        return self._batch("control", rows)

    def recover(self, rows):
        """(out[N, 2] = (v, omega), codes[N]) of ``asmc_control_recover`` on rows of `RECOVER_WIDTH`."""
        return self._batch("recover", rows)

    def wheels(self, rows):
        """(out[N, 3] = (left, right, scale), codes[N]) of ``asmc_wheel_speeds`` on rows of `WHEEL_WIDTH`."""
        return self._batch("wheels", rows)

    def turn_limit(self, rows):
        """(out[N, 2] = (v, omega), codes[N]) of ``asmc_turn_limit`` on rows of `TURN_WIDTH`."""
        return self._batch("turn_limit", rows)

    def ramp(self, rows, turn_first=False):
        """(out[N, 3] = (left, right, scale), codes[N]) of ``asmc_ramp`` (``asmc_ramp_turn_first``) on rows of
        `RAMP_WIDTH`."""
        return self._batch("ramp_turn_first" if turn_first else "ramp", rows)

    def aid(self, rows):
        """(out[N, 9] = (engaged, turn_rate, turn_per_speed, accel_limit, new state 5), codes[N]) of
        ``asmc_aid_rule_update`` on rows of `AID_WIDTH`."""
        out, codes = self._batch("aid", rows)
        return out[:, 1:], codes

    def pose_filter(self, rows):
        """(out[N, 7] = (filtered x, y, theta, new state 4), codes[N]) of ``asmc_pose_filter_update`` on rows of
        `POSE_FILTER_WIDTH`."""
        return self._batch("pose_filter", rows)

    def null_checks(self, part):
        """0 when the `NULL_CHECKS` ``part`` of the C API refuses every NULL argument (and passes its harness's
        other checks); else how many calls misbehaved."""
        return int(getattr(self.lib, NULL_CHECKS[part])())

    def default_params(self, part):
        """The header's defaults of ``part`` (`DEFAULT_PARAMS`), in the C struct's field order."""
        name, count = DEFAULT_PARAMS[part]
        out = np.empty(count)
        getattr(self.lib, name)(out.ctypes.data_as(_DP))
        return out

    def lookahead(self, rows):
        """(c[N], codes[N]) of ``asmc_lookahead_gain`` on rows (c0, x_eff); 42 where the call refused the row."""
        out, codes = self._batch("lookahead", rows)
        return out[:, 0], codes

    def slip_model(self, rows):
        """(out[N, 5] = (sigma, i_left, i_right, track_scale, x_eff), codes[N]) of ``asmc_slip_model_evaluate``."""
        return self._batch("slip_model", rows)

    def row_calls(self):
        """The per-period entry points as `codegen.row_call.RowCall` (one row of Python numbers, no arrays),
        named and laid out as the batch calls; ``aid``'s out keeps the code in front. One set per run."""
        return SimpleNamespace(**{key: RowCall(getattr(self.lib, fn), w_in, w_out)
                                  for key, (fn, w_in, w_out) in BATCH_CALLS.items()})

    def default_recovery(self):
        """``ASMC_DEFAULT_RECOVERY`` of the generated gains header: mode, then its 9 parameters."""
        out = np.empty(1 + len(RECOVERY_PARAMS))
        self.lib.asmc_sil_default_recovery(out.ctypes.data_as(_DP))
        return out

    def _estimator(self, name, params, vehicle, rows, width, out_width=ESTIMATOR_OUT):
        params, vehicle, rows = _doubles(params), _doubles(vehicle), _rows(rows, width)
        out = np.zeros((len(rows), out_width))
        code = getattr(self.lib, name)(params.ctypes.data_as(_DP), vehicle.ctypes.data_as(_DP), len(rows),
                                       rows.ctypes.data_as(_DP), out.ctypes.data_as(_DP))
        return int(code), out

    def estimator_rows(self, params, vehicle, rows):
        """(init code, out[N, ESTIMATOR_OUT]): one ``asmc_estimator_update`` per row, from the row's state."""
        return self._estimator("asmc_est_sil_rows", params, vehicle, rows, ESTIMATOR_IN)

    def estimator_sequence(self, params, vehicle, rows):
        """(init code, out[N, ESTIMATOR_OUT]): ``asmc_estimator_init``, then one update per row, state kept in C."""
        return self._estimator("asmc_est_sil_sequence", params, vehicle, rows, ESTIMATOR_SEQUENCE_IN)

    def estimator_init(self, params, vehicle):
        """(code, state (11,)) of ``asmc_estimator_init`` (the state layout of `ESTIMATOR_IN`'s first 11 columns)."""
        state = np.zeros(ESTIMATOR_IN - ESTIMATOR_SEQUENCE_IN)
        code = self.lib.asmc_est_sil_init(_doubles(params).ctypes.data_as(_DP),
                                          _doubles(vehicle).ctypes.data_as(_DP), state.ctypes.data_as(_DP))
        return int(code), state

    def slope_rows(self, params, vehicle, rows):
        """(init code, out[N, SLOPE_OUT]): one IMU-estimator period per row, from the row's state."""
        return self._estimator("asmc_slope_sil_rows", params, vehicle, rows, SLOPE_IN, SLOPE_OUT)

    def slope_sequence(self, params, vehicle, rows):
        """(init code, out[N, SLOPE_OUT]): ``asmc_estimator_init_imu``, then one period per row, state kept in C."""
        return self._estimator("asmc_slope_sil_sequence", params, vehicle, rows, SLOPE_SEQUENCE_IN, SLOPE_OUT)

    def slope_init(self, params, vehicle):
        """(code, state (SLOPE_STATE,)) of ``asmc_estimator_init_imu``."""
        state = np.zeros(SLOPE_STATE)
        code = self.lib.asmc_slope_sil_init(_doubles(params).ctypes.data_as(_DP),
                                            _doubles(vehicle).ctypes.data_as(_DP), state.ctypes.data_as(_DP))
        return int(code), state

    def slope_header_params(self):
        """(tuned, naive): ``ASMC_TUNED_SLOPE_ESTIMATOR_PARAMS`` and ``ASMC_NAIVE_...`` of the gains header."""
        out = np.empty(2 * len(SLOPE_PARAMS))
        self.lib.asmc_slope_sil_header_params(out.ctypes.data_as(_DP))
        return out[:len(SLOPE_PARAMS)], out[len(SLOPE_PARAMS):]



class OnlineEstimator:
    """The generated C estimator stepped one control period at a time, its state kept here.

    Each `update` is one ``asmc_estimator_update`` call on the state the previous call left: the
    pose measured now, the wheel angular speeds applied over the period that just ended, the
    period length.

    Parameters
    ----------
    lib : Library
    params : derivations.estimator_numeric.EstimatorParams
    vehicle : (wheel_radius, track_width)

    Examples
    --------
    >>> from derivations.estimator_numeric import DEFAULT_ESTIMATOR
    >>> est = OnlineEstimator(load(), DEFAULT_ESTIMATOR, (0.3, 1.0))
    >>> est.update((0.0, 0.0, 0.0), (0.0, 0.0), 0.01)   # the first call stores the pose
    (0, (0.0, 0.0, 0.0))
    """

    def __init__(self, lib, params, vehicle):
        self.lib = lib
        self.params = np.array(params.as_tuple(), dtype=float)
        self.vehicle = np.array(vehicle, dtype=float)
        code, state = lib.estimator_init(self.params, self.vehicle)
        if code != 0:
            raise UserError(f"estimate.online: asmc_estimator_init returned {code} (invalid parameters or vehicle)")
        self._step = EstimatorStep(lib.lib.asmc_est_sil_rows, self.params, self.vehicle, state.tolist(),
                                   ESTIMATOR_SEQUENCE_IN, ESTIMATOR_OUT - len(state))

    @property
    def state(self):
        """The estimator state the next update starts from (`ESTIMATOR_IN`'s first 11 columns)."""
        return self._step.state

    def update(self, pose, applied, dt):
        """(code, (sigma, i_left, i_right)); on an error code the state is unchanged (C contract)."""
        _, out = self._step((*pose, *applied, dt))
        return int(out[0]), tuple(out[1:4])


class OnlineSlopeEstimator:
    """The generated C IMU estimator stepped one control period at a time, its state kept here.

    Each `update` is ``asmc_estimator_set_reference`` then ``asmc_estimator_update_imu`` on the
    state the previous call left.

    Parameters
    ----------
    lib : Library
    params : derivations.slope_estimator_numeric.SlopeEstimatorParams
    vehicle : (wheel_radius, track_width)

    Examples
    --------
    >>> from derivations.slope_estimator_numeric import DEFAULT_PARAMS
    >>> est = OnlineSlopeEstimator(load(), DEFAULT_PARAMS, (0.3, 1.0))
    >>> code, (sigma, i_left, i_right, chi, x_eff) = est.update((0, 0, 0), (0, 0, -1), (0, 0), (0, 0), 0.01)
    >>> code, round(chi, 4)   # the prior's track scale 1 / k_0
    (0, 1.793)
    """

    def __init__(self, lib, params, vehicle):
        self.lib = lib
        self.params = np.array(params.as_tuple(), dtype=float)
        self.vehicle = np.array(vehicle, dtype=float)
        code, state = lib.slope_init(self.params, self.vehicle)
        if code != 0:
            raise UserError(f"slope estimator: asmc_estimator_init_imu returned {code} (invalid parameters or vehicle)")
        self._step = EstimatorStep(lib.lib.asmc_slope_sil_rows, self.params, self.vehicle, state.tolist(),
                                   SLOPE_SEQUENCE_IN, SLOPE_OUT - SLOPE_STATE)

    @property
    def state(self):
        """The estimator state the next period starts from (`derivations.slope_estimator.STATE_NAMES`)."""
        return self._step.state

    def update(self, pose, gravity, applied, reference, dt):
        """(code, (sigma, i_left, i_right, track_scale, x_eff)); on an error code the state is unchanged."""
        _, out = self._step((*pose, *gravity, *applied, dt, *reference))
        return int(out[0]), tuple(out[1:6])
