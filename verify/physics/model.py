"""MJCF model of a wheeled field robot on a tilted plane, and a thin wrapper around MuJoCo.

`mjcf(vehicle, ground, physics)` writes the model as MJCF text from the scenario's tables:

* **Chassis**: a free body whose mass and height put the whole robot's centre of mass at
  ``vehicle.com_height`` (wheels and hubs included), with the box inertia of a
  1.2 wheelbase x 0.8 track x 0.4 m body. The pose the controller sees is the chassis origin,
  mid-way between the wheel centres at hub height (the paper's reference point).
* **Sprung hubs**: each wheel hangs on a vertical slide joint with a spring (2.5 Hz with the
  static corner load, damping ratio 0.5) preloaded so the robot starts at rest; a rigid
  four-point chassis would rock on two diagonal wheels and its wheel loads would jump.
* **Wheels**: spheres of ``wheel_radius`` (one contact point each, on the hinge's plane), on
  hinges with ``ARMATURE`` kg m^2 of reflected drive inertia. Each wheel's drive is a PI speed
  loop (a ``velocity`` actuator, ``SERVO_GAIN`` N m s/rad on the speed error, and an
  ``intvelocity`` actuator, ``SERVO_INTEGRAL`` N m/rad on the integrated speed error), its
  summed torque limited to ``MOTOR_TORQUE`` N m on the joint (``actuatorfrcrange``; without a
  limit a speed step spins the wheels up in a millisecond and the robot slews round), the
  integral held within one torque limit of the wheel angle after each `Robot.advance` (anti
  windup). No steady speed error; bandwidth about 100 rad/s with the wheel rolling (the robot's
  share of inertia on it), 800 rad/s with it in the air. ``drive = "skid_steer"``: four driven wheels at
  (+-wheelbase/2, +-track/2). ``"differential"``: two driven wheels on the axle through the
  origin and a frictionless caster ``wheelbase`` behind it (the body's mass a quarter of the
  way towards it).
* **Integrator**: MuJoCo's semi-implicit ``Euler``, so the contact solver and the step see the
  same drive torque. An implicit integrator (``implicitfast``) linearises a velocity actuator as
  damping *after* the constraint solve (the contact forces are computed against the unmodified
  inertia with the explicit servo torque): with the stiff P servo this model had before
  (20000 N m s/rad on 0.95 kg m^2, h kv / I = 21 at 1 ms) every step in the command kicked the
  body through the tyres harder than the wheel itself sped up, and a slow ramp from rest moved the
  body 2.8x (1 ms) or 1.9x (0.5 ms) faster than its wheels. The explicit drive needs
  h SERVO_GAIN / I < 2 (I the wheel's own inertia, in the air): the step is at most `MAX_TIMESTEP`.
* **Ground**: the plane z = 0 with gravity rotated by ``slope_deg`` towards ``downhill_deg``
  (the model's frame stays the slope's, so X, Y, theta are measured in the slope plane).
  Elliptic friction cones, coefficient ``ground.friction`` in both tangent directions.
* **Tyre compliance (an assumption)**: MuJoCo's contacts are soft; under a steady side force a
  tyre creeps sideways at a speed roughly proportional to that force, ``physics.tyre_compliance``
  (the friction constraint's time constant, ``solreffriction``) scaling it. 0.2 s gives a
  lateral creep of about 0.029 m/s for the default robot across a 10 deg slope: the slip ratio
  sigma falls with speed (0.058 / 0.029 / 0.019 at 0.5 / 1 / 1.5 m/s). A real tyre's cornering
  stiffness would rather give a slip *angle* proportional to the side force (sigma independent
  of speed); neither is measured on this robot.
"""
import math
from dataclasses import dataclass

import numpy as np

from common.errors import UserError

