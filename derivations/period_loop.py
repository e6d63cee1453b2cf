"""One control period as data: the ordered stages every form of the closed loop runs.

Four programs run the same period: the kinematic simulator (NumPy, `verify.sim.simulate`), the tuner's
CasADi loop (`tuning.closed_loop`), the physics plant's loop around the generated C
(`verify.physics.closed_loop`) and the firmware loops of the docs (and the C examples). `STAGES` says
once what that period is: each `Stage` in the order it runs, with what it computes, its inputs and
outputs (by the derivation's names), the derivation it comes from and the generated C function(s)
that implement it. Optional stages run only in some configurations (`Loop`): the slip estimate when
the controller estimates it, the pose filter, the look-ahead gain and the aid rule in the IMU field
loop only, the turn limit and the ramp only while they are engaged (a finite limit, or the aid rule
engaged).
`stages` lists what one configuration runs, `calls` the C calls in order; the tests of
``tests/test_period_loop.py`` check every form against them.

Examples
--------
>>> order(Loop(estimate="imu", law="blend", turn_limit=True, ramp="turn_first"))
('estimate', 'pose_filter', 'lookahead', 'aid_rule', 'law', 'turn_limit', 'wheel_speeds', 'saturation', 'ramp')
>>> calls(Loop(estimate="online"))
('asmc_estimator_update', 'asmc_control', 'asmc_wheel_speeds')
>>> order_text(Loop())
'law -> wheel speeds -> saturation'
"""
from dataclasses import dataclass
from importlib import import_module

POSE = ("X_p", "Y_p", "theta_p")
"""The pose measured at the period's start (the law's names)."""
LAW_INPUTS = POSE + ("X_d", "Y_d", "theta_d", "v_d", "omega_d", "sigma", "xi_1", "xi_2", "k_1", "k_2", "alpha",
                     "beta", "c")
"""The law's arguments: pose, reference at the period's start, sigma, gains (`derivations.numeric.LAW_ARGS`)."""
WHEEL = ("w_left", "w_right")
"""Wheel angular speed commands (rad/s), the names of `derivations.command_limits`."""


@dataclass(frozen=True)
class Form:
    """One way to compute a stage.

    Attributes
    ----------
    key : object
        The value of the stage's `Stage.option` field of `Loop` that selects this form.
    derivation : str
        ``module.function`` of ``derivations`` the expressions come from (`derivation_function`).
    c_calls : tuple of str
        The generated C functions that compute it, in call order.
    inputs, outputs : tuple of str
        By the derivation's names.
    """

    key: object
    derivation: str
    c_calls: tuple
    inputs: tuple
    outputs: tuple


@dataclass(frozen=True)
class Stage:
    """One step of the control period.

    Attributes
    ----------
    name, label : str
        Identifier, and the words the docs use for it (``label`` appears in their order lists).
    computes : str
    paper : str
        The paper's equations, where the stage is the paper's ("" where it is not).
    option : str
        The `Loop` field that decides whether (and in which `Form`) the stage runs; "" for every period.
    forms : tuple of Form
    """

    name: str
    label: str
    computes: str
    paper: str
    option: str
    forms: tuple

    def form(self, loop):
        """The `Form` this stage runs in under ``loop``, or None where it does not run."""
        if not self.option:
            return self.forms[0]
        value = getattr(loop, self.option)
        return next((f for f in self.forms if f.key == value), None)


@dataclass(frozen=True)
class Loop:
    """Which optional stages one period runs.

    Attributes
    ----------
    estimate : str
        "" (the slip comes with the period: a prior, profiles, your own estimator), "online" (sigma, i_L,
        i_R from pose and wheels), "imu" (the field loop: the slip model's coefficients from pose, IMU and
        wheels; brings the pose filter, the look-ahead gain and the aid rule) or "model" (a fixed slip
        model at the IMU's gravity).
    law : str
        "stop" (the sliding-mode law alone, a hard stop outside its domain) or "blend" (the recovery).
    turn_limit : bool
        The limit is engaged this period (a finite scenario limit, or the aid rule engaged).
    ramp : bool or str
        True: ``asmc_ramp`` (a finite scenario limit); "turn_first": ``asmc_ramp_turn_first`` (the field
        loop's aid rule engaged); False: no ramp this period.
    """

    estimate: str = ""
    law: str = "stop"
    turn_limit: bool = False
    ramp: object = False


