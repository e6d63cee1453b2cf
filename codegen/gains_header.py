"""``antislip_smc_gains.h``: the gains of a firmware gains file, what they were tuned for, the defaults.

`load_gains_file` reads the gains file the C is generated from (`derivations.gains.load_gains`,
the one reader) and refuses gains tuned for another law than the C implements; `gains_header`
turns it into ``ASMC_TUNED_GAINS``, ``ASMC_TUNED_RATES_HZ``, ``ASMC_TUNED_RATE_HZ`` (the one tuned rate,
or the fastest of several, which ``-DASMC_TUNED_RATE_HZ=...`` may replace), ``ASMC_TUNED_VEHICLE``,
``ASMC_TUNED_SCENARIOS``, ``ASMC_DEFAULT_RECOVERY``, ``ASMC_TUNED_ESTIMATOR_PARAMS``, the IMU
estimator's ``ASMC_TUNED_SLOPE_ESTIMATOR_PARAMS`` / ``ASMC_NAIVE_SLOPE_ESTIMATOR_PARAMS``, ``ASMC_DEFAULT_AID_RULE``
and ``ASMC_TUNED_SLIP_MODEL`` (the gains file's ``slip_model``, or the paper's model: `slip_model_macro`).

Examples
--------
>>> gains_file, source = load_gains_file()
>>> source, (gains_file.law, gains_file.reaching)
('tuning/gains.json', ('exact', 'tanh'))
"""
import hashlib
import json
import math
import textwrap
from pathlib import Path

from common.errors import UserError
from derivations.gains import DEFAULT_GAINS, GAIN_NAMES, GainsFile, load_gains
from derivations.kanayama import DEFAULT_KANAYAMA_GAINS
from derivations.law_hashes import FIRMWARE_LAW
from derivations.recovery import DEFAULT_BANDS
from derivations.slope_model_coefficients import PAPER_MODEL, SLOPE_MODEL_NAMES
from tuning.gains_file import SHIPPED_GAINS

GAINS_JSON = SHIPPED_GAINS
"""The gains file ``python -m codegen`` reads without ``--gains`` (``tuning/gains.json``)."""
DEFAULT_ESTIMATOR_SOURCE = "derivations.estimator_numeric.DEFAULT_ESTIMATOR"
DEFAULT_SLIP_MODEL_SOURCE = "derivations.slope_model_coefficients.PAPER_MODEL: sigma_0 alone, chi = 1, i = 0, Eqs. 8-11"


def load_gains_file(path=GAINS_JSON):
    """(`derivations.gains.GainsFile`, provenance text) of the gains file the C is generated from.

    Refused (`UserError`) unless its law is the one the C implements (`FIRMWARE_LAW`). An
    absent file gives `DEFAULT_GAINS`, and the text says so (a fresh checkout before any
    tuning); ``python -m codegen --gains FILE`` refuses a missing FILE instead.
    """
    path = Path(path)
    if not path.exists():
        return GainsFile(law=FIRMWARE_LAW[0], reaching=FIRMWARE_LAW[1], gains=DEFAULT_GAINS), (
            "derivations.gains.DEFAULT_GAINS: tuning/gains.json does not exist yet (run `make tune`, then "
            "`make codegen`)")
    gains_file = load_gains(path)
    if (gains_file.law, gains_file.reaching) != FIRMWARE_LAW:
        variant, reaching = FIRMWARE_LAW
        raise UserError(f"{path}: tuned for the {gains_file.law}/{gains_file.reaching} law, but this code implements "
                        f"{variant}/{reaching}: re-tune with `python tuning/optimize.py --variant {variant} "
                        f"--reaching {reaching}`")
    return gains_file, "tuning/gains.json" if path.resolve() == GAINS_JSON.resolve() else path.name


def load_tuned_gains(path=GAINS_JSON):
    """(Gains, provenance text) of `load_gains_file`: the gains ``ASMC_TUNED_GAINS`` holds."""
    gains_file, source = load_gains_file(path)
    return gains_file.gains, source


def gains_hash(gains):
    """SHA-256 of the gains as canonical JSON (shortest round-trip floats, GAIN_NAMES order)."""
    return hashlib.sha256(json.dumps([[n, getattr(gains, n)] for n in GAIN_NAMES]).encode()).hexdigest()


