"""Generate the drop-in C code of the `exact` law from the same CasADi functions the tuner uses.

`generate(outdir)` writes exactly the files of ``codegen/generated/``:

``antislip_smc.h``
    the public API (copied from ``codegen/api/`` with a banner).
``antislip_smc.c``
    the hand-written wrapper: input checks, error codes, wheel-speed saturation.
``asmc_internal.h``
    precision macros (double, or float with ``-DASMC_SINGLE``).
``asmc_casadi.c``, ``asmc_casadi.h``
    CasADi's C for the law (``derivations.to_casadi.control_casadi("exact", "tanh")``), the
    inverse of Eq. 8 (``derivations.kinematics.body_to_wheel``) and the recovery blend
    (``derivations.to_casadi.recovery_casadi``), post-processed so a float build is single
    precision throughout.
``antislip_smc_gains.h``
    ``ASMC_TUNED_GAINS`` from ``tuning/gains.json`` (or the defaults, and it says so), or from
    any gains file given with ``--gains``, with the rate, vehicle and scenarios it was tuned
    for (``ASMC_TUNED_RATE_HZ``, ``ASMC_TUNED_VEHICLE``, ``ASMC_TUNED_SCENARIOS``):
    `codegen.gains_header`.
``asmc_slip_model.h``, ``asmc_slip_model.c``, ``asmc_slip_model_casadi.c/.h``
    the fixed slip model (``asmc_slip_model_evaluate``, `codegen.slip_model`).
``CMakeLists.txt``
    a static library target ``antislip_smc`` for ``add_subdirectory`` (from ``codegen/api/``).

Output is deterministic: CasADi's version banner is replaced by ours, which carries SHA-256
hashes of the law expressions (as `derivations.hashes` recorded them in
``derivations/generated/law_hashes.json``) and of the gains.
"""
import argparse
import sys
import tempfile
import textwrap
from pathlib import Path

import casadi as ca

from common.cli import parse_args, run
from common.errors import UserError
from common.files import check_writable, write_atomic
from derivations.command_limits import LIMITS
from derivations.control_law import VARIANTS, control_law
from derivations.law_hashes import FIRMWARE_LAW, firmware_hashes
from derivations.reaching_law import REACHING_LAWS
from derivations.symbols import R_c, b_w, i_L, i_R, omega_p, v_p
from derivations.to_casadi import (
    aid_rule_casadi,
    command_limit_casadi,
    control_casadi,
    estimator_casadi,
    lookahead_casadi,
    pose_filter_casadi,
    recovery_casadi,
    slope_estimator_casadi,
    wheel_inverse_casadi,
)

from . import slip_model, slip_model_scenario
from .casadi_c import CASADI_BANNER, mark_unused_parameters, single_precision_ready
from .estimator_layout import check_params_struct, layout_macros, slope_start_casadi
from .gains_header import GAINS_JSON, gains_hash, gains_header, load_gains_file, tuned_for_lines

API = Path(__file__).resolve().parent / "api"
DEFAULT_OUT = Path(__file__).resolve().parent / "generated"

VARIANT, REACHING = FIRMWARE_LAW
"""The shipped law."""

WHEEL_ARGS = (v_p, omega_p, i_L, i_R, R_c, b_w)
"""Input order of the generated wheel-speed function (the wrapper fills it in this order)."""



def wheel_casadi(name="asmc_wheels"):
    """``casadi.Function`` in[6] = (v, omega, i_L, i_R, R_c, b_w) -> wheels[2] = (omega_L, omega_R).

    `derivations.to_casadi.wheel_inverse_casadi` with its inputs in one flat array, the form the
    C wrapper fills.
    """
    x = ca.SX.sym("in", len(WHEEL_ARGS))
    wheels = wheel_inverse_casadi()(x[0:2], x[2:4], x[4:6])
    return ca.Function(name, [x], [wheels], ["in"], ["wheels"])


def law_hash():
    """SHA-256 of the shipped law and wheel-speed expressions (`ASMC_LAW_SHA256`), as recorded by the derivation.

    Read from ``derivations/generated/law_hashes.json`` (`derivations.law_hashes`), which
    `derivations.hashes` computes; ``tests/test_generated_current.py`` keeps it current.
    """
    return firmware_hashes()["law_and_wheels"]


