"""The tables of a scenario file, as `common.schema.Record` models: each field's bounds and description
are its only definition (the loader's checks and ``docs/reference/scenario.md`` come from them).

`verify.sim.scenario.Scenario` holds one of each; the trajectory kinds live in
`verify.sim.trajectories`, the slip profiles and heading terms in `verify.sim.slip_profiles`, the
vehicle in `verify.sim.plant`, the estimator's tuning in `derivations.estimator_numeric`.
"""
import math
from typing import Literal

from pydantic import Field, field_validator, model_validator

from common.schema import Flag, Integer, Limit, Number, Record
from derivations.control_law import VARIANTS
from derivations.estimator_numeric import DEFAULT_ESTIMATOR, EstimatorParams
from derivations.gains import DEFAULT_GAINS, Gains
from derivations.reaching_law import REACHING_LAWS
from derivations.recovery import BAND_NAMES, DEFAULT_BANDS
from derivations.slip_model import CHI_MAX, CHI_MIN

from .ground_slip import SlopeModel
from .kanayama import DEFAULT_KANAYAMA, KanayamaGains
from .slip_profiles import (
    NO_HEADING,
    ZERO,
    AnyProfile,
    HeadingSlip,
    SideSlope,
    longitudinal_problem,
    slip_angle_problem,
)

CONTROLLERS = tuple(VARIANTS) + ("kanayama",)
ESTIMATE_MODES = {
    "exact": "the controller knows sigma, i_L, i_R",
    "scaled": "it believes scale x the true values",
    "biased": "it believes sigma + bias and i + i_bias",
    "none": "it believes there is no slip",
    "online": "it estimates sigma, i_L, i_R while it drives (derivations.slip_estimator; [estimate.online])",
    "oracle": "physics plant: the sigma measured on the plant over the last period, i as exact (kinematic: as exact)",
    "imu": "physics plant: the firmware's field loop; the generated C IMU slope estimator (estimate.prior) gives "
           "sigma, i_L, i_R and chi each period, the look-ahead schedule and the start-up aid rule act",
}
SLOPE_PRIORS = {
    "calibrated": "the estimator's default prior, fitted on the physics plant's default vehicle "
                  "(derivations.slope_estimator_numeric.DEFAULT_PARAMS); refused on a vehicle of other sizes",
    "naive": "no slip, an effective track 1.5 x the geometric one, wide uncertainty (NAIVE_PARAMS)",
    "model": "the scenario's [slip.model] as the prior means (your robot's model: tuning/identify.py writes it "
             "from a log), with the calibrated prior's std",
}
RECOVERY_MODES = {
    "stop": "outside the domain (1 + c X_e < eps) the command is zero: the law as derived, a hard stop",
    "blend": "blend to Kanayama's tracker (controller.kanayama gains) as 1 + c X_e falls from band_high "
             "to band_low (derivations.recovery)",
}
_POSITIVE = {"gt": 0}
_NONNEG = {"ge": 0}


def _choices(table):
    return "; ".join(f'"{k}": {v}' for k, v in table.items())


class Recovery(Record):
    """What the sliding-mode controller does near and outside its domain: the sliding-mode law alone where
    1 + c X_e >= band_high, the position error <= radius_low and |theta_e| <= heading_low_deg; Kanayama's
    alone where 1 + c X_e <= band_low, or the error >= radius_high, or |theta_e| >= heading_high_deg; a C^1
    blend between (``blend`` only, `derivations.recovery`)."""

    mode: Literal[tuple(RECOVERY_MODES)] = Field("stop", description=_choices(RECOVERY_MODES))
    band_low: Number = Field(DEFAULT_BANDS["band_low"], **_POSITIVE, description="1 + c X_e below which "
                             "Kanayama's tracker drives alone (-)")
    band_high: Number = Field(DEFAULT_BANDS["band_high"], **_POSITIVE, description="1 + c X_e above which the "
                              "sliding-mode law drives alone (-)")
    radius_low: Number = Field(DEFAULT_BANDS["radius_low"], **_POSITIVE, description="position error (m) below "
                               "which the sliding-mode law may drive alone")
    radius_high: Number = Field(DEFAULT_BANDS["radius_high"], **_POSITIVE, description="position error (m) "
                                "above which Kanayama's tracker drives alone")
    heading_low_deg: Number = Field(DEFAULT_BANDS["heading_low_deg"], **_POSITIVE, description="|theta_e| "
                                    "(deg) below which the sliding-mode law may drive alone")
    heading_high_deg: Number = Field(DEFAULT_BANDS["heading_high_deg"], gt=0, le=180, description="|theta_e| "
                                     "(deg) above which Kanayama's tracker drives alone")

    @model_validator(mode="after")
    def _ordered(self):
        for low, high in zip(BAND_NAMES[::2], BAND_NAMES[1::2]):
            if not getattr(self, low) < getattr(self, high):
                raise ValueError(f"{low} ({getattr(self, low):g}) must be below {high} ({getattr(self, high):g})")
        return self

    def params(self):
        """The band parameters in `derivations.recovery.BAND_PARAMS` order (headings in rad)."""
        return (self.band_low, self.band_high, self.radius_low, self.radius_high,
                math.radians(self.heading_low_deg), math.radians(self.heading_high_deg))


