"""tuning/gains.json: deterministic formatting and the validator shared by the tests and codegen.

Schema (the ``gains`` object is what `codegen` turns into ASMC_TUNED_GAINS)::

    {"law": "<variant>", "reaching": "<reaching law>", "law_sha256": "<derivations.numeric.law_sha256>",
     "gains": {"xi1": .., "xi2": .., "k1": .., "k2": .., "alpha": .., "beta": .., "c": ..},
     "wheel_speed_limit_handling": "...", "singular_set_handling": "...",
     "solver": {...}, "scenario_set": [...], "heldout_set": [...], "weights": {...},
     "settings": {...}, "scenarios": {...}, "heldout": {...}, "targets": {...},
     "tuned_for": {"rates_hz": [..], "vehicles": [{"track_width": .., "wheel_radius": ..,
                   "wheel_speed_limit": ..}], "scenarios": [{"name": .., "file": .., "rate_hz": ..,
                   "vehicle": {..}}]}}

``tuned_for`` (what codegen writes into the gains header: rate, vehicle, scenarios) is
optional, so gains files from before it existed still validate. So is ``estimator``: the online
estimator's parameters codegen writes as ASMC_TUNED_ESTIMATOR_PARAMS::

    "estimator": {"params": {<every field of derivations.estimator_numeric.EstimatorParams>},
                  "tuned": ["lambda_sigma", "lambda_p"] (or [] when not tuned), "start": {..},
                  "bounds": {name: [min, max]}, "source": "..."}
"""
import json
import math

from common.errors import UserError
from common.files import read_json
from derivations.control_law import VARIANTS
from derivations.gains import Gains
from derivations.numeric import law_sha256
from derivations.reaching_law import REACHING_LAWS
from derivations.symbols import GAIN_NAMES

REQUIRED = ("law", "reaching", "law_sha256", "gains", "solver", "scenario_set", "heldout_set", "weights", "settings",
            "scenarios", "heldout", "wheel_speed_limit_handling", "singular_set_handling")
SIGNIFICANT = 8
"""Significant digits written for every float (enough to reproduce the runs, stable across runs)."""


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
    raise TypeError(f"cannot write {type(value).__name__} to gains.json")


def dumps(data):
    """The canonical text: sorted keys, 2-space indent, floats rounded to `SIGNIFICANT` digits."""
    return json.dumps(_rounded(data), indent=2, sort_keys=True, allow_nan=False) + "\n"


def validate_gains(data, where="gains.json"):
    """Check a parsed gains file; return its `derivations.gains.Gains` or raise `UserError`.

    Checks the required keys, that ``law`` and ``reaching`` name a known law, that ``gains``
    has exactly the seven names of `GAIN_NAMES` with finite numbers meeting the paper's
    constraints, and that the solver status is recorded.
    """
    if not isinstance(data, dict):
        raise UserError(f"{where}: expected a JSON object")
    missing = [k for k in REQUIRED if k not in data]
    if missing:
        raise UserError(f"{where}: missing keys {missing}")
    if data["law"] not in VARIANTS:
        raise UserError(f"{where}: law: unknown variant {data['law']!r}")
    if data["reaching"] not in REACHING_LAWS:
        raise UserError(f"{where}: reaching: unknown reaching law {data['reaching']!r}")
    expected = law_sha256(data["law"], data["reaching"])
    if data["law_sha256"] != expected:
        raise UserError(f"{where}: law_sha256: the gains were tuned for other expressions of {data['law']}/"
                        f"{data['reaching']} than derivations/ now gives ({str(data['law_sha256'])[:12]}... "
                        f"against {expected[:12]}...): re-tune")
    if not isinstance(data["gains"], dict) or sorted(data["gains"]) != sorted(GAIN_NAMES):
        raise UserError(f"{where}: gains: expected exactly the keys {list(GAIN_NAMES)}")
    gains = Gains.from_mapping(data["gains"], where=f"{where}: gains").check(f"{where}: gains")
    solver = data["solver"]
    if not isinstance(solver, dict) or not isinstance(solver.get("status"), str):
        raise UserError(f"{where}: solver.status: missing")
    for key in ("scenario_set", "heldout_set"):
        if not isinstance(data[key], list) or not all(isinstance(n, str) for n in data[key]):
            raise UserError(f"{where}: {key}: expected a list of scenario names")
    if not data["scenario_set"]:
        raise UserError(f"{where}: scenario_set: empty")
    for name in data["scenario_set"]:
        entry = data["scenarios"].get(name) if isinstance(data["scenarios"], dict) else None
        if not isinstance(entry, dict) or "before" not in entry or "after" not in entry:
            raise UserError(f"{where}: scenarios.{name}: expected before and after metrics")
    if "tuned_for" in data:
        check_tuned_for(data["tuned_for"], where)
    if "estimator" in data:
        check_estimator(data["estimator"], where)
    return gains