def banner(what, gains, source, comment="c"):
    """The comment every generated file starts with (``comment="#"``: shell/CMake style)."""
    law = control_law(VARIANT, REACHING)
    lines = [
        f"{what}",
        "",
        "Generated from derivations/ by `python -m codegen` (codegen/generate.py): do not edit.",
        f"Law: {VARIANT} -- {VARIANTS[VARIANT]}.",
        f"Reaching law: {REACHING} -- {REACHING_LAWS[REACHING]}.",
        f"Surfaces: s1 = {law.surface[0]}, s2 = {law.surface[1]}; omega divides by {law.omega_denominator}.",
        f"Law expressions sha256: {law_hash()}",
        f"Recovery expressions sha256: {firmware_hashes()['recovery']}",
        f"Gains sha256: {gains_hash(gains)} from {source}",
    ]
    wrapped = [w for ln in lines for w in (textwrap.wrap(ln, 92, subsequent_indent="    ") or [""])]
    if comment == "#":
        return "".join(f"# {ln}".rstrip() + "\n" for ln in wrapped)
    return "/*\n" + "".join(f" * {ln}".rstrip() + "\n" for ln in wrapped) + " */\n"


def casadi_sources(gains, source):
    """{name: text} of asmc_casadi.c and asmc_casadi.h."""
    options = {"with_header": True, "casadi_real": "asmc_real", "casadi_int": "int", "with_export": False,
               "static_aux": True, "prefix": "asmc_cg_", "verbose": False}
    with tempfile.TemporaryDirectory() as tmp:
        cg = ca.CodeGenerator("asmc_casadi.c", options)
        cg.add(control_casadi(VARIANT, REACHING, name="asmc_law"))
        cg.add(wheel_casadi("asmc_wheels"))
        cg.add(recovery_casadi(VARIANT, REACHING, name="asmc_recover"))
        for limit in LIMITS:  # saturation, ramp, turn limit: asmc_limit_<name>
            cg.add(command_limit_casadi(limit))
        cg.generate(tmp + "/")
        raw = {name: (Path(tmp) / name).read_text(encoding="utf-8") for name in ("asmc_casadi.c", "asmc_casadi.h")}
    out = {}
    for name, text in raw.items():
        if not CASADI_BANNER.search(text):
            raise AssertionError(f"CasADi's banner in {name} changed form; update codegen/generate.py")
        what = ("CasADi-generated law, wheel-speed and command-limit functions (casadi.CodeGenerator, version "
                "pinned in pyproject.toml), routed through asmc_internal.h so -DASMC_SINGLE is single precision.")
        head = banner(f"{name}: {what}", gains, source)
        head += "/* CasADi runtime content: not copyrighted; CasADi template code: MIT-0. */\n"
        body = CASADI_BANNER.sub("", text)
        if name.endswith(".h"):
            guard = "ASMC_CASADI_H"
            body = (f"#ifndef {guard}\n#define {guard}\n#include \"asmc_internal.h\"\n" + body
                    + f"#endif /* {guard} */\n")
        else:
            body = "#include \"asmc_casadi.h\"\n" + mark_unused_parameters(single_precision_ready(body))
        out[name] = head + body
    return out