def recovery_defaults():
    """ASMC_DEFAULT_RECOVERY's values in asmc_recovery order (blend; headings in rad)."""
    bands, k = DEFAULT_BANDS, DEFAULT_KANAYAMA_GAINS
    return ("ASMC_RECOVERY_BLEND", k["kx"], k["ky"], k["ktheta"],
            bands["band_low"], bands["band_high"], bands["radius_low"], bands["radius_high"],
            math.radians(bands["heading_low_deg"]), math.radians(bands["heading_high_deg"]))


def estimator_source(gains_file, source):
    """Where ``ASMC_TUNED_ESTIMATOR_PARAMS`` come from: the gains file's ``estimator``, or the defaults."""
    if gains_file.estimator is None:
        return DEFAULT_ESTIMATOR_SOURCE
    record = f"; how they were chosen: {gains_file.tuning_record}" if gains_file.tuning_record else ""
    return f"{source} \"estimator\"{record}"


def estimator_params_macro(params, source=DEFAULT_ESTIMATOR_SOURCE):
    """``#define ASMC_TUNED_ESTIMATOR_PARAMS {...}`` of ``params`` (an `EstimatorParams`)."""
    d = params.as_dict()
    values = ", ".join(f"ASMC_LITERAL({float(v)!r})" for v in d.values())
    return (f"/* Online estimator parameters ({source}), asmc_estimator.h\n"
            f" * order: {', '.join(d)}.\n"
            " * static const asmc_estimator_params p = ASMC_TUNED_ESTIMATOR_PARAMS; */\n"
            f"#define ASMC_TUNED_ESTIMATOR_PARAMS {{{values}}}\n")


def slope_estimator_params_macros(tuned=None, tuned_source=None):
    """``ASMC_TUNED_SLOPE_ESTIMATOR_PARAMS`` and ``ASMC_NAIVE_SLOPE_ESTIMATOR_PARAMS`` as
    ``asmc_slope_estimator_params`` initializers.

    TUNED is ``tuned`` (a `derivations.slope_estimator_numeric.SlopeEstimatorParams`, ``tuned_source`` saying
    where from: `codegen.slip_model_scenario.estimator_prior`) or by default ``DEFAULT_PARAMS``,
    the project physics robot's calibrated prior; NAIVE is ``NAIVE_PARAMS`` (no log of the robot).
    """
    from derivations.slope_estimator import SCALAR_PARAMS
    from derivations.slope_estimator_numeric import DEFAULT_PARAMS, NAIVE_PARAMS

    def block(xs, brace):
        text = ", ".join(f"ASMC_LITERAL({float(x)!r})" for x in xs)
        text = "{" + text + "}" if brace else text
        return textwrap.fill(text, 100, initial_indent="    ", subsequent_indent="     " if brace else "    ")

    names = "prior means, prior std (sigma_0, a_s, a_g, a_c, a_x, a_w, a_cc, k_0, k_y, k_w, k_yw, i_0, i_x), then " \
        + ", ".join(SCALAR_PARAMS) + "."
    out = [textwrap.fill("/* IMU estimator parameters (asmc_estimator.h): " + names, 96, subsequent_indent=" * ")
           + "\n * static const asmc_slope_estimator_params q = ASMC_TUNED_SLOPE_ESTIMATOR_PARAMS; */\n"]
    tuned = ((DEFAULT_PARAMS, "derivations.slope_estimator_numeric.DEFAULT_PARAMS: the project physics robot's "
              "calibrated prior") if tuned is None else
             (tuned, tuned_source))
    for name, (params, what) in (("TUNED", tuned),
                                 ("NAIVE", (NAIVE_PARAMS, "derivations.slope_estimator_numeric.NAIVE_PARAMS: no slip, "
                                            "a track of 1.5 b, for a robot without a log"))):
        groups = (block(params.prior, True), block(params.prior_std, True),
                  block(params.as_tuple()[2 * len(params.prior):], False))
        body = ",\n".join(groups).replace("\n", " \\\n")
        out.append(f"/* {what} */\n#define ASMC_{name}_SLOPE_ESTIMATOR_PARAMS {{ \\\n{body}}}\n")
    return "".join(out)


def aid_rule_macro():
    """``ASMC_DEFAULT_AID_RULE``: `derivations.field_loop.DEFAULT_AIDS` as an ``asmc_aid_params`` initializer."""
    from derivations.field_loop import AID_PARAM_NAMES, DEFAULT_AIDS

    items = [f".{k} = ASMC_LITERAL({float(v)!r})" for k, v in zip(AID_PARAM_NAMES, DEFAULT_AIDS.as_tuple())]
    lines = ["    " + ", ".join(items[j:j + 3]) for j in range(0, len(items), 3)]
    return ("/* Start-up aid rule defaults (derivations.field_loop.DEFAULT_AIDS), asmc_estimator.h.\n"
            " * static const asmc_aid_params a = ASMC_DEFAULT_AID_RULE; */\n"
            "#define ASMC_DEFAULT_AID_RULE { \\\n" + ", \\\n".join(lines) + "}\n")


