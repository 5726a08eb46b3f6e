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
Reader threads of the LPMS-IG1: serial LP-BUS and CAN, calling back with yaw samples.

Each reader decodes samples with :mod:`cdpr_hw_can.lpbus` or
:mod:`cdpr_hw_can.imu_can` and calls ``callback(yaw)`` [rad, in [-pi, pi)] from
its own thread; bad frames are counted, never raised.  Every sample passes
:func:`cdpr_hw_can.imu_yaw.check_orientation` first: a non-finite or
out-of-range quaternion or Euler angle is counted (``implausible``), never
passed on.  The CAN reader takes 11-bit data frames only: extended, remote and
error frames are counted in ``ignored_frames``.  The IMU listener node
opens them through :func:`open_yaw_reader`; the protocol modules do not import
this one (no import cycle).
"""

import threading

from cdpr_hw_can import imu_can
from cdpr_hw_can import imu_yaw
from cdpr_hw_can import lpbus
from cdpr_kinematics import geometry
from cdpr_kinematics import validation

#: Defaults of the reader options (the node may pass a subset).
DEFAULT_OPTIONS = {
    'serial_port': '/dev/ttyUSB0', 'baudrate': 921600, 'lpbus_sensor_id': None,
    'lpbus_fields': ('quaternion', 'euler'), 'lpbus_low_precision': False,
    'lpbus_degrees': False, 'can_interface': 'socketcan', 'can_channel': 'can3',
    'can_node_id': 32, 'can_precision_bits': 16,
    'can_mapping': ('quaternion.w', 'quaternion.x', 'quaternion.y', 'quaternion.z'),
}


def yaw_of_sample(fields, mapped=None):
    """
    Return the yaw [rad] of decoded IMU fields: from the quaternion, else Euler z.

    ``mapped``: the components the sensor sends (see
    :func:`cdpr_hw_can.imu_yaw.check_orientation`); the yaw returned is always finite.

    Raises
    ------
    imu_yaw.ImuYawError
        An implausible orientation (:func:`cdpr_hw_can.imu_yaw.check_orientation`),
        or no finite yaw in it.
    lpbus.LpBusError
        Neither a quaternion nor Euler angles in the sample.

    """
    imu_yaw.check_orientation(fields, mapped)
    if 'quaternion' in fields:
        w, x, y, z = fields['quaternion']                  # LP-BUS / CAN order
        yaw = geometry.yaw_from_quaternion(x, y, z, w)
    elif 'euler' in fields:
        yaw = geometry.wrap_angle(float(fields['euler'][2]))
    else:
        raise lpbus.LpBusError('IMU sample has neither quaternion nor Euler angles: '
                               'enable one')
    return validation.real('IMU yaw', yaw, error=imu_yaw.ImuYawError)


class LpBusYawDecoder:
    """Bytes from the serial port -> yaw samples (parser + GET_SENSOR_DATA decoder)."""

    def __init__(self, fields=('quaternion', 'euler'), low_precision=False, degrees=False,
                 sensor_id=None):
        """Decode the transmit-data ``fields`` (see :data:`lpbus.FIELDS`)."""
        self.mask = lpbus.mask_for(fields)
        self.low_precision = bool(low_precision)
        self.degrees = bool(degrees)
        self.sensor_id = sensor_id
        self.parser = lpbus.LpBusParser()
        self.bad_payloads = 0       # payloads not matching the fields, or implausible
        self.implausible = 0        # of which: orientation refused (non-finite, range)
        self.last = None

    def feed(self, data):
        """Return the list of yaw samples [rad] in ``data`` (bytes in any pieces)."""
        out = []
        for frame in self.parser.feed(data):
            if frame.command != lpbus.CMD_GET_SENSOR_DATA:
                continue
            if self.sensor_id is not None and frame.sensor_id != self.sensor_id:
                continue
            try:
                sample = lpbus.decode_sensor_data(frame.payload, self.mask,
                                                  self.low_precision, self.degrees)
                out.append(yaw_of_sample(sample.fields))
                self.last = sample
            except imu_yaw.ImuYawError:
                self.bad_payloads += 1
                self.implausible += 1
            except lpbus.LpBusError:
                self.bad_payloads += 1
        return out


class SerialYawReader:
    """LP-BUS over a serial port (pyserial), on a daemon thread."""

    def __init__(self, options, callback, serial_factory=None):
        """Open the port and start reading; ``callback(yaw)`` per sample."""
        options = {**DEFAULT_OPTIONS, **dict(options)}
        if serial_factory is None:
            import serial
            serial_factory = serial.Serial
        self.decoder = LpBusYawDecoder(options['lpbus_fields'], options['lpbus_low_precision'],
                                       options['lpbus_degrees'], options['lpbus_sensor_id'])
        self._port = serial_factory(options['serial_port'], options['baudrate'], timeout=0.05)
        self._callback = callback
        self._running = True
        self.errors = 0
        self._thread = threading.Thread(target=self._run, name='lpbus-reader', daemon=True)
        self._thread.start()

    def _run(self):
        while self._running:
            try:
                data = self._port.read(max(1, getattr(self._port, 'in_waiting', 0)))
            except OSError:
                self.errors += 1
                if not self._running:
                    break
                continue
            for yaw in self.decoder.feed(data):
                self._callback(yaw)

    def close(self):
        """Stop the thread and close the port."""
        self._running = False
        self._thread.join(timeout=1.0)
        self._port.close()


class CanYawReader:
    """The IMU's CANopen-style TPDOs on a python-can bus, through a notifier thread."""

    def __init__(self, options, callback, bus=None):
        """Open the bus (unless given) and start; ``callback(yaw)`` per complete sample."""
        import can
        options = {**DEFAULT_OPTIONS, **dict(options)}
        self.decoder = imu_can.ImuCanDecoder(options['can_node_id'], options['can_mapping'],
                                             options['can_precision_bits'])
        self._own_bus = bus is None
        self.bus = bus if bus is not None else can.Bus(interface=options['can_interface'],
                                                       channel=options['can_channel'])
        self._callback = callback
        self.bad_samples = 0        # complete samples refused
        self.implausible = 0        # of which: orientation refused (non-finite, range)
        self.ignored_frames = 0     # extended, remote and error frames
        reader = self

        class _Listener(can.Listener):

            def on_message_received(self, msg):
                reader.on_message(msg)

        self._notifier = can.Notifier(self.bus, [_Listener()], timeout=0.05)

    def on_message(self, msg):
        """Decode one python-can message: 11-bit data frames only (module docstring)."""
        if msg.is_extended_id or msg.is_remote_frame or msg.is_error_frame:
            self.ignored_frames += 1
            return
        self.on_frame(msg.arbitration_id, msg.data)

    def on_frame(self, arbitration_id, data):
        """Decode the data of one 11-bit data frame; call back when a sample completes."""
        fields = self.decoder.feed(arbitration_id, data)
        if fields is None:
            return
        try:
            yaw = yaw_of_sample(fields, self.decoder.mapped)
        except imu_yaw.ImuYawError:
            self.bad_samples += 1
            self.implausible += 1
            return
        except lpbus.LpBusError:
            self.bad_samples += 1
            return
        self._callback(yaw)

    def close(self):
        """Stop the notifier; close the bus if this reader opened it."""
        self._notifier.stop(timeout=1.0)
        if self._own_bus:
            self.bus.shutdown()


#: Reader class of each IMU source (the ``source`` parameter of the IMU listener).
READERS = {'lpbus': SerialYawReader, 'can': CanYawReader}


def open_yaw_reader(source, options, callback):
    """
    Open the reader thread of an IMU source.

    Parameters
    ----------
    source : str
        ``'lpbus'`` (serial LP-BUS, :class:`SerialYawReader`) or ``'can'``
        (:class:`CanYawReader`).
    options : dict
        Reader options (a subset of the defaults above).
    callback : callable
        ``callback(yaw)`` with yaw [rad], from the reader's thread.

    Raises
    ------
    ValueError
        Unknown source.
    ImportError, OSError
        No pyserial, no port, no CAN bus.

    """
    try:
        reader = READERS[source]
    except KeyError:
        raise ValueError('unknown IMU source %r; known: %s' % (source, sorted(READERS))) from None
    return reader(options, callback)
