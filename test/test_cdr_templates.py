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

"""CDR templates give exactly the messages an attribute-by-attribute fill gives."""

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from truckseat_ros.bag.cdr import trim_cdr
from truckseat_ros.core import PAPER_INITIAL_STATE, Params
from truckseat_ros.core.engine import SimEngine
from truckseat_ros.ros.cdr_templates import CdrTemplate, type_name
from truckseat_ros.ros.messages import MessageSet

FRAMES = {'world': 'odom', 'body': 'body', 'axle': 'axle', 'seat': 'seat'}


@pytest.mark.parametrize('seed', [0, 1, 2])
def test_templates_serialize_exactly_the_filled_messages(seed):
    rng = np.random.default_rng(seed)
    engine = SimEngine(Params(), 'nonlinear', 1_000_000, PAPER_INITIAL_STATE)
    ms = MessageSet(FRAMES, accel_var=0.01, gyro_var=0.001)
    for _ in range(5):
        s = engine.advance(int(rng.integers(1, 50)))
        an, gn = rng.normal(size=3), rng.normal(size=3)
        force = float(rng.normal() * 100)
        stamp = int(rng.integers(0, 10 ** 15))
        data = ms.serialize(stamp, s.x, s.outputs, force, an, gn)
        ms.fill(stamp, s.x, s.outputs, force, an, gn)
        for attr, raw in data.items():
            ref = getattr(ms, attr)
            got = deserialize_message(raw, type(ref))
            assert got == ref, attr
            # canonical CDR: rclpy's bytes re-encoded by rosbags (exact length, zero padding)
            assert raw == trim_cdr(serialize_message(ref), type_name(type(ref))), attr


def test_ticks_template():
    ms = MessageSet(FRAMES)
    seat, floor = np.arange(10.0), -np.arange(10.0) - 0.5
    got = deserialize_message(ms.serialize_ticks(seat, floor), Float64MultiArray)
    np.testing.assert_array_equal(np.asarray(got.data).reshape(-1, 2), np.c_[seat, floor])
    assert [d.label for d in got.layout.dim] == ['tick', 'seat_acc,floor_acc']


def test_template_refuses_fields_it_cannot_place():
    m = JointState()
    m.name = ['a']
    m.position = [0.0]
    with pytest.raises(ValueError, match='bad field path'):
        CdrTemplate(m, [('position[x]', 'd')])
    with pytest.raises(IndexError):
        CdrTemplate(m, [('velocity[0]', 'd')])  # an empty array has no element to place


def test_the_frame_packs_what_each_template_packs():
    """CdrFrame: every message of a frame equals its own template's pack, bit for bit."""
    from geometry_msgs.msg import WrenchStamped
    from nav_msgs.msg import Odometry
    from truckseat_ros.ros.cdr_templates import CdrFrame

    rng = np.random.default_rng(3)
    odom = [('header.stamp.sec', 'i'), ('header.stamp.nanosec', 'I'),
            ('pose.pose.position.z', 'd'), ('twist.twist.angular.x', 'd')]
    ts = {'j': CdrTemplate(JointState(name=['a', 'b', 'c'], position=[0.0] * 3),
                           [('header.stamp.nanosec', 'I'), ('position[2]', 'd'),
                            ('position[0]', 'd')]),
          'w': CdrTemplate(WrenchStamped(), [('header.stamp.sec', 'i'), ('wrench.force.z', 'd'),
                                             ('wrench.torque.x', 'd')]),
          'o': CdrTemplate(Odometry(child_frame_id='cab'), odom)}
    frame = CdrFrame(ts)
    for _ in range(3):
        d = rng.normal(size=frame.sizes['d']) * 1e3
        ints = np.array([int(rng.integers(0, 2 ** 32)), int(rng.integers(-2 ** 31, 2 ** 31)),
                         int(rng.integers(-2 ** 31, 2 ** 31)), int(rng.integers(0, 2 ** 32))])
        got = frame.pack(d, ints)
        assert list(got) == list(ts)
        assert got['j'] == ts['j'].pack((int(ints[0]), d[0], d[1]))
        assert got['w'] == ts['w'].pack((int(ints[1]), d[2], d[3]))
        assert got['o'] == ts['o'].pack((int(ints[2]), int(ints[3]), d[4], d[5]))


def test_the_trucks_messages_against_rotations():
    """tractor_semitrailer: template bytes = filled messages; odometry = scipy's rotations."""
    from scipy.spatial.transform import Rotation
    from truckseat_ros.core.vehicle import load_vehicle

    v = load_vehicle('tractor_semitrailer')
    rng = np.random.default_rng(5)
    x0 = rng.normal(size=len(v.state_names)) * 0.05
    engine = SimEngine(None, 'nonlinear', 1_000_000, x0, vehicle=v, pan_axes=True)
    ms = MessageSet(FRAMES, vehicle=v, pan_axes=True)
    s = engine.advance(10)
    road = {'u': s.u, 'distance': 12.5, 'speed': 25.0, 'floor_acc': float(s.floor_acc[-1]),
            'pan_xy': (s.seat_acc_x[-1], s.seat_acc_y[-1])}
    data = ms.serialize(s.stamp_ns, s.x, s.outputs, 10.0, **road)
    ms.fill(s.stamp_ns, s.x, s.outputs, 10.0, **road)
    assert set(data) >= {'joint_states', 'imu', 'floor_imu', 'road'} | set(
        ms.BODY_ODOMS.values())
    for attr, raw in data.items():
        ref = getattr(ms, attr)
        assert deserialize_message(raw, type(ref)) == ref, attr
    x = dict(zip(v.state_names, s.x))
    for key in ms.BODY_ODOMS.values():
        body = key[:-len('_odom')]
        m = deserialize_message(data[key], type(getattr(ms, key)))
        roll, pitch = x.get(f'{body}_roll', 0.0), x.get(f'{body}_pitch', 0.0)
        rd, pd, zd = (x.get(f'{body}_{q}_dot', 0.0) for q in ('roll', 'pitch', 'z'))
        rot = Rotation.from_euler('xy', [roll, pitch])  # extrinsic: Ry(pitch) Rx(roll)
        q = m.pose.pose.orientation
        np.testing.assert_allclose([q.x, q.y, q.z, q.w], rot.as_quat(), atol=1e-15)
        t = m.twist.twist
        np.testing.assert_allclose([t.linear.x, t.linear.y, t.linear.z],
                                   rot.inv().apply([0.0, 0.0, zd]), atol=1e-15)
        omega = Rotation.from_euler('x', roll).inv().apply([0.0, pd, 0.0]) + [rd, 0.0, 0.0]
        np.testing.assert_allclose([t.angular.x, t.angular.y, t.angular.z], omega, atol=1e-15)
        assert m.pose.pose.position.z == x[f'{body}_z']


def test_docstring_examples_run():
    """The CdrTemplate and CdrFrame examples are real."""
    import doctest

    from truckseat_ros.ros import cdr_templates

    assert doctest.testmod(cdr_templates).failed == 0
