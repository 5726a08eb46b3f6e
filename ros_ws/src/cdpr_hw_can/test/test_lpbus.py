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
"""LP-BUS frame parser and GET_SENSOR_DATA decoder of the LPMS-IG1."""

from cdpr_hw_can import imu_readers
from cdpr_hw_can import lpbus
import numpy as np
import pytest


def quaternion_about_z(angle):
    """Return (w, x, y, z) of a rotation by ``angle`` [rad] about z."""
    return np.array([np.cos(angle / 2), 0.0, 0.0, np.sin(angle / 2)])


def sample_frame(count, yaw, low_precision=False, sensor_id=1):
    """Return an LP-BUS data frame with quaternion and Euler angles of a yaw."""
    fields = {'quaternion': quaternion_about_z(yaw), 'euler': np.array([0.0, 0.0, yaw])}
    return lpbus.encode_frame(sensor_id, lpbus.CMD_GET_SENSOR_DATA,
                              lpbus.encode_sensor_data(count, fields, low_precision))


def test_frame_bytes_and_checksum():
    frame = lpbus.encode_frame(1, 9, b'\x01\x02')
    # 3A | 01 00 | 09 00 | 02 00 | 01 02 | sum = 1 + 9 + 2 + 1 + 2 = 15 | 0D 0A
    assert frame == bytes([0x3A, 0x01, 0x00, 0x09, 0x00, 0x02, 0x00, 0x01, 0x02,
                           0x0F, 0x00, 0x0D, 0x0A])
    parser = lpbus.LpBusParser()
    assert parser.feed(frame) == [lpbus.LpBusFrame(1, 9, b'\x01\x02')]


def test_split_and_concatenated_reads():
    rng = np.random.default_rng(11)
    yaws = rng.uniform(-np.pi, np.pi, 20)
    stream = b''.join(sample_frame(k, y) for k, y in enumerate(yaws))
    parser = lpbus.LpBusParser()
    frames = []
    position = 0
    while position < len(stream):
        size = int(rng.integers(1, 40))
        frames += parser.feed(stream[position:position + size])
        position += size
    assert len(frames) == 20 and parser.garbage_bytes == 0
    mask = lpbus.mask_for(['quaternion', 'euler'])
    for k, (frame, yaw) in enumerate(zip(frames, yaws)):
        data = lpbus.decode_sensor_data(frame.payload, mask)
        assert data.frame_count == k and data.timestamp == pytest.approx(k / 500.0)
        quaternion = {'quaternion': data.fields['quaternion']}
        assert imu_readers.yaw_of_sample(quaternion) == pytest.approx(yaw, abs=1e-6)
        assert data.fields['euler'][2] == pytest.approx(yaw, abs=1e-6)


def test_bad_checksum_garbage_and_wrong_lengths_are_skipped():
    good = sample_frame(1, 0.5)
    bad_sum = bytearray(sample_frame(2, 0.6))
    bad_sum[-3] ^= 0xFF
    bad_end = bytearray(sample_frame(3, 0.7))
    bad_end[-1] = 0x00
    huge = bytes([0x3A, 1, 0, 9, 0, 0xFF, 0xFF])      # length 65535 > MAX_PAYLOAD
    stream = b'\x00\x3A\x99garbage' + good + bytes(bad_sum) + huge + bytes(bad_end) + good
    parser = lpbus.LpBusParser()
    frames = parser.feed(stream)
    assert len(frames) == 2 and frames[0] == frames[1]
    assert parser.bad_checksum >= 1 and parser.bad_length >= 1 and parser.bad_end >= 1
    assert parser.garbage_bytes > 0
    # Payload length against the transmit mask.
    mask = lpbus.mask_for(['quaternion'])
    with pytest.raises(lpbus.LpBusError, match='needs 20'):
        lpbus.decode_sensor_data(frames[0].payload, mask)
    with pytest.raises(lpbus.LpBusError, match='unknown LP-BUS field'):
        lpbus.mask_for(['quaternions'])


def test_int16_and_degree_outputs():
    yaw = -2.5
    frame = sample_frame(5, yaw, low_precision=True)
    (parsed,) = lpbus.LpBusParser().feed(frame)
    mask = lpbus.mask_for(['quaternion', 'euler'])
    assert len(parsed.payload) == lpbus.payload_size(mask, low_precision=True) == 4 + 14
    data = lpbus.decode_sensor_data(parsed.payload, mask, low_precision=True)
    assert data.fields['euler'][2] == pytest.approx(yaw, abs=1e-4)        # 1e-4 rad steps
    quaternion = {'quaternion': data.fields['quaternion']}
    assert imu_readers.yaw_of_sample(quaternion) == pytest.approx(yaw, abs=3e-4)
    # Degree output, int16 in 0.01 deg.
    payload = bytes(4) + np.array([0, 0, int(round(np.degrees(yaw) * 100))],
                                  dtype='<i2').tobytes()
    data = lpbus.decode_sensor_data(payload, lpbus.mask_for(['euler']), True, degrees=True)
    assert data.fields['euler'][2] == pytest.approx(yaw, abs=2e-4)