GRAVITY = 9.81
WHEEL_MASS = 10.0
"""kg per wheel (tyre and rim)."""
HUB_MASS = 2.0
"""kg per hub (the sprung-to-unsprung link)."""
CASTER_MASS = 5.0
CASTER_RADIUS = 0.1
ARMATURE = 0.5
"""Reflected inertia of each wheel's drive (motor and gearbox), kg m^2."""
SERVO_GAIN = 800.0
"""Proportional gain of each wheel's speed loop, N m per rad/s of wheel-speed error (explicit: the
stiffest gain the Euler step takes with margin at 1 ms, h kv / I = 0.84 on a wheel in the air)."""
SERVO_INTEGRAL = 8000.0
"""Integral gain of each wheel's speed loop, N m per rad of wheel-angle error (integral time
SERVO_GAIN / SERVO_INTEGRAL = 0.1 s): no steady speed error under load, e.g. in a turn."""
MOTOR_TORQUE = 300.0
"""Torque limit of each wheel's drive, N m: above the traction of a loaded wheel at friction 0.8
(0.8 x 735 N x 0.3 m = 176 N m), so the ground, not the motor, limits; 150 N m stalled the
skid-steer turns on the 10 deg circle (turning resistance needs about 176 N m per wheel)."""
MAX_TIMESTEP = 0.002
"""s: the largest MuJoCo step the explicit speed loop is stable at (h SERVO_GAIN / I = 1.68 < 2 for a
wheel in the air, I = ARMATURE + the wheel's own 0.45 kg m^2)."""
SUSPENSION_HZ = 2.5
SUSPENSION_DAMPING = 0.5
SUSPENSION_TRAVEL = 0.15
"""m either way from the static position."""

SKID_STEER_WHEELS = ("fl", "fr", "rl", "rr")
DIFFERENTIAL_WHEELS = ("l", "r")


def _f(x):
    """A float written to the MJCF with every digit (the text is deterministic)."""
    return repr(float(x))


def gravity_vector(ground):
    """Gravity (m/s^2) in the slope's frame: tilted by slope_deg towards downhill_deg."""
    a, az = math.radians(ground.slope_deg), math.radians(ground.downhill_deg)
    return (GRAVITY * math.sin(a) * math.cos(az), GRAVITY * math.sin(a) * math.sin(az), -GRAVITY * math.cos(a))


def wheel_layout(vehicle):
    """[(name, x, y, side)] of the driven wheels in the chassis frame (x forward, y left)."""
    b, L = vehicle.track_width, vehicle.wheelbase
    if vehicle.drive == "skid_steer":
        return [("fl", L / 2, b / 2, "left"), ("fr", L / 2, -b / 2, "right"),
                ("rl", -L / 2, b / 2, "left"), ("rr", -L / 2, -b / 2, "right")]
    return [("l", 0.0, b / 2, "left"), ("r", 0.0, -b / 2, "right")]


