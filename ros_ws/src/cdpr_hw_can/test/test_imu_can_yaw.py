# Copyright 2026 The cdpr_schoenflies authors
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
"""IMU CAN frames, yaw from quaternions across +-pi, unwrapping and the Eq. (6) error."""

import contextlib
import math
import threading
import uuid

import can
from cdpr_hw_can import imu_can
from cdpr_hw_can import imu_readers
from cdpr_hw_can import imu_yaw
from cdpr_kinematics import geometry
import numpy as np
import pytest


def quaternion_from_euler(roll, pitch, yaw):
    """Return (w, x, y, z) for z-y-x Euler angles [rad]."""
    cr, sr = np.cos(roll / 2), np.sin(roll / 2)
    cp, sp = np.cos(pitch / 2), np.sin(pitch / 2)
    cy, sy = np.cos(yaw / 2), np.sin(yaw / 2)
    return np.stack([cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
                     cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy], axis=-1)


def test_yaw_from_quaternion_across_pi_and_tilt():
    rng = np.random.default_rng(5)
    yaw = np.concatenate([rng.uniform(-np.pi, np.pi, 200),
                          [np.pi - 1e-9, -np.pi + 1e-9, 0.0]])
    roll = rng.uniform(-0.3, 0.3, yaw.shape)
    pitch = rng.uniform(-0.3, 0.3, yaw.shape)
    q = quaternion_from_euler(roll, pitch, yaw)                # (w, x, y, z)
    w, x, y, z = np.moveaxis(q, -1, 0)
    got = geometry.yaw_from_quaternion(x, y, z, w)
    assert np.allclose(geometry.wrap_angle(got - yaw), 0.0, atol=1e-9)
    # q and -q are the same orientation; scale does not matter.
    assert np.allclose(geometry.wrap_angle(geometry.yaw_from_quaternion(
        -3.0 * x, -3.0 * y, -3.0 * z, -3.0 * w) - yaw), 0.0, atol=1e-9)
    # The sample reader's path: (w, x, y, z) fields, checked first.
    for k in (0, 100, len(yaw) - 3):
        got = imu_readers.yaw_of_sample({'quaternion': q[k]})
        assert got == pytest.approx(yaw[k], abs=1e-9)
    with pytest.raises(imu_yaw.ImuYawError, match='norm'):
        imu_readers.yaw_of_sample({'quaternion': np.zeros(4)})
    with pytest.raises(imu_yaw.ImuYawError, match='IMU quaternion'):
        imu_readers.yaw_of_sample({'quaternion': [1.0, np.nan, 0.0, 0.0]})
    with pytest.raises(imu_yaw.ImuYawError, match='shape'):
        imu_readers.yaw_of_sample({'quaternion': [1.0, 0.0, 0.0]})


def test_unwrap_follows_several_turns():
    truth = np.linspace(-1.0, 4.25 * np.pi * 1.5, 2000)      # > 3 turns
    unwrapper = imu_yaw.YawUnwrapper()
    out = [unwrapper.update(geometry.wrap_angle(a)) for a in truth]
    assert np.allclose(out, truth, atol=1e-9)
    with pytest.raises(imu_yaw.ImuYawError):
        unwrapper.update(float('nan'))


def test_end_effector_angle_error_against_eq6():
    params_module = pytest.importorskip('cdpr_kinematics.params',
                                        reason='model library not installed')
    params = params_module.load_robot_params()
    monitor = imu_yaw.EndEffectorAngleMonitor(params, mounting_offset=0.3)
    theta0 = params.theta20 - params.theta10
    # At the home configuration the IMU reads some arbitrary heading.
    heading = 2.9
    monitor.zero(geometry.wrap_angle(heading + 0.3), 0.0, theta0)
    rng = np.random.default_rng(9)
    t = np.linspace(0.0, 5.0, 500)
    psi = 0.4 * np.sin(2 * np.pi * t / 5.0)
    theta = theta0 + 0.5 * np.sin(2 * np.pi * t / 5.0)
    phi = psi + (params.eta - 0.5) * theta + (params.phi0 - params.theta10) \
        - params.eta * (params.theta20 - params.theta10)          # Eq. (6)
    error_true = np.radians(rng.uniform(-2.05, 2.81, t.shape))
    for k in range(t.size):
        yaw = geometry.wrap_angle(heading + 0.3 + (phi[k] - params.phi0) + error_true[k])
        sample = monitor.update(yaw, psi[k], theta[k])
        assert sample.desired == pytest.approx(phi[k], abs=1e-12)
        assert sample.error == pytest.approx(error_true[k], abs=1e-9)
    stats = monitor.stats
    assert stats.count == t.size
    assert stats.minimum == pytest.approx(error_true.min(), abs=1e-9)
    assert stats.maximum == pytest.approx(error_true.max(), abs=1e-9)
    assert stats.mean == pytest.approx(error_true.mean(), abs=1e-9)
    lo, hi, mean = stats.in_degrees()
    assert -2.05 <= lo < hi <= 2.81 and lo < mean < hi
    with pytest.raises(imu_yaw.ImuYawError):
        imu_yaw.EndEffectorAngleMonitor(params, sign=0.5)