def test_yaw_decoder_filters_commands_and_sensor_ids():
    decoder = imu_readers.LpBusYawDecoder(sensor_id=1)
    stream = (sample_frame(1, 0.3) + lpbus.encode_frame(1, 0, b'')
              + sample_frame(2, 0.4, sensor_id=2)
              + lpbus.encode_frame(1, 9, b'\x00' * 7))
    assert decoder.feed(stream) == [pytest.approx(0.3, abs=1e-6)]
    assert decoder.bad_payloads == 1


class FakeSerial:
    """A pyserial stand-in returning scripted chunks."""

    def __init__(self, chunks):
        """Hold the chunks to return."""
        self.chunks = list(chunks)
        self.closed = False
        self.in_waiting = 0

    def read(self, size):
        """Return the next chunk (or nothing after a short wait)."""
        if self.chunks:
            return self.chunks.pop(0)
        import time
        time.sleep(0.005)
        return b''

    def close(self):
        """Mark closed."""
        self.closed = True


def test_serial_reader_thread_calls_back():
    import threading
    frames = [sample_frame(k, 0.1 * k) for k in range(5)]
    chunks = [b''.join(frames)[i:i + 7] for i in range(0, len(b''.join(frames)), 7)]
    port = FakeSerial(chunks)
    got, done = [], threading.Event()

    def callback(yaw):
        got.append(yaw)
        if len(got) == 5:
            done.set()

    reader = imu_readers.SerialYawReader({'serial_port': 'x'}, callback,
                                         serial_factory=lambda *a, **k: port)
    assert done.wait(5.0)
    reader.close()
    assert port.closed
    assert np.allclose(got, 0.1 * np.arange(5), atol=1e-6)


def euler_frame(count, euler, low_precision=False):
    """Return an LP-BUS data frame with Euler angles only."""
    return lpbus.encode_frame(1, lpbus.CMD_GET_SENSOR_DATA, lpbus.encode_sensor_data(
        count, {'euler': np.asarray(euler, dtype=float)}, low_precision))


@pytest.mark.parametrize('bad', [np.nan, np.inf, -np.inf, 10.0, -3.2])
@pytest.mark.parametrize('axis', [0, 1, 2])
def test_euler_only_refuses_implausible_angles(bad, axis):
    """Issue 12: a NaN or inf yaw reached the callbacks with Euler angles only."""
    decoder = imu_readers.LpBusYawDecoder(fields=('euler',))
    euler = [0.1, -0.2, 0.5]
    euler[axis] = bad
    yaws = decoder.feed(euler_frame(1, euler) + euler_frame(2, [0.0, 0.0, -0.7]))
    assert yaws == [pytest.approx(-0.7, abs=1e-6)]
    assert decoder.bad_payloads == 1 and decoder.implausible == 1


@pytest.mark.parametrize('quaternion', [[2.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0],
                                        [np.nan, 0.0, 0.0, 1.0], [0.9, 0.0, 0.0, 0.0]])
def test_quaternions_off_the_unit_sphere_are_refused(quaternion):
    decoder = imu_readers.LpBusYawDecoder(fields=('quaternion',))
    good = quaternion_about_z(0.25)
    stream = b''.join(lpbus.encode_frame(1, lpbus.CMD_GET_SENSOR_DATA,
                                         lpbus.encode_sensor_data(k, {'quaternion': q}))
                      for k, q in enumerate((quaternion, good)))
    assert decoder.feed(stream) == [pytest.approx(0.25, abs=1e-6)]
    assert decoder.implausible == 1


def test_a_good_quaternion_with_a_bad_euler_field_is_refused():
    decoder = imu_readers.LpBusYawDecoder()
    payload = lpbus.encode_sensor_data(1, {'quaternion': quaternion_about_z(0.1),
                                           'euler': [0.0, np.nan, 0.1]})
    assert decoder.feed(lpbus.encode_frame(1, lpbus.CMD_GET_SENSOR_DATA, payload)) == []
    assert decoder.implausible == 1


def test_low_precision_limits_are_accepted():
    """int16 Euler output at +-pi (raw +-31416) is plausible."""
    decoder = imu_readers.LpBusYawDecoder(fields=('euler',), low_precision=True)
    yaws = decoder.feed(euler_frame(1, [np.pi, -np.pi / 2, -np.pi], low_precision=True))
    assert len(yaws) == 1 and abs(abs(yaws[0]) - np.pi) < 1e-3 and decoder.implausible == 0