def mjcf(vehicle, ground, physics):
    """MJCF text of the robot on its ground (see the module docstring for every part).

    Parameters
    ----------
    vehicle : verify.sim.plant.Vehicle
    ground : verify.sim.scenario.Ground
    physics : verify.sim.scenario.PhysicsSettings

    Returns
    -------
    str

    Examples
    --------
    >>> from verify.sim.plant import DEFAULT_VEHICLE
    >>> from verify.sim.scenario import Ground, PhysicsSettings
    >>> "<freejoint" in mjcf(DEFAULT_VEHICLE, Ground(), PhysicsSettings())
    True
    """
    if physics.timestep > MAX_TIMESTEP:
        raise UserError(f"physics.timestep: {physics.timestep:g} s is above {MAX_TIMESTEP:g} s, where the "
                        "explicit wheel speed loop of the physics model goes unstable")
    R = vehicle.wheel_radius
    wheels = wheel_layout(vehicle)
    differential = vehicle.drive != "skid_steer"
    unsprung = len(wheels) * (WHEEL_MASS + HUB_MASS) + (CASTER_MASS if differential else 0.0)
    body_mass = vehicle.mass - unsprung
    if body_mass <= 0.1 * vehicle.mass:
        raise ValueError(f"vehicle.mass {vehicle.mass:g} kg is too light for {unsprung:g} kg of wheels and hubs")
    # The whole robot's CoM at com_height: wheels and hubs at R, the caster lower.
    z_body = (vehicle.mass * vehicle.com_height - len(wheels) * (WHEEL_MASS + HUB_MASS) * R
              - (CASTER_MASS * CASTER_RADIUS if differential else 0.0)) / body_mass - R
    x_body = -0.25 * vehicle.wheelbase if differential else 0.0
    corners = len(wheels) + (1 if differential else 0)
    m_corner = body_mass / corners
    k = m_corner * (2 * math.pi * SUSPENSION_HZ) ** 2
    c = 2 * SUSPENSION_DAMPING * math.sqrt(k * m_corner)
    preload = -m_corner * GRAVITY / k  # spring length at rest so the start pose is static
    Lb, Wb, Hb = 1.2 * vehicle.wheelbase, 0.8 * vehicle.track_width, 0.4
    inertia = (body_mass * (Wb ** 2 + Hb ** 2) / 12, body_mass * (Lb ** 2 + Hb ** 2) / 12,
               body_mass * (Lb ** 2 + Wb ** 2) / 12)
    g = gravity_vector(ground)
    mu = _f(ground.friction)
    iw = (WHEEL_MASS * R * R / 4, WHEEL_MASS * R * R / 2, WHEEL_MASS * R * R / 4)
    susp = (f'type="slide" axis="0 0 1" stiffness="{_f(k)}" damping="{_f(c)}" springref="{_f(preload)}" '
            f'limited="true" range="{_f(-SUSPENSION_TRAVEL)} {_f(SUSPENSION_TRAVEL)}"')
    out = ['<mujoco model="field_robot">',
           f'  <option timestep="{_f(physics.timestep)}" gravity="{" ".join(_f(v) for v in g)}" '
           'integrator="Euler" cone="elliptic"/>',
           '  <worldbody>',
           f'    <geom name="ground" type="plane" size="0 0 1" friction="{mu} 0.005 0.0001" condim="3"/>',
           f'    <body name="chassis" pos="0 0 {_f(R)}">',
           '      <freejoint name="root"/>',
           f'      <inertial pos="{_f(x_body)} 0 {_f(z_body)}" mass="{_f(body_mass)}" '
           f'diaginertia="{" ".join(_f(v) for v in inertia)}"/>',
           f'      <geom type="box" size="{_f(Lb / 2)} {_f(Wb / 2)} {_f(Hb / 2)}" pos="{_f(x_body)} 0 {_f(z_body)}" '
           'contype="0" conaffinity="0" mass="0"/>']
    for name, x, y, _side in wheels:
        out += [f'      <body name="hub_{name}" pos="{_f(x)} {_f(y)} 0">',
                f'        <joint name="susp_{name}" {susp}/>',
                f'        <inertial pos="0 0 0" mass="{_f(HUB_MASS)}" diaginertia="0.01 0.01 0.01"/>',
                f'        <body name="wheel_{name}">',
                f'          <joint name="spin_{name}" type="hinge" axis="0 1 0" armature="{_f(ARMATURE)}" '
                f'actuatorfrcrange="{_f(-MOTOR_TORQUE)} {_f(MOTOR_TORQUE)}"/>',
                f'          <inertial pos="0 0 0" mass="{_f(WHEEL_MASS)}" '
                f'diaginertia="{" ".join(_f(v) for v in iw)}"/>',
                f'          <geom name="tyre_{name}" type="sphere" size="{_f(R)}" '
                'contype="0" conaffinity="0" mass="0"/>',
                '        </body>',
                '      </body>']
    if differential:
        out += [f'      <body name="caster" pos="{_f(-vehicle.wheelbase)} 0 {_f(CASTER_RADIUS - R)}">',
                f'        <joint name="susp_caster" {susp}/>',
                f'        <inertial pos="0 0 0" mass="{_f(CASTER_MASS)}" diaginertia="0.01 0.01 0.01"/>',
                f'        <geom name="caster" type="sphere" size="{_f(CASTER_RADIUS)}" '
                'contype="0" conaffinity="0" mass="0"/>',
                '      </body>']
    out += ['    </body>', '  </worldbody>', '  <contact>']
    for name, *_ in wheels:  # explicit pairs: the tyre's friction softness apart from the normal contact
        out.append(f'    <pair geom1="tyre_{name}" geom2="ground" condim="3" friction="{mu} {mu} 0.005 0.0001 0.0001" '
                   f'solreffriction="{_f(physics.tyre_compliance)} 1"/>')
    if differential:
        out.append('    <pair geom1="caster" geom2="ground" condim="1"/>')
    out += ['  </contact>', '  <actuator>']
    for name, *_ in wheels:
        out.append(f'    <velocity name="drive_{name}" joint="spin_{name}" kv="{_f(SERVO_GAIN)}"/>')
        out.append(f'    <intvelocity name="drive_int_{name}" joint="spin_{name}" kp="{_f(SERVO_INTEGRAL)}" '
                   'actrange="-1e9 1e9"/>')
    out += ['  </actuator>', '</mujoco>', '']
    return "\n".join(out)


def require_mujoco():
    """The ``mujoco`` module, or a `UserError` saying how to install it."""
    try:
        import mujoco
    except ImportError:
        raise UserError("the physics plant needs mujoco: pip install -e '.[physics]'") from None
    return mujoco


@dataclass
class BodyVelocity:
    """Chassis velocity in its heading frame: forward and leftward speed (m/s), yaw rate (rad/s)."""

    forward: float
    left: float
    yaw_rate: float