def estimator_sources(gains, source):
    """{name: text} of the online estimators: generated asmc_estimator_casadi.c/.h, wrapper asmc_estimator.c/.h.

    A code generator of its own (prefix asmc_est_cg_), so the law's files do not change with it:
    the no-IMU period (``asmc_estimator_step``), the IMU estimator's period
    (``asmc_slope_estimator_step``, `derivations.to_casadi.slope_estimator_casadi`) and its start
    (``asmc_slope_estimator_start``, `codegen.estimator_layout`); and the field loop's start-up aid
    rule (``asmc_aid_rule_step``, `derivations.to_casadi.aid_rule_casadi`), look-ahead schedule
    (``asmc_lookahead_step``, `derivations.to_casadi.lookahead_casadi`) and pose filter
    (``asmc_pose_filter_step``, `derivations.to_casadi.pose_filter_casadi`).
    """
    options = {"with_header": True, "casadi_real": "asmc_real", "casadi_int": "int", "with_export": False,
               "static_aux": True, "prefix": "asmc_est_cg_", "verbose": False}
    names = ("asmc_estimator_casadi.c", "asmc_estimator_casadi.h")
    with tempfile.TemporaryDirectory() as tmp:
        cg = ca.CodeGenerator(names[0], options)
        cg.add(estimator_casadi("asmc_estimator_step"))
        cg.add(slope_estimator_casadi("asmc_slope_estimator_step"))
        cg.add(slope_start_casadi("asmc_slope_estimator_start"))
        cg.add(aid_rule_casadi("asmc_aid_rule_step"))
        cg.add(lookahead_casadi("asmc_lookahead_step"))
        cg.add(pose_filter_casadi("asmc_pose_filter_step"))
        cg.generate(tmp + "/")
        raw = {name: (Path(tmp) / name).read_text(encoding="utf-8") for name in names}
    stamp = (f"Estimator expressions sha256: {firmware_hashes()['estimator']} (derivations/slip_estimator.py); "
             "the IMU estimator: derivations/slope_estimator.py")
    out = {}
    for name, text in raw.items():
        if not CASADI_BANNER.search(text):
            raise AssertionError(f"CasADi's banner in {name} changed form; update codegen/generate.py")
        what = ("CasADi-generated periods of the online slip estimators (derivations.to_casadi.estimator_casadi, "
                "slope_estimator_casadi), routed through asmc_internal.h so -DASMC_SINGLE is single precision. "
                + stamp)
        head = banner(f"{name}: {what}", gains, source)
        head += "/* CasADi runtime content: not copyrighted; CasADi template code: MIT-0. */\n"
        body = CASADI_BANNER.sub("", text)
        if name.endswith(".h"):
            guard = "ASMC_ESTIMATOR_CASADI_H"
            body = (f"#ifndef {guard}\n#define {guard}\n#include \"asmc_internal.h\"\n" + body
                    + f"#endif /* {guard} */\n")
        else:
            body = "#include \"asmc_estimator_casadi.h\"\n" + mark_unused_parameters(single_precision_ready(body))
        out[name] = head + body
    for name, what in (("asmc_estimator.h", "online slip estimator API (hand-written template codegen/api/)"),
                       ("asmc_estimator.c", "online slip estimator wrapper (hand-written template codegen/api/)")):
        out[name] = banner(f"{name}: {what}. {stamp}", gains, source) + (API / name).read_text(encoding="utf-8")
    check_params_struct(out["asmc_estimator.h"])
    marker = "/* @SLOPE_LAYOUT@ */\n"
    if marker not in out["asmc_estimator.h"]:
        raise AssertionError("the layout marker of codegen/api/asmc_estimator.h is gone")
    out["asmc_estimator.h"] = out["asmc_estimator.h"].replace(marker, layout_macros())
    return out


def sources(gains_path=GAINS_JSON, slip_scenario=None):
    """{file name: text} of every file in codegen/generated/.

    ``slip_scenario``: a scenario file whose slip becomes ``ASMC_TUNED_SLIP_MODEL`` (`codegen.slip_model_scenario`).
    """
    gains_file, source = load_gains_file(gains_path)
    gains_file, slip_source, _ = slip_model_scenario.with_scenario_model(gains_file, slip_scenario)
    gains = gains_file.gains
    files = casadi_sources(gains, source)
    for name in ("antislip_smc.h", "antislip_smc.c", "asmc_internal.h"):
        what = {"antislip_smc.h": "public API (hand-written template codegen/api/antislip_smc.h)",
                "antislip_smc.c": "C API wrapper (hand-written template codegen/api/antislip_smc.c)",
                "asmc_internal.h": "precision macros (hand-written template codegen/api/asmc_internal.h)"}[name]
        files[name] = banner(f"{name}: {what}.", gains, source) + (API / name).read_text(encoding="utf-8")
    files["antislip_smc.h"] = files["antislip_smc.h"].replace(
        "#ifdef __cplusplus\nextern \"C\" {",
        f"#define ASMC_LAW_SHA256 \"{law_hash()}\"\n\n#ifdef __cplusplus\nextern \"C\" {{", 1)
    files["antislip_smc_gains.h"] = (banner("antislip_smc_gains.h: the tuned gains as an asmc_gains initializer.",
                                            gains, source) + gains_header(
        gains_file, source, slip_source, slip_model_scenario.estimator_prior(slip_scenario),
        slip_model_scenario.pose_filter(slip_scenario)))
    files["CMakeLists.txt"] = (banner("CMakeLists.txt: the generated tracker as a static library (hand-written "
                                      "template codegen/api/CMakeLists.txt).", gains, source, comment="#")
                               + (API / "CMakeLists.txt").read_text(encoding="utf-8"))
    files.update(estimator_sources(gains, source))
    files.update(slip_model.sources(lambda name, what: banner(f"{name}: {what}", gains, source)))
    return dict(sorted(files.items()))