class Controller(Record):
    """Law, rate, gains, recovery, the wheel-command ramp and the turn limit
    |omega - omega_d| <= turn_limit + turn_limit_per_speed |v_applied| (`verify.sim.plant.turn_limit`)."""

    variant: Literal[CONTROLLERS] = Field("exact", description="the law (`derivations.control_law`) or "
                                          '"kanayama"; required in a file: ' + ", ".join(CONTROLLERS))
    reaching: Literal[tuple(REACHING_LAWS)] = Field("tanh", description="reaching law (Eq. 17): "
                                                    + ", ".join(REACHING_LAWS))
    rate_hz: Number = Field(100.0, **_POSITIVE, description="controller rate (Hz)")
    gains: Gains = Field(
        DEFAULT_GAINS, description="table of the seven gains xi1, xi2, k1, k2, alpha, beta, c: xi, k, c > 0, "
        "alpha > 1, 0 < beta < 1 (Eqs. 15, 17)")
    kanayama: KanayamaGains = DEFAULT_KANAYAMA
    recovery: Recovery = Recovery()
    accel_limit: Limit = Field(math.inf, **_POSITIVE, description="wheel-command ramp (m/s^2; inf: none)")
    turn_limit: Limit = Field(math.inf, **_NONNEG, description="turn limit (rad/s; inf: none)")
    turn_limit_per_speed: Number = Field(0.0, **_NONNEG, description="turn limit per unit speed (rad/m)")


class Actuator(Record):
    """The wheel drive of the kinematic plant, per side between the applied wheel command and the wheel
    (`derivations.actuator`): optionally one period of delay, then a first-order lag whose rate is
    limited, d(R_c omega)/dt = clip((R_c omega_cmd - R_c omega) / lag, -accel, accel). The drive starts
    at rest. The defaults are no drive: the wheels turn at each command at once (the paper's model). The
    physics plant has its own drive and ignores this table."""

    lag: Number = Field(0.0, **_NONNEG, description="time constant (s) of each side's lag between the wheel "
                        "command and the wheel speed (0: none; the physics plant's body follows in about 0.04)")
    accel: Limit = Field(math.inf, **_POSITIVE, description="largest rate of each side's wheel surface speed "
                         "|d(R_c omega)/dt| (m/s^2; inf: none)")
    delay: Integer = Field(0, ge=0, le=1, description="whole controller periods between the command and the "
                           "drive (0 or 1): with 1 the drive receives each command one period late")

    @property
    def active(self):
        """True when the drive changes anything (a lag, a rate limit or a delay)."""
        return self.lag > 0 or math.isfinite(self.accel) or self.delay > 0


class PoseFilter(Record):
    """Mode "imu": the pose filter in front of the law (`derivations.pose_filter`): odometry on the slip
    estimate, corrected each period by these shares of the measured pose's error. 1 (the default): the law
    gets the measured pose. With white pose noise a gain L keeps sqrt(L / (2 - L)) of its standard deviation;
    what a gain below 1 costs is the odometry's error."""

    position_gain: Number = Field(1.0, gt=0, le=1, description="share of the position error taken (-)")
    heading_gain: Number = Field(1.0, gt=0, le=1, description="share of the heading error taken (-)")

    @property
    def active(self):
        """True when the filter changes the pose the law gets."""
        return self.position_gain < 1 or self.heading_gain < 1


