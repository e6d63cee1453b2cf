"""The tuner's two files: the firmware gains file and the tuning record, and their canonical text.

`tuning/optimize.py` builds one result dict; `tuning_files` splits it into

``gains.json``
    the firmware gains file of `derivations.gains.GainsFile` (law, reaching, law_sha256, the
    seven gains, the estimator's parameters, tuned_for, and the name of the record), which
    codegen reads through `derivations.gains.load_gains`;
``tuning_record.json``
    everything else: solver, scenario sets, weights, settings, per-scenario results, targets,
    requirements, audit, epsilon front, the estimator's bounds, start, tuned names and source
    (``estimator`` without ``params``), and ``gains_file``, the name of the gains file.

Both are written with `dumps` (sorted keys, floats rounded to `SIGNIFICANT` digits), the record
first, each atomically, after both were validated. `record_path` names the record of a gains
file: ``gains.json`` -> ``tuning_record.json``, ``my_gains.json`` -> ``my_gains_tuning_record.json``.
"""
import json
import math
from pathlib import Path

from common.errors import UserError
from common.files import read_json, write_atomic
from common.schema import parse
from derivations.gains import Gains, GainsFile, load_gains

SHIPPED_GAINS = Path(__file__).resolve().parent / "gains.json"
"""The committed firmware gains file (what `python -m codegen` generates ``codegen/generated/`` from)."""
SIGNIFICANT = 8
"""Significant digits written for every float (enough to reproduce the runs, stable across runs)."""
FIRMWARE_KEYS = ("law", "reaching", "law_sha256", "gains", "tuned_for")
"""Keys of the tuner's result that go to the gains file (with ``estimator.params`` and ``tuning_record``)."""
RECORD_REQUIRED = ("solver", "scenario_set", "heldout_set", "weights", "settings", "scenarios", "heldout",
                   "wheel_speed_limit_handling", "singular_set_handling")


