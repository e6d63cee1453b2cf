"""The fixed slip model in C: ``asmc_slip_model_evaluate`` from `derivations.slope_model.evaluate`.

`slip_model_casadi` is CasADi's function of the model's outputs (sigma, i, chi, x_eff) with the
bounds and model constants of `derivations.slope_model` baked in (`CONSTANTS`); `sources` writes
its C (``asmc_slip_model_casadi.c/.h``, a code generator of its own, prefix ``asmc_slip_cg_``, so the
law's files do not change with it), the hand-written wrapper ``asmc_slip_model.c`` and the header
``asmc_slip_model.h`` (the coefficient indices ``ASMC_SLIP_<NAME>`` written from
`derivations.slope_model.COEFFICIENT_NAMES`); the gains header's ``ASMC_TUNED_SLIP_MODEL`` is
`codegen.gains_header.slip_model_macro`. `evaluate_reference` is the NumPy form the SIL check compares with.

Examples
--------
>>> import numpy as np
>>> row = np.r_[0.0, -0.2, 1.0, 0.1, PAPER_MODEL.as_tuple()]   # the paper's model: no slip at all
>>> [float(x) for x in evaluate_reference(row[None, :])[0]]
[0.0, 0.0, 1.0, 0.0]
"""
import tempfile
from pathlib import Path

import casadi as ca
import numpy as np

from derivations import slope_model as sm
from derivations.slip_model import CHI_MAX, CHI_MIN, CREEP_V0, SIGMA_MAX
from derivations.slope_model_coefficients import PAPER_MODEL, SLOPE_MODEL_NAMES  # noqa: F401 (PAPER_MODEL: doctest)
from derivations.to_casadi import lambdify_casadi

from .casadi_c import CASADI_BANNER, mark_unused_parameters, single_precision_ready

API = Path(__file__).resolve().parent / "api"
EVALUATE_INPUTS = (sm.g_x, sm.g_y, sm.v_p, sm.omega_p) + sm.COEFFICIENTS
"""Input order of the generated ``asmc_slip_eval`` (the wrapper fills it in this order)."""
OUTPUTS = ("sigma", "i", "chi", "x_eff")
CONSTANTS = {"sigma_max": SIGMA_MAX, "chi_min": CHI_MIN, "chi_max": CHI_MAX, "i_max": sm.I_BOUND,
             "creep_v0": CREEP_V0, "v_floor": sm.V_FLOOR}
"""The bounds and model constants the C is generated with (the order of the trailing
`derivations.slope_model.EVALUATE_ARGS`)."""
GRAVITY_TOLERANCE = 0.1
"""``ASMC_GRAVITY_TOLERANCE``: the slope estimator's default ``gravity_tolerance``."""
CASADI_FILES = ("asmc_slip_model_casadi.c", "asmc_slip_model_casadi.h")


def _substitutions():
    return dict(zip(sm.EVALUATE_ARGS[len(EVALUATE_INPUTS):], CONSTANTS.values()))


def slip_model_casadi(name="asmc_slip_eval"):
    """``casadi.Function`` in[4 + 13] = (g_x, g_y, v, omega, coefficients) -> out[4] = (sigma, i, chi, x_eff)."""
    exprs = [e.subs(_substitutions()) for e in sm.evaluate(bounds=sm.BOUND_SYMBOLS)]
    x = ca.SX.sym("in", len(EVALUATE_INPUTS))
    out = lambdify_casadi(EVALUATE_INPUTS, exprs)(*ca.vertsplit(x))
    return ca.Function(name, [x], [ca.vertcat(*out)], ["in"], ["out"])


def evaluate_reference(rows):
    """(N, 4) = (sigma, i, chi, x_eff) of `derivations.slope_model.evaluate_numeric` on `EVALUATE_INPUTS` rows."""
    rows = np.atleast_2d(np.asarray(rows, dtype=float))
    out = sm.evaluate_numeric()(*rows.T, *CONSTANTS.values())
    return np.stack([np.broadcast_to(np.asarray(o, dtype=float), (len(rows),)) for o in out], axis=1)


def coefficient_macros():
    """The ``ASMC_SLIP_MODEL_COEFFICIENTS`` and ``ASMC_SLIP_<NAME>`` index block of asmc_slip_model.h."""
    if SLOPE_MODEL_NAMES != sm.COEFFICIENT_NAMES:
        raise AssertionError("derivations.slope_model_coefficients and derivations.slope_model name different "
                             "coefficients")
    bounds = ", ".join(f"{k} {v:.17g}" for k, v in CONSTANTS.items())
    lines = [f"/* Coefficients of derivations.slope_model (order of COEFFICIENT_NAMES). Generated with {bounds}:",
             " * |sigma| <= sigma_max, chi_min <= chi <= chi_max, |i| <= i_max; creep_v0 and v_floor [m/s] as in",
             " * derivations/slope_model.py. */",
             f"#define ASMC_SLIP_MODEL_COEFFICIENTS {len(sm.COEFFICIENT_NAMES)}"]
    lines += [f"#define ASMC_SLIP_{name.upper()} {j}" for j, name in enumerate(sm.COEFFICIENT_NAMES)]
    return "\n".join(lines)


def sources(head):
    """{name: text} of the fixed slip model's C; ``head(name, what)`` is the banner of each file."""
    options = {"with_header": True, "casadi_real": "asmc_real", "casadi_int": "int", "with_export": False,
               "static_aux": True, "prefix": "asmc_slip_cg_", "verbose": False}
    with tempfile.TemporaryDirectory() as tmp:
        cg = ca.CodeGenerator(CASADI_FILES[0], options)
        cg.add(slip_model_casadi())
        cg.generate(tmp + "/")
        raw = {name: (Path(tmp) / name).read_text(encoding="utf-8") for name in CASADI_FILES}
    out = {}
    for name, text in raw.items():
        if not CASADI_BANNER.search(text):
            raise AssertionError(f"CasADi's banner in {name} changed form; update codegen/slip_model.py")
        body = CASADI_BANNER.sub("", text)
        if name.endswith(".h"):
            guard = "ASMC_SLIP_MODEL_CASADI_H"
            body = (f"#ifndef {guard}\n#define {guard}\n#include \"asmc_internal.h\"\n" + body
                    + f"#endif /* {guard} */\n")
        else:
            body = "#include \"asmc_slip_model_casadi.h\"\n" + mark_unused_parameters(single_precision_ready(body))
        what = ("CasADi-generated evaluation of the slip model with inputs (derivations.slope_model.evaluate, "
                "codegen/slip_model.py), routed through asmc_internal.h so -DASMC_SINGLE is single precision.")
        out[name] = (head(name, what) + "/* CasADi runtime content: not copyrighted; CasADi template code: MIT-0. */\n"
                     + body)
    header = (API / "asmc_slip_model.h").read_text(encoding="utf-8")
    header = header.replace("/* @COEFFICIENT_MACROS@ */", coefficient_macros())
    header = header.replace("#define ASMC_GRAVITY_TOLERANCE 0.1",
                            f"#define ASMC_GRAVITY_TOLERANCE {GRAVITY_TOLERANCE!r}")
    out["asmc_slip_model.h"] = head("asmc_slip_model.h", "fixed slip model API (hand-written template codegen/api/, "
                                    "coefficient indices from derivations.slope_model)") + header
    out["asmc_slip_model.c"] = (head("asmc_slip_model.c", "fixed slip model wrapper (hand-written template "
                                     "codegen/api/)") + (API / "asmc_slip_model.c").read_text(encoding="utf-8"))
    return out