class SlopeSettings(Record):
    """Mode "imu": settings of the slope estimator that override its prior's
    (`derivations.slope_estimator_numeric.SlopeEstimatorParams`; absent: the prior's). The model-error
    allowances per window set how fast the estimate follows: lower, faster. The physics stage tunes them
    (``python tuning/optimize.py --physics FILES --estimator NAMES``)."""

    lat_floor: Number | None = Field(None, gt=0, description="lateral model-error allowance per window (m)")
    fwd_floor: Number | None = Field(None, gt=0, description="forward model-error allowance per window (m)")
    head_floor: Number | None = Field(None, gt=0, description="heading model-error allowance per window (rad)")

    def changes(self):
        """{setting: value} of the settings given."""
        return {k: v for k, v in self.model_dump().items() if v is not None}


class Estimate(Record):
    """What the controller believes about the slip. In the known modes (exact, scaled, biased) its sigma
    includes the heading and speed terms, evaluated at the measured heading and the reference speed."""

    mode: Literal[tuple(ESTIMATE_MODES)] = Field("exact", description=_choices(ESTIMATE_MODES))
    scale: Number = Field(1.0, description="scaled: the factor on the true slip (-)")
    bias: Number = Field(0.0, description="biased: added to sigma (-)")
    i_bias: Number = Field(0.0, description="biased: added to i_L and i_R (-)")
    icr_expansion: Number = Field(1.0, ge=CHI_MIN, le=CHI_MAX, description="the chi the controller's "
                                  "wheel-speed inverse believes (1: the geometric track); with [slip.model] the "
                                  "modes that know the slip believe the model's chi instead")
    heading_terms: Flag = Field(True, description="false: the controller's sigma leaves the heading and speed "
                                "terms out (it believes the sigma profile only)")
    online: EstimatorParams = Field(DEFAULT_ESTIMATOR, description="tuning of the online estimator (mode "
                                    '"online")')
    prior: Literal[tuple(SLOPE_PRIORS)] = Field("calibrated", description='mode "imu": the slope estimator\'s '
                                                "prior; " + _choices(SLOPE_PRIORS))
    pose_filter: PoseFilter = PoseFilter()
    slope: SlopeSettings = SlopeSettings()

    @model_validator(mode="after")
    def _field_loop_tables(self):
        for name, used in (("pose_filter", self.pose_filter.active), ("slope", bool(self.slope.changes()))):
            if used and self.mode != "imu":
                raise ValueError(f'{name}: part of the field loop (mode = "imu"), not of mode = "{self.mode}"')
        return self


class Outlier(Record):
    """One pose measurement displaced by (dx, dy) at the first controller step at or after ``time``."""

    time: Limit = Field(math.inf, **_NONNEG, description="when (s); required in the table")
    dx: Number = Field(0.0, description="displacement along X (m)")
    dy: Number = Field(0.0, description="displacement along Y (m)")


class Simulation(Record):
    """Integration and measurement."""

    substeps: Integer = Field(10, ge=1, description="RK4 substeps per controller period")
    noise_std: Number = Field(0.0, **_NONNEG, description="pose measurement noise, standard deviation (m)")
    seed: Integer = Field(0, **_NONNEG, description="seed of the noise")
    heading_noise_std: Number | None = Field(None, **_NONNEG, description="heading noise, standard deviation "
                                             "(rad); absent: the same number as noise_std")
    outlier: Outlier = Outlier()

    @field_validator("outlier", mode="before")
    @classmethod
    def _timed(cls, value):
        if isinstance(value, dict) and "time" not in value:
            raise ValueError("time: missing (when the outlier happens, s)")
        return value

    @model_validator(mode="after")
    def _heading_noise(self):
        if self.heading_noise_std is None:
            object.__setattr__(self, "heading_noise_std", self.noise_std)
        return self


class Ground(Record):
    """The ground: a plane tilted by slope_deg, falling towards the global direction downhill_deg (the fall
    line), with Coulomb friction. The physics plant and the speed planner use all three; on the kinematic
    plant a slope drives the slip model of ``[slip.model]`` (`verify.sim.ground_slip`; without that table
    the slope shapes only the speed plan)."""

    slope_deg: Number = Field(0.0, ge=-60, le=60, description="tilt of the plane (deg)")
    downhill_deg: Number = Field(-90.0, description="direction it falls towards (deg from +X; -90: towards -Y)")
    friction: Number = Field(0.8, **_POSITIVE, description="Coulomb friction coefficient (-)")


