# Copyright 2026 truckseat_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
Conversion of engine samples to standard ROS messages (preallocated, reused).

Frames: ``world`` (fixed, gravity aligned, x forward, z up), ``body`` and ``seat`` (roll with
the sprung mass by θ_s about x), ``axle`` (rolls by θ_u). Positive roll raises the +y side:
the seat sits at y = +a1 (the model's seat deflection is ``x_h - x_s - a1 sin θ_s``).

Any vehicle (:mod:`truckseat_ros.core.vehicle`): ``joint_states`` names every dof
(``vehicle.dof_names``), ``road/elevation`` every road element (``vehicle.road_names``) and
``distance``; ``body`` is the seat's floor body (the paper: the sprung mass; the trucks: the
cab; a seat on the road, a seat-test platform: fixed at zero), ``axle`` the body holding the
first road element (the trucks: the front axle); a body
that also pitches (ISO 8855: positive pitch lowers the front, a positive rotation about y)
has the orientation ``R = Ry(pitch) Rx(roll)`` (ROS roll-pitch-yaw with zero yaw), and its
twist, the seat/imu's specific force and angular velocity are expressed in that frame. The
paper's axle keeps its messages field for field.

With ``pan_axes`` (every vehicle but the paper's axle) seat/imu reads the pan's three-axis
specific force (:func:`~truckseat_ros.core.kinematics.seat_pan` with gravity: its fore-aft
and lateral accelerations too), seat/accel_ticks carries the columns ``seat_acc_x,
seat_acc_y``, and every body that rolls or pitches has its odometry ``<body>/odom`` (child
frame: the body's name; not for the names ``body`` and ``axle``, which are ``body/odom`` and
``axle/odom``). Every vehicle has seat/floor_imu: the specific force of the seat mounting
point (the floor under the seat), in the floor body's frame.
"""

from __future__ import annotations

import math

from builtin_interfaces.msg import Time
from geometry_msgs.msg import AccelStamped, WrenchStamped
from nav_msgs.msg import Odometry
import numpy as np
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import Float64MultiArray, Header, MultiArrayDimension

from .cdr_templates import CdrFrame, CdrTemplate, set_field
from ..core._jit import njit
from ..core.kinematics import GRAVITY, tilt_compiled
from ..core.model import output_layout
from ..core.vehicle import load_vehicle

#: Nanoseconds per second (the stamp helpers below are the only conversions).
NS_PER_S = 1_000_000_000
#: Variance reported for ideal (noise-free) simulated measurements: the integrator's
#: resolution, so that the covariance is "known" in the sense of sensor_msgs/Imu (all zeros
#: would mean "unknown").
IDEAL_VARIANCE = 1e-12

_STAMP = [('header.stamp.sec', 'i'), ('header.stamp.nanosec', 'I')]
_ODOM = [('pose.pose.position.z', 'd'), ('pose.pose.orientation.x', 'd'),
         ('pose.pose.orientation.w', 'd'), ('twist.twist.linear.y', 'd'),
         ('twist.twist.linear.z', 'd'), ('twist.twist.angular.x', 'd')]
#: The fields a pitching body adds to its odometry (after :data:`_ODOM`).
_ODOM_PITCH = [('pose.pose.orientation.y', 'd'), ('pose.pose.orientation.z', 'd'),
               ('twist.twist.linear.x', 'd'), ('twist.twist.angular.y', 'd'),
               ('twist.twist.angular.z', 'd')]
_IMU = [('orientation.x', 'd'), ('orientation.w', 'd'), ('angular_velocity.x', 'd'),
        ('angular_velocity.y', 'd'), ('angular_velocity.z', 'd'),
        ('linear_acceleration.x', 'd'), ('linear_acceleration.y', 'd'),
        ('linear_acceleration.z', 'd')]


def _body_index(x_index: dict, body) -> tuple:
    """
    Return ``(indices of z, z', roll, roll', pitch, pitch' in the state, has pitch)``.

    An index is -1 where the body has no such dof; ``body`` None (a seat standing on the
    road: a seat-test platform) has none.
    """
    name = '' if body is None else body.name
    idx = tuple(x_index.get(f'{name}_{q}', -1)
                for q in ('z', 'z_dot', 'roll', 'roll_dot', 'pitch', 'pitch_dot'))
    return idx, body is not None and 'pitch' in body.dofs


def split_stamp(stamp_ns: int) -> tuple[int, int]:
    """``(sec, nanosec)`` of an integer number of nanoseconds (builtin_interfaces/Time)."""
    return divmod(int(stamp_ns), NS_PER_S)


def stamp_of(stamp_ns: int) -> Time:
    """builtin_interfaces/Time for an integer number of nanoseconds."""
    sec, nanosec = split_stamp(stamp_ns)
    return Time(sec=sec, nanosec=nanosec)


def stamp_ns(stamp) -> int:
    """Integer nanoseconds of a builtin_interfaces/Time (``sec``, ``nanosec``)."""
    return stamp.sec * NS_PER_S + stamp.nanosec


def _diag(n: int, var: float) -> np.ndarray:
    return (np.eye(n) * var).ravel()


class MessageSet:
    """
    The messages the simulator publishes each period, filled from one sample.

    Parameters
    ----------
    frames : dict
        ``world``, ``body``, ``axle``, ``seat`` frame ids.
    accel_var, gyro_var : float
        Variances reported for seat/imu linear acceleration [m²/s⁴] and angular velocity
        [rad²/s²] (noise variance, or :data:`IDEAL_VARIANCE` for an ideal sensor).
    vehicle : str, path, mapping or Vehicle, optional
        The vehicle whose samples these are (default ``'paper_axle'``; the module docstring
        says what each message carries for any vehicle).
    pan_axes : bool
        The samples carry the pan's fore-aft and lateral accelerations
        (:class:`~truckseat_ros.core.engine.SimEngine` ``pan_axes``): seat/imu's three-axis
        specific force, the accel_ticks columns ``seat_acc_x, seat_acc_y`` and the odometry
        of every rotating body (:attr:`BODY_ODOMS`). False: the paper's messages.

    Attributes
    ----------
    FIELDS : dict
        The changing fields of each message, in the order :meth:`values` returns them.
    BODY_ODOMS : dict
        ``<body>/odom`` topic -> key of :meth:`serialize` (``<body>_odom``) of every body with
        a roll or pitch dof (``pan_axes`` only; not ``body`` and ``axle``).

    """

    def __init__(self, frames: dict[str, str], accel_var: float = IDEAL_VARIANCE,
                 gyro_var: float = IDEAL_VARIANCE, vehicle=None, pan_axes: bool = False):
        self.frames = frames
        self.pan_axes = pan_axes
        v = self.vehicle = load_vehicle(vehicle or 'paper_axle')
        dofs, nq, nr = v.dof_names, len(v.dof_names), len(v.road_elements)
        x_index = {n: i for i, n in enumerate(v.state_names)}
        out_names, out_slices = output_layout(v)
        out_index = {n: i for i, n in enumerate(out_names)}
        floor = None if v.floor_body == 'road' else v.body(v.floor_body)
        axle = v.body(v.road_elements[0].upper)
        # indices into the state and the outputs (-1: no such dof; see _plan)
        self._joint_idx = (*(x_index[n] for n in dofs), *(x_index[f'{n}_dot'] for n in dofs))
        self._gf = out_slices['generalized_forces']
        self._body_idx, self._body_pitch = _body_index(x_index, floor)
        self._axle_idx, self._axle_pitch = _body_index(x_index, axle)
        seat = v.seat
        self._seat_out_idx = (
            out_index[f'xdot.{v.seat_body}_z_dot'],
            out_index.get(f'xdot.{v.floor_body}_roll_dot', -1),
            out_index.get(f'xdot.{v.floor_body}_pitch_dot', -1),
            out_index[f'deflection.{seat}'], out_index[f'deflection_rate.{seat}'],
            out_index[f'spring_force.{seat}'], out_index[f'damper_force.{seat}'])
        self._n_inputs = 2 * nr + 1
        # fixed names, frame ids, covariances and array lengths: the CDR layout never changes
        self.joint_states = JointState(name=list(dofs), position=[0.0] * nq,
                                       velocity=[0.0] * nq, effort=[0.0] * nq)
        self.imu = Imu(header=Header(frame_id=frames['seat']),
                       orientation_covariance=_diag(3, IDEAL_VARIANCE),
                       angular_velocity_covariance=_diag(3, gyro_var),
                       linear_acceleration_covariance=_diag(3, accel_var))
        # seat/floor_imu: the seat mounting point, in the floor body's frame (oriented as it)
        self.floor_imu = Imu(header=Header(frame_id=frames['body']),
                             orientation_covariance=_diag(3, IDEAL_VARIANCE),
                             angular_velocity_covariance=_diag(3, gyro_var),
                             linear_acceleration_covariance=_diag(3, accel_var))
        # <body>/odom of every rotating body (pan_axes: not the paper's axle)
        self.BODY_ODOMS = {}
        self._body_odoms = []
        for b in (v.bodies if pan_axes else ()):
            if not {'roll', 'pitch'} & set(b.dofs) or b.name in ('body', 'axle'):
                continue
            key = f'{b.name}_odom'
            setattr(self, key, self._odom(b.name))
            self.BODY_ODOMS[f'{b.name}/odom'] = key
            self._body_odoms.append((key, *_body_index(x_index, b)))
        self.accel = AccelStamped(header=Header(frame_id=frames['world']))
        self.body_odom = self._odom(frames['body'])
        self.axle_odom = self._odom(frames['axle'])
        self.travel = JointState(name=['seat_travel'], position=[0.0], velocity=[0.0],
                                 effort=[0.0])
        # road/elevation: the road under each tyre, and the distance travelled
        self.road = JointState(name=[*v.road_names, 'distance'], position=[0.0] * (nr + 1),
                               velocity=[0.0] * (nr + 1))
        self.actuator = WrenchStamped(header=Header(frame_id=frames['seat']))
        self.clock = Clock()
        self.ticks = Float64MultiArray()
        self._ticks_templates: dict[int, CdrTemplate] = {}
        self._frame: CdrFrame | None = None
        self._stamps: np.ndarray | None = None  # the frame's integers: (sec, nanosec) each
        self._src: np.ndarray | None = None  # the numbers of a sample (:meth:`_plan`)
        bp = self._body_pitch
        self.FIELDS = {
            'joint_states': _STAMP + [(f'{a}[{i}]', 'd')
                                      for a in ('position', 'velocity', 'effort')
                                      for i in range(nq)],
            'imu': _STAMP + _IMU + ([('orientation.y', 'd'), ('orientation.z', 'd')]
                                    if bp else []),
            'accel': _STAMP + [('accel.linear.z', 'd'), ('accel.angular.x', 'd')]
            + ([('accel.angular.y', 'd')] if bp else []),
            'body_odom': _STAMP + _ODOM + (_ODOM_PITCH if bp else []),
            'axle_odom': _STAMP + _ODOM + (_ODOM_PITCH if self._axle_pitch else []),
            **{key: _STAMP + _ODOM + (_ODOM_PITCH if pitch else [])
               for key, _, pitch in self._body_odoms},
            'floor_imu': _STAMP + _IMU + ([('orientation.y', 'd'), ('orientation.z', 'd')]
                                          if bp else []),
            'travel': _STAMP + [('position[0]', 'd'), ('velocity[0]', 'd'), ('effort[0]', 'd')],
            'actuator': _STAMP + [('wrench.force.z', 'd')],
            'road': _STAMP + [(f'{a}[{i}]', 'd') for a in ('position', 'velocity')
                              for i in range(nr + 1)],
            'clock': [('clock.sec', 'i'), ('clock.nanosec', 'I')],
        }

    def _odom(self, child: str) -> Odometry:
        m = Odometry(header=Header(frame_id=self.frames['world']), child_frame_id=child)
        m.pose.covariance = m.twist.covariance = _diag(6, IDEAL_VARIANCE)
        return m

    # ------------------------------------------------------------------ values
    def _plan(self) -> None:
        """
        Lay out the numbers of :meth:`_numbers` and the gather of the messages' float fields.

        The source vector is ``x`` with a 0.0 appended (the slot of a dof a body does not
        have), the outputs, the inputs, ``distance, speed, actuator_force, travel, rate,
        spring + damper``, the seat/imu and seat/floor_imu blocks (10 each: :data:`_IMU`
        then ``orientation.y, orientation.z``) and the odometry rows (:data:`_ODOM` then
        :data:`_ODOM_PITCH`, 11 per body); each message's float fields are elements of it.
        """
        v = self.vehicle
        nx, nr = 2 * len(v.dof_names), len(v.road_elements)
        n_out = len(output_layout(v)[0])
        zero = nx
        o_out = nx + 1
        o_u = o_out + n_out
        o_misc = o_u + self._n_inputs
        o_imu = o_misc + 6
        o_fimu = o_imu + 10
        o_odom = o_fimu + 10
        odoms = [('body_odom', self._body_idx, self._body_pitch),
                 ('axle_odom', self._axle_idx, self._axle_pitch),
                 *((key, idx, pitch) for key, idx, pitch in self._body_odoms)]
        nb = len(odoms)
        self._src = np.zeros(o_odom + 11 * nb)
        self._no_inputs = np.zeros(self._n_inputs)
        self._layout = np.array((o_out, o_u, o_misc, o_imu, o_fimu, o_odom, nb,
                                 self._body_pitch, self.pan_axes, *self._seat_out_idx),
                                dtype=np.intp)
        self._odom_idx = np.ascontiguousarray(
            np.array([idx for _, idx, _ in odoms], dtype=np.intp).T)  # (6, nb)
        self._odom_idx[self._odom_idx < 0] = zero

        def out(i):
            return zero if i < 0 else o_out + i

        bp = self._body_pitch
        so = self._seat_out_idx
        block = list(range(8)) + ([8, 9] if bp else [])
        gather = {
            'joint_states': list(self._joint_idx) + [o_out + i for i in range(
                self._gf.start, self._gf.stop)],
            'imu': [o_imu + k for k in block],
            'accel': [out(so[0]), out(so[1])] + ([out(so[2])] if bp else []),
            **{key: [o_odom + f * nb + b for f in range(11 if pitch else 6)]
               for b, (key, _, pitch) in enumerate(odoms)},
            'floor_imu': [o_fimu + k for k in block],
            'travel': [o_misc + 3, o_misc + 4, o_misc + 5],
            'actuator': [o_misc + 2],
            'road': [o_u + i for i in range(nr)] + [o_misc] + [o_u + nr + i for i in range(nr)]
            + [o_misc + 1],
            'clock': [],
        }
        assert list(gather) == list(self.FIELDS)
        for key, fields in self.FIELDS.items():
            assert len(gather[key]) == sum(k == 'd' for _, k in fields), key
        self._gather = np.array([i for g in gather.values() for i in g], dtype=np.intp)
        self._counts = [(key, len(g)) for key, g in gather.items()]

    def _numbers(self, stamp_ns: int, x, out, actuator_force: float,
                 accel_noise=(0.0, 0.0, 0.0), gyro_noise=(0.0, 0.0, 0.0), u=None,
                 distance: float = 0.0, speed: float = 0.0, floor_acc: float = 0.0,
                 pan_xy=(0.0, 0.0), floor_noise=(0.0,) * 6) -> tuple[tuple, np.ndarray]:
        """``(sec, nanosec)`` and every message's float fields (arguments of :meth:`values`)."""
        if self._src is None:
            self._plan()
        aux = np.array((distance, speed, actuator_force, floor_acc, pan_xy[0], pan_xy[1],
                        *accel_noise, *gyro_noise, *floor_noise), dtype=np.float64)
        d = np.empty(self._gather.size)
        _fill_numbers(self._src, np.asarray(x, dtype=np.float64),
                      np.asarray(out, dtype=np.float64),
                      self._no_inputs if u is None else np.asarray(u, dtype=np.float64), aux,
                      self._odom_idx, self._layout, self._gather, d)
        return split_stamp(stamp_ns), d

    def values(self, stamp_ns: int, x, out, actuator_force: float,
               accel_noise=(0.0, 0.0, 0.0), gyro_noise=(0.0, 0.0, 0.0), u=None,
               distance: float = 0.0, speed: float = 0.0, floor_acc: float = 0.0,
               pan_xy=(0.0, 0.0), floor_noise=(0.0,) * 6) -> dict[str, tuple]:
        """
        Return the changing numbers of every message (order of :attr:`FIELDS`).

        ``u`` is the input vector (road elevations and rates under the tyres, for
        road/elevation; zeros if not given), ``distance`` [m] and ``speed`` [m/s] the position
        along the road; ``floor_acc`` [m/s²] the seat mounting point's vertical acceleration
        (seat/floor_imu), ``pan_xy`` the pan's fore-aft and lateral accelerations [m/s²]
        (world axes; seat/imu with ``pan_axes``), ``floor_noise`` the floor Imu's accelerometer
        [m/s²] and gyro [rad/s] noise (6,).
        """
        st, d = self._numbers(stamp_ns, x, out, actuator_force, accel_noise, gyro_noise, u,
                              distance, speed, floor_acc, pan_xy, floor_noise)
        d = d.tolist()
        vals, i = {}, 0
        for key, n in self._counts:
            vals[key] = st + tuple(d[i:i + n])
            i += n
        return vals

    def fill(self, stamp_ns: int, x, out, actuator_force: float,
             accel_noise=(0.0, 0.0, 0.0), gyro_noise=(0.0, 0.0, 0.0), **road) -> dict[str, tuple]:
        """
        Fill every message object from a state ``x`` (2 nq,) and output vector ``out``.

        The slow, attribute-by-attribute path (tests compare :meth:`serialize` against it).
        """
        vals = self.values(stamp_ns, x, out, actuator_force, accel_noise, gyro_noise, **road)
        for attr, numbers in vals.items():
            msg = getattr(self, attr)
            for (path, _), v in zip(self.FIELDS[attr], numbers, strict=True):
                set_field(msg, path, v)
        return vals

    def serialize(self, stamp_ns: int, x, out, actuator_force: float,
                  accel_noise=(0.0, 0.0, 0.0), gyro_noise=(0.0, 0.0, 0.0),
                  **road) -> dict[str, bytes]:
        """Return the CDR bytes of every message (one :class:`CdrFrame`; no message objects)."""
        if self._frame is None:
            self._frame = CdrFrame({attr: CdrTemplate(getattr(self, attr), fields)
                                    for attr, fields in self.FIELDS.items()})
            self._stamps = np.empty(self._frame.sizes['i'], dtype=np.int64)
        st, d = self._numbers(stamp_ns, x, out, actuator_force, accel_noise, gyro_noise, **road)
        ints = self._stamps
        ints[0::2], ints[1::2] = st  # every message's only integers: (sec, nanosec)
        return self._frame.pack(d, ints)

    def serialize_ticks(self, seat_acc, floor_acc, seat_acc_x=None, seat_acc_y=None) -> bytes:
        """
        Return the CDR bytes of seat/accel_ticks: the accelerations of every tick of the period.

        Layout (row major): ``dim[0]`` = ``tick`` (n rows, oldest first; row i is at
        ``stamp - (n - 1 - i) dt``), ``dim[1]`` = ``seat_acc, floor_acc`` (2 columns) [m/s²],
        or with ``pan_axes`` ``seat_acc, floor_acc, seat_acc_x, seat_acc_y`` (4 columns: the
        pan's fore-aft and lateral accelerations, world axes, no gravity), named in its label.
        One template per number of ticks.
        """
        n = len(seat_acc)
        cols = (seat_acc, floor_acc) + ((seat_acc_x, seat_acc_y) if self.pan_axes else ())
        w = len(cols)
        t = self._ticks_templates.get(n)
        if t is None:
            label = 'seat_acc,floor_acc' + (',seat_acc_x,seat_acc_y' if self.pan_axes else '')
            m = self.ticks = Float64MultiArray(data=[0.0] * (w * n))
            m.layout.dim = [MultiArrayDimension(label='tick', size=n, stride=w * n),
                            MultiArrayDimension(label=label, size=w, stride=w)]
            t = CdrTemplate(m, [(f'data[{i}]', 'd') for i in range(w * n)])
            self._ticks_templates[n] = t
        data = np.empty(w * n)
        for k, c in enumerate(cols):
            data[k::w] = c
        return t.pack(data.tolist())


@njit(nrt=False)
def _fill_numbers(src, x, out, u, aux, odom_idx, lay, gather, d):
    """
    Fill the source vector of :meth:`MessageSet._plan` and gather the float fields into ``d``.

    ``aux``: distance, speed, actuator force, floor acceleration, the pan's a_x and a_y, the
    seat/imu accelerometer and gyro noise (3 + 3), the floor Imu's (6); ``lay``: the offsets
    of the outputs, inputs, misc, imu, floor imu and odometry blocks, the number of odometry
    rows, whether the floor body pitches, ``pan_axes``, the seat output indices (7).

    Every body's odometry: ``R = Ry(pitch) Rx(roll)``, its quaternion, the twist in the child
    frame ``R^T (0, 0, z')``, the angular velocity ``(roll', cos(roll) pitch', -sin(roll)
    pitch')``; seat/imu: REP 145 specific force in the floor body's frame, gravity included:
    ``R^T (0, 0, a + g)``, or with ``pan_axes`` ``R^T (a_x, a_y, a_z + g)``; seat/floor_imu
    the seat mounting point's ``R^T (0, 0, a_floor + g)``.
    """
    o_out, o_u, o_misc, o_imu, o_fimu, o_odom, nb = (lay[0], lay[1], lay[2], lay[3], lay[4],
                                                     lay[5], lay[6])
    bp, pan_axes = lay[7] != 0, lay[8] != 0
    nx = o_out - 1
    for i in range(nx):
        src[i] = x[i]
    src[nx] = 0.0
    for i in range(out.shape[0]):
        src[o_out + i] = out[i]
    for i in range(u.shape[0]):
        src[o_u + i] = u[i]
    seat_acc = out[lay[9]]
    src[o_misc] = aux[0]
    src[o_misc + 1] = aux[1]
    src[o_misc + 2] = aux[2]
    src[o_misc + 3] = out[lay[12]]
    src[o_misc + 4] = out[lay[13]]
    src[o_misc + 5] = out[lay[14]] + out[lay[15]]
    for b in range(nb):
        z, zd = src[odom_idx[0, b]], src[odom_idx[1, b]]
        roll, roll_dot = src[odom_idx[2, b]], src[odom_idx[3, b]]
        pitch, pitch_dot = src[odom_idx[4, b]], src[odom_idx[5, b]]
        sr, cr = math.sin(0.5 * roll), math.cos(0.5 * roll)
        sp2, cp2 = math.sin(0.5 * pitch), math.cos(0.5 * pitch)
        s, c = math.sin(roll), math.cos(roll)
        sp, cp = math.sin(pitch), math.cos(pitch)
        o = o_odom + b
        src[o] = z
        src[o + nb] = sr * cp2
        src[o + 2 * nb] = cr * cp2
        src[o + 3 * nb] = cp * s * zd
        src[o + 4 * nb] = cp * c * zd
        src[o + 5 * nb] = roll_dot
        src[o + 6 * nb] = cr * sp2
        src[o + 7 * nb] = -sr * sp2
        src[o + 8 * nb] = -sp * zd
        src[o + 9 * nb] = c * pitch_dot
        src[o + 10 * nb] = -s * pitch_dot
    # the floor body is the first odometry row
    roll_s, roll_s_dot = src[odom_idx[2, 0]], src[odom_idx[3, 0]]
    pitch_s, pitch_s_dot = src[odom_idx[4, 0]], src[odom_idx[5, 0]]
    f = seat_acc + GRAVITY
    s, c = math.sin(roll_s), math.cos(roll_s)
    sp, cp = math.sin(pitch_s), math.cos(pitch_s)
    qx, qw = src[o_odom + nb], src[o_odom + 2 * nb]
    qy, qz = src[o_odom + 6 * nb], src[o_odom + 7 * nb]
    if bp:
        w0, w1, w2 = roll_s_dot, c * pitch_s_dot, -s * pitch_s_dot
        a0, a1, a2 = -sp * f, cp * s * f, cp * c * f
    else:
        w0, w1, w2 = roll_s_dot, 0.0, 0.0
        a0, a1, a2 = 0.0, s * f, c * f
    if pan_axes:  # the pan's three axes
        a0, a1, a2 = tilt_compiled(aux[4], aux[5], seat_acc + GRAVITY, s, c, sp, cp)
    _imu_block(src, o_imu, qx, qw, qy, qz, w0, w1, w2, a0, a1, a2, aux, 6, 9)
    # the floor point (seat mounting point): no fore-aft or lateral motion of its own
    a0, a1, a2 = tilt_compiled(0.0, 0.0, aux[3] + GRAVITY, s, c, sp, cp)
    _imu_block(src, o_fimu, qx, qw, qy, qz, w0, w1, w2, a0, a1, a2, aux, 12, 15)
    for i in range(gather.shape[0]):
        d[i] = src[gather[i]]


@njit(inline='always')
def _imu_block(src, o, qx, qw, qy, qz, w0, w1, w2, a0, a1, a2, aux, an, gn):
    """One Imu's 10 numbers at ``src[o:]``: accelerometer noise ``aux[an:]``, gyro ``aux[gn:]``."""
    src[o] = qx
    src[o + 1] = qw
    src[o + 2] = w0 + aux[gn]
    src[o + 3] = w1 + aux[gn + 1]
    src[o + 4] = w2 + aux[gn + 2]
    src[o + 5] = a0 + aux[an]
    src[o + 6] = a1 + aux[an + 1]
    src[o + 7] = a2 + aux[an + 2]
    src[o + 8] = qy
    src[o + 9] = qz