STAGES = (
    Stage("estimate", "slip estimate", "the slip the law and the wheel speeds use this period", "", "estimate", (
        Form("online", "derivations.slip_estimator.estimator_update", ("asmc_estimator_update",),
             ("X_1", "Y_1", "theta_1", "omega_L", "omega_R", "T"), ("sigma", "p_left", "p_right")),
        Form("imu", "derivations.slope_estimator.estimator_update",
             ("asmc_estimator_set_reference", "asmc_estimator_update_imu"),
             ("X_1", "Y_1", "theta_1", "g_x", "g_y", "g_z", "omega_L", "omega_R", "dt", "v_d", "omega_d"),
             ("sigma", "i_left", "i_right", "chi", "x_eff")),
        Form("model", "derivations.slope_model.evaluate", ("asmc_slip_model_evaluate",),
             ("g_x", "g_y", "v_p", "omega_p"), ("sigma", "i", "chi", "x_eff")))),
    Stage("pose_filter", "pose filter", "the pose the law and the aid rule get: odometry on this period's slip "
          "estimate, corrected by a share of the measured pose's error (the measured pose at gains 1)", "",
          "estimate", (Form("imu", "derivations.pose_filter.pose_filter_update", ("asmc_pose_filter_update",),
                            ("X_m", "Y_m", "theta_m", "omega_L", "omega_R", "sigma", "i_L", "i_R", "R_c", "b_eff",
                             "dt"), ("X_p", "Y_p", "theta_p")),)),
    Stage("lookahead", "look-ahead", "this period's surface gain c_k = 1 / max(1/c_0 - x_eff, 1/c_0)", "",
          "estimate", (Form("imu", "derivations.field_loop.lookahead_gain", ("asmc_lookahead_gain",),
                            ("c_0", "x_eff"), ("c",)),)),
    Stage("aid_rule", "aid rule", "whether the turn limit and the ramp act this period, and their limits", "",
          "estimate", (Form("imu", "derivations.field_loop.aid_rule_update", ("asmc_aid_rule_update",),
                            ("X_p", "Y_p", "X_d", "Y_d", "v_d", "omega_d", "omega_L", "omega_R", "R_c", "b_eff",
                             "binding", "dt"), ("engaged", "turn_rate", "turn_per_speed", "accel_limit")),)),
    Stage("law", "law", "the body command (v_p, omega_p) from the pose, the reference and sigma",
          "Eqs. 22, 25 with the reaching law of Eq. 26 (tanh; sgn: Eq. 24); Eqs. 15, 18, 19 without slip", "law", (
              Form("stop", "derivations.control_law.control_law", ("asmc_control",), LAW_INPUTS,
                   ("v_p", "omega_p")),
              Form("blend", "derivations.recovery.recovery_law", ("asmc_control_recover",),
                   LAW_INPUTS + ("K_x", "K_y", "K_theta", "D_low", "D_high", "E_low", "E_high", "H_low", "H_high"),
                   ("v_p", "omega_p")))),
    Stage("turn_limit", "turn limit", "the turn correction bounded: |omega - omega_ref| <= turn_rate + "
          "turn_per_speed |v_applied|, v_applied from the wheels applied over the last period", "", "turn_limit", (
              Form(True, "derivations.command_limits.turn_limit", ("asmc_turn_limit",),
                   ("omega", "omega_ref", "v_applied", "turn_rate", "turn_per_speed"), ("omega",)),)),
    Stage("wheel_speeds", "wheel speeds", "the wheel speeds giving (v_p, omega_p) under the estimated i_L, i_R "
          "on the effective track chi b_w", "Eq. 8 solved for the wheel speeds", "", (
              Form("", "derivations.slip_model.body_to_wheel_eff", ("asmc_wheel_speeds",),
                   ("v_p", "omega_p", "i_L", "i_R", "R_c", "b_w", "chi"), ("omega_L", "omega_R")),)),
    Stage("saturation", "saturation", "both wheels scaled by one factor so neither surface speed exceeds the "
          "limit (the curvature kept)", "", "", (
              Form("", "derivations.command_limits.saturation", ("asmc_wheel_speeds",),
                   WHEEL + ("wheel_radius", "wheel_speed_limit"), WHEEL + ("scale",)),)),
    Stage("ramp", "ramp", "the change from the wheels applied over the last period limited to accel_limit dt of "
          "surface speed (the field loop's aids: the turn first)", "", "ramp", (
              Form(True, "derivations.command_limits.ramp", ("asmc_ramp",),
                   WHEEL + ("prev_left", "prev_right", "wheel_radius", "accel_limit", "dt"), WHEEL),
              Form("turn_first", "derivations.command_limits.ramp_turn_first", ("asmc_ramp_turn_first",),
                   WHEEL + ("prev_left", "prev_right", "wheel_radius", "accel_limit", "dt"), WHEEL))),
)
"""The stages of one control period, in the order they run."""

