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
"""
Properties of the IMU inputs: LP-BUS bytes and the IMU's CAN frames.

Random bytes, cut in random pieces, and well-framed samples holding any float
(NaN, +-inf, out-of-range angles, quaternions off the unit sphere) go into the
LP-BUS yaw decoder; random CAN frames into the CAN yaw reader.  Properties: no
exception escapes, every yaw passed on is finite and in [-pi, pi], every valid
sample after garbage is still decoded, and an implausible sample is counted,
never passed on.
"""

import contextlib
import math
import struct
import uuid

import can
from cdpr_hw_can import imu_readers
from cdpr_hw_can import imu_yaw
from cdpr_hw_can import lpbus
from cdpr_kinematics import geometry
from hypothesis import given
from hypothesis import strategies as st
import numpy as np
import pytest
from strategies import non_finite

#: A flush after the garbage: longer than the longest payload, no start byte in it.
FLUSH = bytes(lpbus.MAX_PAYLOAD + 16)

any_float = st.one_of(st.floats(allow_nan=True, allow_infinity=True, width=32), non_finite)
angle = st.floats(-3.14159, 3.14159)


def quaternion_about_z(yaw):
    """Return (w, x, y, z) of a rotation by ``yaw`` [rad] about z."""
    return np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])


def lpbus_sample(count, fields, low_precision=False, sensor_id=1):
    """Return the bytes of one GET_SENSOR_DATA frame."""
    return lpbus.encode_frame(sensor_id, lpbus.CMD_GET_SENSOR_DATA,
                              lpbus.encode_sensor_data(count, fields, low_precision))


def raw_sample(values):
    """Return a GET_SENSOR_DATA frame of float32 quaternion + Euler angles, any bits."""
    payload = struct.pack('<I7f', 0, *values)
    return lpbus.encode_frame(1, lpbus.CMD_GET_SENSOR_DATA, payload)


def plausible(yaw):
    """Tell whether a yaw [rad] may be passed on."""
    return isinstance(yaw, float) and math.isfinite(yaw) and abs(yaw) <= math.pi + 1e-9


# -------------------------------------------------------------------- LP-BUS
@given(garbage=st.lists(st.one_of(
    st.binary(max_size=64),
    st.lists(any_float, min_size=7, max_size=7).map(raw_sample),       # any values, framed
    st.binary(max_size=40).map(lambda b: lpbus.encode_frame(1, lpbus.CMD_GET_SENSOR_DATA, b)),
    st.binary(max_size=12).map(lambda b: bytes([lpbus.START]) + b)), max_size=8),
    yaws=st.lists(angle, min_size=1, max_size=3), cut=st.integers(1, 97))
def test_lpbus_decoder_passes_on_only_plausible_yaws(garbage, yaws, cut):
    decoder = imu_readers.LpBusYawDecoder()
    stream = b''.join(garbage) + FLUSH + b''.join(
        lpbus_sample(k, {'quaternion': quaternion_about_z(yaw), 'euler': [0.0, 0.0, yaw]})
        for k, yaw in enumerate(yaws))
    out = []
    for start in range(0, len(stream), cut):            # serial reads of any size
        out += decoder.feed(stream[start:start + cut])
    assert all(plausible(yaw) for yaw in out)
    # The valid samples after the garbage are all there, last, in order.
    tail = out[len(out) - len(yaws):]
    assert len(out) >= len(yaws)
    assert np.allclose(geometry.wrap_angle(np.array(tail) - np.array(yaws, dtype=float)), 0.0,
                       atol=1e-5)


@given(euler=st.lists(any_float, min_size=3, max_size=3), degrees=st.booleans(),
       low_precision=st.booleans())
def test_lpbus_euler_only_is_checked_on_every_axis(euler, degrees, low_precision):
    """Issue 12: with Euler angles only, a NaN or inf yaw reached the callbacks."""
    decoder = imu_readers.LpBusYawDecoder(fields=('euler',), degrees=degrees,
                                          low_precision=low_precision)
    if low_precision:
        raw = np.nan_to_num(np.asarray(euler, dtype=float), posinf=3e4, neginf=-3e4)
        payload = struct.pack('<I3h', 0, *np.clip(np.rint(raw), -32768, 32767).astype(int))
    else:
        payload = struct.pack('<I3f', 0, *euler)
    out = decoder.feed(lpbus.encode_frame(1, lpbus.CMD_GET_SENSOR_DATA, payload))
    assert all(plausible(yaw) for yaw in out)
    assert len(out) + decoder.implausible == 1


@given(q=st.lists(st.one_of(any_float, st.floats(-1.5, 1.5)), min_size=4, max_size=4))
def test_quaternions_off_the_unit_sphere_never_pass(q):
    decoder = imu_readers.LpBusYawDecoder(fields=('quaternion',))
    out = decoder.feed(lpbus.encode_frame(1, lpbus.CMD_GET_SENSOR_DATA,
                                          struct.pack('<I4f', 0, *q)))
    q32 = np.array(q, dtype=np.float32).astype(float)
    with np.errstate(all='ignore'):
        unit = bool(np.isfinite(q32).all() and abs(np.linalg.norm(q32) - 1.0)
                    <= imu_yaw.QUATERNION_NORM_TOLERANCE)
    assert len(out) == (1 if unit else 0) and decoder.implausible == (0 if unit else 1)
    assert all(plausible(yaw) for yaw in out)