def test_can_frames_int16_and_float32():
    q = quaternion_from_euler(0.05, -0.02, 2.0)
    decoder = imu_can.ImuCanDecoder(32, ['quaternion.w', 'quaternion.x', 'quaternion.y',
                                         'quaternion.z', 'euler.z', '', 'temperature'])
    fields = {'quaternion': q, 'euler': np.array([0.0, 0.0, 2.0]), 'temperature': 31.5}
    frames = decoder.encode(fields)
    assert [cob for cob, _ in frames] == [0x1A0, 0x2A0]
    assert frames[0][1] == np.rint(q * 10000).astype('<i2').tobytes()
    assert frames[1][1] == np.array([20000, 0, 3150, 0], dtype='<i2').tobytes()
    assert decoder.feed(*frames[0]) is None
    out = decoder.feed(*frames[1])
    assert np.allclose(out['quaternion'], q, atol=1e-4)
    assert out['euler'][2] == pytest.approx(2.0) and out['temperature'] == pytest.approx(31.5)
    assert decoder.feed(0x1A0, b'\x00' * 7) is None and decoder.malformed == 1
    assert decoder.feed(0x1A1, bytes(8)) is None          # other node: not ours
    wide = imu_can.ImuCanDecoder(32, ['euler.z', 'quaternion.w'], precision_bits=32)
    (frame,) = wide.encode({'euler': [0, 0, -3.1], 'quaternion': [0.5, 0, 0, 0]})
    assert frame == (0x1A0, np.array([-3.1, 0.5], dtype='<f4').tobytes())
    for bad, message in ((['euler'], 'component'), (['speed.x'], 'unknown'),
                         (['temperature.x'], 'scalar')):
        with pytest.raises(imu_can.ImuCanError, match=message):
            imu_can.ImuCanDecoder(32, bad)
    with pytest.raises(ValueError, match='1..127'):
        imu_can.ImuCanDecoder(200, ['euler.z'])


def test_can_reader_on_a_virtual_bus():
    channel = 'imu-' + uuid.uuid4().hex[:8]
    sensor = can.Bus(interface='virtual', channel=channel, receive_own_messages=False)
    listener_bus = can.Bus(interface='virtual', channel=channel, receive_own_messages=False)
    got, done = [], threading.Event()

    def callback(yaw):
        got.append(yaw)
        if len(got) == 3:
            done.set()

    reader = imu_readers.CanYawReader({'can_node_id': 32}, callback, bus=listener_bus)
    try:
        yaws = [3.1, -3.1, 0.2]
        for yaw in yaws:
            for cob, data in reader.decoder.encode({'quaternion':
                                                    quaternion_from_euler(0, 0, yaw)}):
                sensor.send(can.Message(arbitration_id=cob, data=data, is_extended_id=False))
        assert done.wait(5.0)
    finally:
        reader.close()
        sensor.shutdown()
        listener_bus.shutdown()
    assert np.allclose(geometry.wrap_angle(np.array(got) - yaws), 0.0, atol=3e-4)
    assert math.isclose(abs(got[0]), 3.1, abs_tol=3e-4)