STAGE_NAMES = tuple(s.name for s in STAGES)
C_FUNCTIONS = frozenset(f for s in STAGES for form in s.forms for f in form.c_calls)
"""Every generated C function a period calls (in some configuration)."""


def stage(name):
    """The `Stage` called ``name`` (KeyError for another name)."""
    for s in STAGES:
        if s.name == name:
            return s
    raise KeyError(name)


def stages(loop):
    """((Stage, Form), ...) that ``loop`` runs, in order."""
    return tuple((s, f) for s in STAGES if (f := s.form(loop)) is not None)


def order(loop):
    """The names of the stages ``loop`` runs, in order."""
    return tuple(s.name for s, _ in stages(loop))


def call_groups(loop):
    """((stage names, C calls), ...): consecutive stages one C call computes together merged
    (``asmc_wheel_speeds`` is the wheel speeds and the saturation).

    Examples
    --------
    >>> call_groups(Loop())[-1]
    (('wheel_speeds', 'saturation'), ('asmc_wheel_speeds',))
    """
    groups = []
    for s, f in stages(loop):
        if groups and groups[-1][1] == f.c_calls:
            groups[-1] = (groups[-1][0] + (s.name,), f.c_calls)
        else:
            groups.append(((s.name,), f.c_calls))
    return tuple(groups)


def calls(loop):
    """The generated C calls of one period of ``loop``, in order."""
    return tuple(c for _, group in call_groups(loop) for c in group)


def loop_of(c_calls):
    """The `Loop` whose forms a list of C calls uses (the first stage with an option decides it).

    Examples
    --------
    >>> loop_of(["asmc_estimator_update", "asmc_control_recover", "asmc_wheel_speeds", "asmc_ramp"])
    Loop(estimate='online', law='blend', turn_limit=False, ramp=True)
    """
    found, decided = set(c_calls), {}
    for s in STAGES:
        if s.option and s.option not in decided:
            keys = [f.key for f in s.forms if set(f.c_calls) <= found]
            if keys:
                decided[s.option] = keys[0]
    return Loop(**decided)


def rank(c_function):
    """(stage index, position in its form's calls) of a C function: the description's order of calls."""
    for i, s in enumerate(STAGES):
        for f in s.forms:
            if c_function in f.c_calls:
                return i, f.c_calls.index(c_function)
    raise KeyError(c_function)


def order_text(loop, arrow="->"):
    """The stage labels of ``loop`` joined by ``arrow`` (for an order line in the docs)."""
    return f" {arrow} ".join(s.label for s, _ in stages(loop))


def derivation_function(form):
    """The ``derivations`` function a `Form` names (imported on demand).

    Examples
    --------
    >>> derivation_function(stage("turn_limit").forms[0]).__name__
    'turn_limit'
    """
    module, _, name = form.derivation.rpartition(".")
    return getattr(import_module(module), name)