def check_estimator(record, where="gains.json"):
    """The online estimator's parameters of a gains file's ``estimator`` record, or `UserError`.

    Examples
    --------
    >>> check_estimator({"params": {"lambda_sigma": 0.97}, "tuned": ["lambda_sigma"]}).lambda_sigma
    0.97
    >>> check_estimator({"params": {"lambda_sigma": 1.5}, "tuned": []})
    Traceback (most recent call last):
    ...
    common.errors.UserError: gains.json: estimator.params.lambda_sigma: must be <= 1, got 1.5
    """
    from derivations.estimator_numeric import EstimatorParams

    if not isinstance(record, dict) or not isinstance(record.get("params"), dict):
        raise UserError(f"{where}: estimator: expected an object with params")
    tuned = record.get("tuned", [])
    if not isinstance(tuned, list) or not all(isinstance(n, str) and n in record["params"] for n in tuned):
        raise UserError(f"{where}: estimator.tuned: expected a list of names among estimator.params")
    return EstimatorParams.from_mapping(record["params"], f"{where}: estimator.params")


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


def _positive(value):
    if value == "inf":  # how `dumps` writes an unlimited wheel speed
        return True
    return isinstance(value, (int, float)) and not isinstance(value, bool) and value > 0


def check_tuned_for(record, where="gains.json"):
    """``record`` with ``"inf"`` read back as ``math.inf``, or `UserError` when it is malformed.

    Examples
    --------
    >>> check_tuned_for({"rates_hz": [50.0], "vehicles": [], "scenarios": []})
    Traceback (most recent call last):
    ...
    common.errors.UserError: gains.json: tuned_for: vehicles: expected a non-empty list of {track_width, wheel_radius, wheel_speed_limit} with values > 0
    """
    def bad(what):
        return UserError(f"{where}: tuned_for: {what}")

    if not isinstance(record, dict):
        raise bad("expected an object")
    rates, vehicles, entries = record.get("rates_hz"), record.get("vehicles"), record.get("scenarios")
    if not isinstance(rates, list) or not rates or not all(_positive(r) for r in rates):
        raise bad("rates_hz: expected a non-empty list of rates > 0")
    keys = ("track_width", "wheel_radius", "wheel_speed_limit")
    if not isinstance(vehicles, list) or not vehicles or not all(
            isinstance(v, dict) and sorted(v) == sorted(keys) and all(_positive(v[k]) for k in keys) for v in vehicles):
        raise bad(f"vehicles: expected a non-empty list of {{{', '.join(keys)}}} with values > 0")
    if not isinstance(entries, list) or not entries or not all(
            isinstance(e, dict) and isinstance(e.get("name"), str) for e in entries):
        raise bad("scenarios: expected a non-empty list of {name, file, rate_hz, vehicle}")

    def decode(value):
        if isinstance(value, dict):
            return {k: decode(v) for k, v in value.items()}
        if isinstance(value, list):
            return [decode(v) for v in value]
        return math.inf if value == "inf" else value

    return decode(record)


def require_law(data, variant, reaching, where="gains.json"):
    """`UserError` unless a validated gains file was tuned for ``variant``/``reaching``.

    Examples
    --------
    >>> require_law({"law": "paper_fixed", "reaching": "sgn"}, "exact", "tanh")
    Traceback (most recent call last):
    ...
    common.errors.UserError: gains.json: tuned for the paper_fixed/sgn law, but this code implements exact/tanh: re-tune with `python tuning/optimize.py --variant exact --reaching tanh`
    """
    if (data["law"], data["reaching"]) != (variant, reaching):
        raise UserError(f"{where}: tuned for the {data['law']}/{data['reaching']} law, but this code implements "
                        f"{variant}/{reaching}: re-tune with `python tuning/optimize.py --variant {variant} "
                        f"--reaching {reaching}`")


def load_gains(path):
    """Read and validate a gains file; `UserError` on any problem."""
    data = read_json(path)
    return data, validate_gains(data, where=str(path))