def test_yaw_from_an_imu_message():
    from types import SimpleNamespace
    for yaw in (-3.0, 0.0, 1.0, 3.1):
        w, x, y, z = quaternion_from_euler(0.02, 0.01, yaw)
        msg = SimpleNamespace(orientation=SimpleNamespace(x=x, y=y, z=z, w=w))
        assert geometry.wrap_angle(imu_yaw.yaw_from_imu_message(msg) - yaw) == pytest.approx(
            0.0, abs=1e-9)


def test_a_ros_imu_message_without_a_valid_orientation_is_refused():
    from types import SimpleNamespace

    def message(w, x, y, z, covariance0=0.0):
        return SimpleNamespace(orientation=SimpleNamespace(x=x, y=y, z=z, w=w),
                               orientation_covariance=[covariance0] + [0.0] * 8)

    assert imu_yaw.yaw_from_imu_message(message(1.0, 0.0, 0.0, 0.0)) == 0.0
    for bad, text in ((message(0.0, 0.0, 0.0, 0.0), 'norm'),        # an all-zero Imu()
                      (message(2.0, 0.0, 0.0, 0.0), 'norm'),
                      (message(math.nan, 0.0, 0.0, 1.0), 'NaN'),
                      (message(1.0, 0.0, 0.0, 0.0, -1.0), 'without orientation')):
        with pytest.raises(imu_yaw.ImuYawError, match=text):
            imu_yaw.yaw_from_imu_message(bad)


@contextlib.contextmanager
def can_reader(mapping, precision_bits):
    """Yield (reader, yaws) of a CAN reader on a private virtual bus."""
    yaws = []
    bus = can.Bus(interface='virtual', channel='imu-' + uuid.uuid4().hex[:8],
                  receive_own_messages=False)
    reader = imu_readers.CanYawReader({'can_node_id': 32, 'can_mapping': mapping,
                                       'can_precision_bits': precision_bits},
                                      yaws.append, bus=bus)
    try:
        yield reader, yaws
    finally:
        reader.close()
        bus.shutdown()


@pytest.mark.parametrize('bad', [math.nan, math.inf, -math.inf, 4.0])
def test_can_euler_at_32_bit_refuses_implausible_yaw(bad):
    """Issue 12: a NaN or inf yaw reached the callbacks (CAN Euler at 32 bit)."""
    with can_reader(('euler.x', 'euler.y', 'euler.z'), 32) as (reader, yaws):
        for yaw in (bad, 1.25):
            for cob, data in reader.decoder.encode({'euler': [0.0, 0.0, yaw]}):
                reader.on_message(can.Message(arbitration_id=cob, data=data,
                                              is_extended_id=False))
    assert yaws == [pytest.approx(1.25, abs=1e-6)]
    assert reader.bad_samples == 1 and reader.implausible == 1


def test_can_yaw_only_mapping_checks_the_mapped_axis():
    """Roll and pitch are not sent: only the yaw is checked, and it must be finite."""
    with can_reader(('euler.z',), 32) as (reader, yaws):
        for yaw in (-2.5, math.nan):
            for cob, data in reader.decoder.encode({'euler': [0.0, 0.0, yaw]}):
                reader.on_frame(cob, data)
    assert yaws == [pytest.approx(-2.5, abs=1e-6)] and reader.implausible == 1
    with can_reader(('euler.x',), 32) as (reader, yaws):       # no yaw at all
        for cob, data in reader.decoder.encode({'euler': [0.5, 0.0, 0.0]}):
            reader.on_frame(cob, data)
    assert yaws == [] and reader.bad_samples == 1


def test_can_reader_ignores_extended_remote_and_error_frames():
    with can_reader(('euler.z', 'temperature'), 32) as (reader, yaws):
        ((cob, data),) = reader.decoder.encode({'euler': [0, 0, 0.5], 'temperature': 30.0})
        reader.on_message(can.Message(arbitration_id=cob, data=data, is_extended_id=True))
        reader.on_message(can.Message(arbitration_id=cob, is_remote_frame=True,
                                      is_extended_id=False))
        reader.on_message(can.Message(arbitration_id=cob, data=data, is_error_frame=True,
                                      is_extended_id=False))
        assert yaws == [] and reader.ignored_frames == 3
        reader.on_message(can.Message(arbitration_id=cob, data=data, is_extended_id=False))
    assert yaws == [pytest.approx(0.5, abs=1e-6)] and reader.ignored_frames == 3