class PhysicsSettings(Record):
    """Physics-plant settings (``verify/physics/README.md`` says what each assumes)."""

    timestep: Number = Field(0.001, **_POSITIVE, description="MuJoCo's step (s); at least 2 per controller period")
    tyre_compliance: Number = Field(0.2, **_POSITIVE, description="time constant (s) of the friction "
                                    "constraint's softness: how fast the tyres creep under a side load")
    rolling_start: Flag = Field(True, description="the robot starts moving with the reference's speed and turn "
                                "rate at t = 0 (as the kinematic plant, which has no inertia, does); false: at rest")
    imu_noise_deg: Number = Field(0.0, **_NONNEG, description="tilt noise of the IMU's gravity direction: a random "
                                  "rotation, standard deviation per axis (deg), seeded by simulation.seed")


def _from_tuple(value):
    """A pose given in code as (x, y, theta) in m, m, rad."""
    if isinstance(value, (tuple, list)) and len(value) == 3:
        return {"x": value[0], "y": value[1], "theta_deg": math.degrees(value[2])}
    return value


class Pose(Record):
    """The robot's start pose. In code it is the tuple (x, y, theta) in m, m, rad."""

    x: Number = Field(description="X (m)")
    y: Number = Field(description="Y (m)")
    theta_deg: Number = Field(description="heading (deg from +X)")

    @model_validator(mode="before")
    @classmethod
    def _tuple(cls, value):
        return _from_tuple(value)

    def __iter__(self):
        return iter((self.x, self.y, math.radians(self.theta_deg)))

    def __len__(self):
        return 3

    def __getitem__(self, index):
        return tuple(self)[index]

    def __eq__(self, other):
        if isinstance(other, tuple):
            return tuple(self) == other
        return super().__eq__(other)

    def __hash__(self):
        return hash(tuple(self))

    def table(self):
        return {"x": self.x, "y": self.y, "theta_deg": self.theta_deg}


class SlipTable(Record):
    """The true slip: a profile over time per channel (absent: no slip), and heading and speed terms of sigma
    given as coefficients (heading) or as a side slope (slope, written back as heading)."""

    sigma: AnyProfile = Field(ZERO, description="lateral slip ratio sigma (Eq. 7), or a slip angle with unit "
                              '"deg"; |alpha| < 45 deg')
    i_L: AnyProfile = Field(ZERO, description="left longitudinal slip i_L (Eq. 6), signed, in [-0.5, 0.9)")
    i_R: AnyProfile = Field(ZERO, description="right longitudinal slip i_R (Eq. 6), signed, in [-0.5, 0.9)")
    heading: HeadingSlip | None = Field(None, description="heading and speed terms of sigma")
    slope: SideSlope | None = Field(None, description="the same terms from a side slope; not together with heading")
    model: SlopeModel | None = Field(None, description="coefficients of the slip model with inputs on the "
                                     "[ground] plane, driving the kinematic plant (`verify.sim.ground_slip`); "
                                     "an absent key takes the calibrated prior (an empty table: the prior), not "
                                     "the paper's model; the kinematic plant steps sigma_0, a_s, a_g, k_0 and i_0, "
                                     "the other eight must be 0; absent: no such slip")

    @field_validator("sigma")
    @classmethod
    def _angle(cls, profile):
        problem = slip_angle_problem(profile)
        if problem:
            raise ValueError(problem)
        return profile

    @field_validator("i_L", "i_R")
    @classmethod
    def _longitudinal(cls, profile):
        if profile.unit != "ratio":
            raise ValueError(f"unit: expected ratio, got {profile.unit!r}")
        problem = longitudinal_problem(profile)
        if problem:
            raise ValueError(problem)
        return profile

    @model_validator(mode="after")
    def _one_form(self):
        if self.heading is not None and self.slope is not None:
            raise ValueError("slope: give slip.heading (coefficients) or slip.slope (a slope), not both")
        if self.model is not None and (self.heading is not None or self.slope is not None):
            raise ValueError("model: the slip model on the ground gives sigma's heading terms; leave out "
                             "slip.heading and slip.slope")
        if self.slope is not None:
            object.__setattr__(self, "heading", self.slope.heading())
            object.__setattr__(self, "slope", None)
        if self.heading is not None and self.heading.is_zero and self.heading.creep_v0 == NO_HEADING.creep_v0:
            object.__setattr__(self, "heading", None)
        return self

    def __getitem__(self, channel):
        return getattr(self, channel)

    @property
    def terms(self):
        """The heading and speed terms (`HeadingSlip`; zero when absent)."""
        return self.heading if self.heading is not None else NO_HEADING

    def table(self):
        out = {k: self[k].table() for k in ("sigma", "i_L", "i_R")}
        if self.heading is not None:
            out["heading"] = self.heading.table()
        if self.model is not None:
            out["model"] = self.model.as_dict()
        return out