class Robot:
    """The compiled model and its state; commands are wheel angular speeds per side (rad/s).

    Examples
    --------
    >>> from verify.sim.plant import DEFAULT_VEHICLE
    >>> from verify.sim.scenario import Ground, PhysicsSettings
    >>> robot = Robot(DEFAULT_VEHICLE, Ground(), PhysicsSettings())
    >>> robot.reset((0.0, 0.0, 0.0))
    >>> robot.command(1.0, 1.0); robot.advance(0.5)
    >>> 0.1 < robot.pose()[0] < 0.2
    True
    """

    def __init__(self, vehicle, ground, physics):
        self.mujoco = require_mujoco()
        self.vehicle = vehicle
        self.xml = mjcf(vehicle, ground, physics)
        self.model = self.mujoco.MjModel.from_xml_string(self.xml)
        self.data = self.mujoco.MjData(self.model)
        layout = wheel_layout(vehicle)
        self.left = np.array([side == "left" for *_, side in layout])
        self.spin_dof = np.array([self.model.jnt_dofadr[self.model.joint(f"spin_{n}").id] for n, *_ in layout])
        self.spin_qpos = np.array([self.model.jnt_qposadr[self.model.joint(f"spin_{n}").id] for n, *_ in layout])
        self.ctrl_p = np.array([self.model.actuator(f"drive_{n}").id for n, *_ in layout])
        self.ctrl_i = np.array([self.model.actuator(f"drive_int_{n}").id for n, *_ in layout])
        self.act_i = np.array([self.model.actuator_actadr[j] for j in self.ctrl_i])
        self._spin_q, self._act_i = _view_index(self.spin_qpos), _view_index(self.act_i)
        self._ctrl_sides = (np.concatenate([self.ctrl_p[self.left], self.ctrl_i[self.left]]),
                            np.concatenate([self.ctrl_p[~self.left], self.ctrl_i[~self.left]]))
        self.tyre_geoms = np.array([self.model.geom(f"tyre_{n}").id for n, *_ in layout])
        self._wheel_of_geom = {int(g): i for i, g in enumerate(self.tyre_geoms)}
        self._sides = tuple([i for i, left in enumerate(self.left) if left == side] for side in (True, False))
        self._spin_dof = self.spin_dof.tolist()
        self._chassis = self.model.body("chassis").id
        self._gravity = np.asarray(self.model.opt.gravity, dtype=float).copy()
        self._gravity_norm = np.linalg.norm(self._gravity)
        self._yaw = 0.0

    @property
    def timestep(self):
        return float(self.model.opt.timestep)

    @property
    def time(self):
        return float(self.data.time)

    def reset(self, pose, speed=0.0, yaw_rate=0.0):
        """Place the robot at ``pose`` = (X, Y, theta) on its sprung equilibrium, at rest or
        moving forward at ``speed`` (m/s) while turning at ``yaw_rate`` (rad/s), the wheels
        rolling with the geometric track width (Eq. 8 without slip)."""
        x, y, th = pose
        self.mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[0:2] = x, y
        self.data.qpos[3:7] = math.cos(th / 2), 0.0, 0.0, math.sin(th / 2)
        self.data.qvel[0:2] = speed * math.cos(th), speed * math.sin(th)
        self.data.qvel[5] = yaw_rate  # the free joint's angular velocity is in the body frame (z up)
        R, b = self.vehicle.wheel_radius, self.vehicle.track_width
        wl, wr = (speed - yaw_rate * b / 2) / R, (speed + yaw_rate * b / 2) / R
        self.data.qvel[self.spin_dof] = np.where(self.left, wl, wr)
        self._yaw = float(th)
        self.command(wl, wr)
        self.mujoco.mj_forward(self.model, self.data)

    def command(self, w_left, w_right):
        """Hold wheel angular speeds (rad/s) on the left and right side."""
        ctrl = self.data.ctrl
        ctrl[self._ctrl_sides[0]] = w_left  # proportional and integral actuators of each side
        ctrl[self._ctrl_sides[1]] = w_right

    def advance(self, seconds):
        """Step the physics for ``seconds`` (a whole number of timesteps), then hold each speed loop's
        integral within ``MOTOR_TORQUE / SERVO_INTEGRAL`` rad of its wheel angle."""
        n = int(round(seconds / self.model.opt.timestep))
        if n > 0:
            self.mujoco.mj_step(self.model, self.data, nstep=n)
            # anti windup: the integral part of each speed loop within one torque limit of its wheel
            q = self.data.qpos[self._spin_q]
            wind = MOTOR_TORQUE / SERVO_INTEGRAL
            self.data.act[self._act_i] = self.data.act[self._act_i].clip(q - wind, q + wind)

    def pose(self):
        """(X, Y, theta) of the chassis origin; theta unwrapped continuously across calls."""
        x, y, _, qw, qx, qy, qz = self.data.qpos[:7].tolist()
        yaw = math.atan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz))
        self._yaw += math.remainder(yaw - self._yaw, 2 * math.pi)
        return x, y, self._yaw

    def velocity(self):
        """`BodyVelocity` of the chassis origin."""
        th = self.pose()[2]  # a second read moves the unwrapped heading by at most an ulp, as it always has
        vx, vy = self.data.qvel[:2].tolist()
        rot = self.data.xmat[self._chassis].reshape(3, 3)
        wz = float((rot @ self.data.qvel[3:6])[2])
        c, s = math.cos(th), math.sin(th)
        return BodyVelocity(c * vx + s * vy, -s * vx + c * vy, wz)

    def gravity_body(self):
        """Unit gravity in the chassis frame (x forward, y left, z up): what an IMU's accelerometer gives at
        rest; (0, 0, -1) on level ground, y < 0 when the left side is uphill."""
        rot = self.data.xmat[self._chassis].reshape(3, 3)
        return rot.T @ self._gravity / self._gravity_norm

    def _contacts(self):
        """[(dim, friction, normal, |tangential|, driven wheel or -1)] of each contact, in one pass. The
        contact-frame force is ``efc_force`` at the contact's address, what ``mj_contactForce`` copies for the
        model's elliptic cones (zero for a contact excluded from the constraints)."""
        c, force = self.data.contact, self.data.efc_force.tolist()
        out = []
        for adr, dim, mu, g1, g2 in zip(c.efc_address.tolist(), c.dim.tolist(), c.friction[:, 0].tolist(),
                                        c.geom1.tolist(), c.geom2.tolist()):
            f = force[adr:adr + dim] + [0.0] * (3 - dim) if adr >= 0 else [0.0, 0.0, 0.0]
            out.append((dim, mu, f[0], math.hypot(f[1], f[2]),
                        self._wheel_of_geom.get(g1, self._wheel_of_geom.get(g2, -1))))
        return out

    def friction_usage(self, contacts=None):
        """Largest |tangential| / (friction x normal) force over the tyre contacts (1: sliding); ``contacts``
        of `_contacts` if already read."""
        worst = 0.0
        for dim, mu, normal, tangential, _ in self._contacts() if contacts is None else contacts:
            if normal > 1e-9 and dim >= 3:
                worst = max(worst, tangential / (mu * normal))
        return worst

    def tyre_forces(self, contacts=None):
        """Per driven wheel (`wheel_layout` order): the contact's normal force and |tangential| force (N),
        both 0 for a wheel off the ground."""
        out = [[0.0, 0.0] for _ in self.tyre_geoms]
        for _, _, normal, tangential, wheel in self._contacts() if contacts is None else contacts:
            if wheel >= 0:
                out[wheel][0] += normal
                out[wheel][1] += tangential
        return np.array(out).reshape(len(self.tyre_geoms), 2)

    def load_transfer_ratio(self, contacts=None):
        """LTR = (N_right - N_left) / (N_right + N_left) of the tyres' normal forces (0 with no load)."""
        normal = self.tyre_forces(contacts)[:, 0].tolist()
        left, right = (_total(normal[i] for i in side) for side in self._sides)
        return (right - left) / (right + left) if right + left > 0 else 0.0

    def wheel_speeds(self):
        """Mean (left, right) wheel angular speed actually turning (rad/s)."""
        w = self.data.qvel.tolist()
        return tuple(_total(w[self._spin_dof[i]] for i in side) / len(side) for side in self._sides)


def _total(values):
    """Sum from 0.0 in order: what NumPy's sum of fewer than 8 numbers gives, bit for bit (signed zeros too)."""
    out = 0.0
    for v in values:
        out += v
    return out


def _view_index(index):
    """``index`` (ascending integers) as a slice where evenly spaced, so reading with it gives a view."""
    index = [int(i) for i in index]
    step = index[1] - index[0] if len(index) > 1 else 1
    if step > 0 and index == list(range(index[0], index[-1] + 1, step)):
        return slice(index[0], index[-1] + 1, step)
    return np.array(index)