def generate(outdir=DEFAULT_OUT, gains_path=GAINS_JSON, slip_scenario=None):
    """Write every file of codegen/generated/ into ``outdir``; returns the paths written.

    Every file is computed (and the gains validated) before the first one is written.
    """
    outdir = Path(outdir)
    files = sources(gains_path, slip_scenario)
    for name, text in files.items():
        write_atomic(outdir / name, text)
    return [outdir / name for name in files]


def _arguments(argv):
    p = argparse.ArgumentParser(
        prog="python -m codegen",
        description="Generate the drop-in C code of the shipped law (exact/tanh) with the gains of a gains file.",
        epilog="Without options: tuning/gains.json -> codegen/generated/ (the committed copy). With --gains FILE "
               "and no --out, the C goes to FILE's folder, into <stem>_c/ (my_gains.json -> my_gains_c/).")
    p.add_argument("outdir_positional", nargs="?", metavar="OUTDIR", help=argparse.SUPPRESS)
    p.add_argument("--gains", metavar="JSON", type=Path,
                   help="firmware gains file (default tuning/gains.json): one tuning/optimize.py wrote, or your own "
                        'with "law": "exact", "reaching": "tanh" and the seven "gains"')
    p.add_argument("--out", metavar="DIR", type=Path, help="folder to write the C files into")
    p.add_argument("--slip-model", metavar="TOML", type=Path,
                   help="scenario whose slip (e.g. one tuning/identify.py wrote) becomes ASMC_TUNED_SLIP_MODEL, in "
                        "place of the gains file's slip_model; its [slip.model] also becomes the prior of "
                        "ASMC_TUNED_SLOPE_ESTIMATOR_PARAMS")
    args = parse_args(p, argv)
    if args.outdir_positional is not None:
        if args.out is not None:
            raise UserError("give the output folder once: --out DIR")
        args.out = Path(args.outdir_positional)
    return args


def main(argv=None):
    """``python -m codegen [--gains FILE.json] [--out DIR]``: generate the C code."""
    args = _arguments(argv)
    gains_path = args.gains if args.gains is not None else GAINS_JSON
    custom = args.gains is not None and gains_path.resolve() != GAINS_JSON.resolve()
    if args.gains is not None and not gains_path.is_file():
        raise UserError(f"{gains_path}: no such gains file")
    if args.out is not None:
        outdir = args.out
    elif custom:
        outdir = gains_path.parent / f"{gains_path.stem}_c"
    else:
        outdir = DEFAULT_OUT
    if outdir.exists() and not outdir.is_dir():
        raise UserError(f"{outdir}: exists and is not a folder")
    check_writable(outdir / "antislip_smc.h")
    gains_file, source = load_gains_file(gains_path)  # a bad file fails before the generation
    for note in slip_model_scenario.with_scenario_model(gains_file, args.slip_model)[2]:  # and a bad scenario
        print(f"{args.slip_model}: {note}", file=sys.stderr)
    print(f"generating C from derivations ({VARIANT} law, {REACHING} reaching), gains from {gains_path} ...",
          file=sys.stderr, flush=True)
    try:
        paths = generate(outdir, gains_path, args.slip_model)
    except OSError as err:
        raise UserError(f"{outdir}: cannot write: {err.strerror or err}") from None
    comment, _ = tuned_for_lines(gains_file.tuned_for, source)
    print(" ".join(comment))
    print(f"wrote {len(paths)} files to {outdir}: antislip_smc.h, antislip_smc_gains.h, asmc_internal.h, "
          "asmc_casadi.h, asmc_estimator.h, asmc_estimator_casadi.h, asmc_slip_model.h, asmc_slip_model_casadi.h, "
          "the .c files and CMakeLists.txt "
          "(add_subdirectory); the call order each period: docs/firmware.md.")


if __name__ == "__main__":
    sys.exit(run(main))