@given(data=st.binary(max_size=600), cut=st.integers(1, 64))
def test_lpbus_parser_never_raises_on_random_bytes(data, cut):
    parser = lpbus.LpBusParser()
    frames = []
    for start in range(0, len(data), cut):
        frames += parser.feed(data[start:start + cut])
    for frame in frames:
        assert len(frame.payload) <= lpbus.MAX_PAYLOAD
    good = lpbus.encode_frame(3, lpbus.CMD_GET_SENSOR_DATA, b'\x01\x02')
    frames = parser.feed(FLUSH + good)
    assert frames and frames[-1] == lpbus.LpBusFrame(3, lpbus.CMD_GET_SENSOR_DATA, b'\x01\x02')


# ----------------------------------------------------------------------- CAN
@contextlib.contextmanager
def can_reader(mapping, precision_bits):
    """Yield (reader, yaws) of a CAN yaw reader on a private virtual bus."""
    yaws = []
    bus = can.Bus(interface='virtual', channel='imu-props-' + uuid.uuid4().hex[:8],
                  receive_own_messages=False)
    reader = imu_readers.CanYawReader({'can_node_id': 32, 'can_mapping': mapping,
                                       'can_precision_bits': precision_bits},
                                      yaws.append, bus=bus)
    try:
        yield reader, yaws
    finally:
        reader.close()
        bus.shutdown()


MAPPINGS = {
    16: ('quaternion.w', 'quaternion.x', 'quaternion.y', 'quaternion.z',
         'euler.x', 'euler.y', 'euler.z', ''),
    32: ('euler.x', 'euler.y', 'euler.z', ''),
}


@pytest.fixture(scope='module', params=[16, 32])
def reader(request):
    """Return (reader, yaws): one reader per precision for the whole module."""
    with can_reader(MAPPINGS[request.param], request.param) as pair:
        yield pair


@st.composite
def imu_frames(draw):
    """Any CAN frame, often with one of the IMU's COB-IDs (0x1A0, 0x2A0, ...)."""
    extended = draw(st.booleans())
    arbitration_id = draw(st.one_of(st.sampled_from([0x1A0, 0x2A0, 0x3A0, 0x4A0, 0x1A1]),
                                    st.integers(0, 0x1FFFFFFF if extended else 0x7FF)))
    data = draw(st.one_of(st.binary(max_size=8),
                          st.lists(any_float, min_size=2, max_size=2).map(
                              lambda v: struct.pack('<2f', *v))))
    flag = draw(st.sampled_from(('data', 'data', 'remote', 'error')))
    return can.Message(arbitration_id=arbitration_id, data=data, is_extended_id=extended,
                       is_remote_frame=flag == 'remote', is_error_frame=flag == 'error',
                       dlc=len(data), check=False)


@given(garbage=st.lists(imu_frames(), max_size=30), yaw=angle)
def test_can_reader_passes_on_only_plausible_yaws(reader, garbage, yaw):
    reader, yaws = reader
    yaws.clear()
    for msg in garbage:
        reader.on_message(msg)
    assert all(plausible(value) for value in yaws)
    yaws.clear()
    # A complete valid sample after the garbage is decoded.
    fields = {'quaternion': quaternion_about_z(yaw), 'euler': [0.0, 0.0, yaw]}
    for cob, data in reader.decoder.encode(fields):
        reader.on_message(can.Message(arbitration_id=cob, data=data, is_extended_id=False))
    assert len(yaws) == 1 and plausible(yaws[0])
    assert abs(geometry.wrap_angle(yaws[0] - yaw)) < 2e-4


@given(garbage=st.lists(imu_frames().filter(lambda m: not m.is_error_frame), max_size=20))
def test_extended_frames_never_reach_the_imu_decoder(reader, garbage):
    reader, yaws = reader
    before = ({k: v.copy() for k, v in reader.decoder.values.items()},
              list(reader.decoder._received), reader.decoder.malformed, reader.bad_samples)
    ignored = reader.ignored_frames
    count = len(yaws)
    extended = [m for m in garbage if m.is_extended_id]
    for msg in extended:
        reader.on_message(msg)
    after = ({k: v.copy() for k, v in reader.decoder.values.items()},
             list(reader.decoder._received), reader.decoder.malformed, reader.bad_samples)
    assert len(yaws) == count and reader.ignored_frames == ignored + len(extended)
    assert np.array_equal(np.concatenate(list(before[0].values())),
                          np.concatenate(list(after[0].values())), equal_nan=True)
    assert before[1:] == after[1:]


@pytest.mark.parametrize('bad', [math.nan, math.inf, -math.inf, 1e9])
def test_can_euler_32_bit_non_finite_yaw_is_refused(bad):
    """Issue 12: a NaN or inf yaw reached the callbacks (CAN Euler at 32 bit)."""
    with can_reader(('euler.x', 'euler.y', 'euler.z', ''), 32) as (reader, yaws):
        for cob, data in reader.decoder.encode({'euler': [0.0, 0.0, bad]}):
            reader.on_message(can.Message(arbitration_id=cob, data=data, is_extended_id=False))
        assert yaws == [] and reader.implausible == 1


@pytest.mark.parametrize('value', [math.nan, math.inf, -math.inf, 7.0])
def test_lpbus_euler_only_non_finite_yaw_is_refused(value):
    """Issue 12: LP-BUS with Euler angles only passed a NaN / inf yaw on."""
    decoder = imu_readers.LpBusYawDecoder(fields=('euler',))
    out = decoder.feed(lpbus_sample(0, {'euler': [0.0, 0.0, value]}))
    assert out == [] and decoder.implausible == 1


def test_orientation_check_names_the_field():
    with pytest.raises(imu_yaw.ImuYawError, match='quaternion norm'):
        imu_yaw.check_orientation({'quaternion': [0.5, 0.0, 0.0, 0.0]})
    with pytest.raises(imu_yaw.ImuYawError, match='Euler'):
        imu_yaw.check_orientation({'euler': [0.0, 0.0, math.nan]})