def _rounded(value):
    if isinstance(value, bool) or value is None or isinstance(value, (int, str)):
        return value
    if isinstance(value, float):
        if not math.isfinite(value):
            return None if math.isnan(value) else ("inf" if value > 0 else "-inf")
        return float(f"{value:.{SIGNIFICANT}g}")
    if isinstance(value, dict):
        return {str(k): _rounded(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_rounded(v) for v in value]
    if hasattr(value, "item"):  # numpy scalar
        return _rounded(value.item())
    raise TypeError(f"cannot write {type(value).__name__} to a gains file")


def dumps(data):
    """The canonical text: sorted keys, 2-space indent, floats rounded to `SIGNIFICANT` digits."""
    return json.dumps(_rounded(data), indent=2, sort_keys=True, allow_nan=False) + "\n"


def record_path(gains_path):
    """The tuning record written beside a gains file.

    Examples
    --------
    >>> record_path("tuning/gains.json").as_posix(), record_path("robot/my_gains.json").as_posix()
    ('tuning/tuning_record.json', 'robot/my_gains_tuning_record.json')
    """
    gains_path = Path(gains_path)
    stem = "" if gains_path.stem == "gains" else f"{gains_path.stem}_"
    return gains_path.with_name(f"{stem}tuning_record.json")


def validate_record(record, where="tuning_record.json"):
    """``record`` when it holds what the tuner records (solver status, sets, per-scenario results); else `UserError`."""
    if not isinstance(record, dict):
        raise UserError(f"{where}: expected a JSON object")
    missing = [k for k in RECORD_REQUIRED if k not in record]
    if missing:
        raise UserError(f"{where}: missing keys {missing}")
    solver = record["solver"]
    if not isinstance(solver, dict) or not isinstance(solver.get("status"), str):
        raise UserError(f"{where}: solver.status: missing")
    for key in ("scenario_set", "heldout_set"):
        if not isinstance(record[key], list) or not all(isinstance(n, str) for n in record[key]):
            raise UserError(f"{where}: {key}: expected a list of scenario names")
    if not record["scenario_set"]:
        raise UserError(f"{where}: scenario_set: empty")
    for name in record["scenario_set"]:
        entry = record["scenarios"].get(name) if isinstance(record["scenarios"], dict) else None
        if not isinstance(entry, dict) or "before" not in entry or "after" not in entry:
            raise UserError(f"{where}: scenarios.{name}: expected before and after metrics")
    return record


def load_record(path):
    """The tuning record at ``path`` (`validate_record`); `UserError` on any problem."""
    return validate_record(read_json(path), str(path))


def split(result, gains_path):
    """(gains file dict, record dict) of the tuner's ``result`` for a gains file at ``gains_path``."""
    record = {k: v for k, v in result.items() if k not in FIRMWARE_KEYS}
    firmware = {k: result[k] for k in FIRMWARE_KEYS if k in result}
    firmware["tuning_record"] = record_path(gains_path).name
    record["gains_file"] = Path(gains_path).name
    if "estimator" in result:
        firmware["estimator"] = result["estimator"]["params"]
        record["estimator"] = {k: v for k, v in result["estimator"].items() if k != "params"}
    return firmware, record


def tuning_files(result, gains_path):
    """{path: text} of the gains file and its record, both validated (`UserError` before anything is written)."""
    gains_path = Path(gains_path)
    firmware, record = split(result, gains_path)
    texts = {record_path(gains_path): dumps(validate_record(record, str(record_path(gains_path)))),
             gains_path: dumps(firmware)}
    parse(GainsFile, json.loads(texts[gains_path]), f"{gains_path}:")  # as load_gains will read it back
    return texts


def write_tuning_files(files):
    """Write `tuning_files`' texts in order (record, then gains file), each atomically."""
    for path, text in files.items():
        try:
            write_atomic(path, text)
        except OSError as err:
            raise UserError(f"{path}: cannot write: {err.strerror or err}") from None


def start_gains(path):
    """Starting gains of ``--start-gains``: a gains file's, or a bare table of the seven gains."""
    data = read_json(path)
    if isinstance(data, dict) and "law" in data:
        return load_gains(path).gains
    return Gains.from_mapping(data, where=str(path))


def start_estimator(path, base):
    """Starting estimator parameters of ``--start-gains``: a gains file's ``estimator``, else ``base``."""
    if path:
        data = read_json(path)
        if isinstance(data, dict) and "law" in data:
            found = load_gains(path).estimator
            return base if found is None else found
    return base


def tuned_for_record(scenarios, paths):
    """The ``tuned_for`` entry: rate and vehicle of every tuning scenario, and their distinct values.

    Parameters
    ----------
    scenarios : list of verify.sim.scenario.Scenario
        The tuning set, in the order of ``paths``.
    paths : list of str
        Their files, as they should be recorded.

    Examples
    --------
    >>> from verify.sim.scenario import parse_scenario
    >>> s = parse_scenario({"name": "mine", "duration": 5.0, "trajectory": {"kind": "circle"},
    ...                     "initial_pose": {"x": 0.0, "y": 1.0, "theta_deg": 0.0},
    ...                     "controller": {"variant": "exact", "rate_hz": 50.0},
    ...                     "vehicle": {"wheel_radius": 0.1, "track_width": 0.4, "wheel_speed_limit": 1.0}})
    >>> r = tuned_for_record([s], ["mine.toml"])
    >>> r["rates_hz"], r["vehicles"]
    ([50.0], [{'track_width': 0.4, 'wheel_radius': 0.1, 'wheel_speed_limit': 1.0}])
    """
    entries, vehicles = [], []
    for s, path in zip(scenarios, paths):
        v = s.vehicle
        vehicle = {"track_width": v.track_width, "wheel_radius": v.wheel_radius,
                   "wheel_speed_limit": v.wheel_speed_limit}
        entries.append({"name": s.name, "file": str(path), "rate_hz": s.controller.rate_hz, "vehicle": vehicle})
        if vehicle not in vehicles:
            vehicles.append(vehicle)
    return {"rates_hz": sorted({e["rate_hz"] for e in entries}), "vehicles": vehicles, "scenarios": entries}