def pose_filter_macros(tuned=None):
    """``ASMC_TUNED_POSE_FILTER`` and ``ASMC_DEFAULT_POSE_FILTER`` as ``asmc_pose_filter_params`` initializers.

    TUNED is ``tuned`` ((`derivations.pose_filter.PoseFilterParams`, the scenario file it is from):
    `codegen.slip_model_scenario.pose_filter`), or by default the DEFAULT, `derivations.pose_filter.NO_FILTER`
    (gains 1: the law gets the measured pose).
    """
    from derivations.pose_filter import NO_FILTER, POSE_FILTER_PARAM_NAMES

    def init(params):
        return "{ " + ", ".join(f".{k} = ASMC_LITERAL({float(v)!r})"
                                for k, v in zip(POSE_FILTER_PARAM_NAMES, params.as_tuple())) + " }"

    params, where = tuned or (NO_FILTER, "derivations.pose_filter.NO_FILTER: the measured pose")
    if tuned:
        where = f"{where}: its [estimate.pose_filter]"
    return ("/* Pose filter gains (asmc_estimator.h), TUNED: " + where + ";\n * DEFAULT: gains 1, no filtering.\n"
            " * static const asmc_pose_filter_params f = ASMC_TUNED_POSE_FILTER; */\n"
            f"#define ASMC_TUNED_POSE_FILTER {init(params)}\n#define ASMC_DEFAULT_POSE_FILTER {init(NO_FILTER)}\n")


def slip_model_macro(model=None, source=DEFAULT_SLIP_MODEL_SOURCE):
    """``#define ASMC_TUNED_SLIP_MODEL {{...}}``: an ``asmc_slip_model`` initialiser of ``model``.

    ``model``: a `derivations.slope_model_coefficients.SlopeModelCoefficients` (None: `PAPER_MODEL`).

    Examples
    --------
    >>> print(slip_model_macro().splitlines()[5])
        ASMC_LITERAL(0.0) /* sigma_0 */, \\
    """
    model = PAPER_MODEL if model is None else model
    values = ", \\\n    ".join(f"ASMC_LITERAL({v!r}) /* {n} */" for n, v in zip(SLOPE_MODEL_NAMES, model.as_tuple()))
    return (f"/* The fixed slip model (asmc_slip_model.h) from\n * {source};\n"
            " * coefficients in derivations.slope_model.COEFFICIENT_NAMES order (ASMC_SLIP_<NAME> indices).\n"
            " * static const asmc_slip_model m = ASMC_TUNED_SLIP_MODEL; */\n"
            f"#define ASMC_TUNED_SLIP_MODEL {{{{ \\\n    {values}}}}}\n")


def slip_model_source(gains_file, source):
    """Where ``ASMC_TUNED_SLIP_MODEL`` comes from: the gains file's ``slip_model``, or the paper's model."""
    return DEFAULT_SLIP_MODEL_SOURCE if gains_file.slip_model is None else f"{source} \"slip_model\""


def _c_number(value):
    """A C initialiser for a float from a gains file (``INFINITY`` for an unlimited wheel speed)."""
    return "INFINITY" if value == math.inf else f"ASMC_LITERAL({float(value)!r})"


def tuned_for_lines(tuned_for, source):
    """(comment lines, macro lines) of antislip_smc_gains.h describing what the gains were tuned for.

    ``tuned_for``: a `derivations.gains.TunedFor`, or None when the file records none.
    """
    if tuned_for is None:
        return ([f"Tuned for: not recorded in {source} (no tuned_for: a hand-written gains file, or one from "
                 "before tuned_for was written);",
                 "re-run tuning/optimize.py to record the rate, vehicle and scenarios."], [])
    rates, vehicles = tuned_for.rates_hz, tuned_for.vehicles
    names = [s.name for s in tuned_for.scenarios]
    comment = [f"Tuned for {', '.join(f'{r:g}' for r in rates)} Hz; vehicle"
               + ("s " if len(vehicles) > 1 else " ")
               + "; ".join(f"wheel radius {v.wheel_radius:g} m, track width {v.track_width:g} m, "
                           f"wheel surface-speed limit {v.wheel_speed_limit:g} m/s" for v in vehicles) + ";",
               f"{len(names)} scenario(s): {', '.join(names)}.",
               "Gains tuned for one rate and vehicle are not valid for another: re-tune when either changes."]
    macros = ["#define ASMC_TUNED_RATES_HZ {" + ", ".join(_c_number(r) for r in rates)
              + "}  /* every controller rate of the tuning set */"]
    if len(rates) == 1:
        macros.append(f"#define ASMC_TUNED_RATE_HZ {_c_number(rates[0])}  /* call asmc_control at this rate */")
    else:  # the fastest tuned rate, unless the firmware names another of ASMC_TUNED_RATES_HZ
        others = ", ".join(f"{r:g}" for r in rates if r != max(rates))
        macros += [f"/* The control rate: the fastest of the tuning set; -DASMC_TUNED_RATE_HZ={others} for the "
                   f"other{'s' if len(rates) > 2 else ''}. */",
                   "#ifndef ASMC_TUNED_RATE_HZ",
                   f"#define ASMC_TUNED_RATE_HZ {_c_number(max(rates))}  /* call asmc_control at this rate */",
                   "#endif"]
    if len(vehicles) == 1:
        v = vehicles[0]
        macros.append("#define ASMC_TUNED_VEHICLE {" + ", ".join(
            f".{k} = {_c_number(getattr(v, k))}" for k in ("wheel_radius", "track_width", "wheel_speed_limit")) + "}")
    macros.append(f"#define ASMC_TUNED_SCENARIOS {json.dumps(', '.join(names))}")
    return comment, macros


def gains_header(gains_file, source, slip_source=None, estimator_prior=None, pose_filter=None):
    """The body of antislip_smc_gains.h (after its banner) for a `load_gains_file` pair.

    ``slip_source``: where the gains file's ``slip_model`` came from, when not from the file itself.
    ``estimator_prior``: (parameters, where from) for ``ASMC_TUNED_SLOPE_ESTIMATOR_PARAMS``
    (`slope_estimator_params_macros`), or None for the calibrated prior; ``pose_filter``: (gains, where from)
    for ``ASMC_TUNED_POSE_FILTER`` (`pose_filter_macros`), or None for gains 1.
    """
    gains = gains_file.gains
    values = ", \\\n    ".join(f".{n} = ASMC_LITERAL({getattr(gains, n)!r})" for n in GAIN_NAMES)
    comment, macros = tuned_for_lines(gains_file.tuned_for, source)
    text = textwrap.fill(" ".join(comment), 88)
    math_h = "#include <math.h>\n" if any("INFINITY" in m for m in macros) else ""
    mode, *numbers = recovery_defaults()
    names = ("kx", "ky", "ktheta", "band_low", "band_high", "radius_low", "radius_high", "heading_low", "heading_high")
    rec = ", \\\n    ".join([f".mode = {mode}"]
                             + [f".{n} = ASMC_LITERAL({float(x)!r})" for n, x in zip(names, numbers)])
    return ("#ifndef ANTISLIP_SMC_GAINS_H\n#define ANTISLIP_SMC_GAINS_H\n" + math_h
            + "#include \"antislip_smc.h\"\n\n"
            + "/* " + text.replace("\n", "\n * ") + " */\n"
            + "".join(m + "\n" for m in macros)
            + f"#define ASMC_TUNED_GAINS_SHA256 \"{gains_hash(gains)}\"\n"
            + "/* static const asmc_gains g = ASMC_TUNED_GAINS; */\n"
            + f"#define ASMC_TUNED_GAINS {{ \\\n    {values}}}\n\n"
            + "/* Recovery defaults (derivations.recovery.DEFAULT_BANDS,\n"
            + " * derivations.kanayama.DEFAULT_KANAYAMA_GAINS); headings in rad.\n"
            + " * static const asmc_recovery r = ASMC_DEFAULT_RECOVERY; */\n"
            + f"#define ASMC_DEFAULT_RECOVERY {{ \\\n    {rec}}}\n\n"
            + estimator_params_macro(gains_file.estimator_params(), estimator_source(gains_file, source))
            + "\n" + slope_estimator_params_macros(*(estimator_prior or ())) + "\n" + aid_rule_macro() + "\n"
            + pose_filter_macros(pose_filter) + "\n"
            + slip_model_macro(gains_file.slip_model, slip_source or slip_model_source(gains_file, source))
            + "\n#endif /* ANTISLIP_SMC_GAINS_H */\n")
