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
"""One way to open an IMU reader, and protocol modules that do not import the readers."""

import subprocess
import sys

from cdpr_hw_can import imu_readers
import pytest


@pytest.mark.parametrize('module', ['cdpr_hw_can.lpbus', 'cdpr_hw_can.imu_can'])
def test_protocol_modules_do_not_import_the_readers(module):
    code = 'import sys, %s; print("cdpr_hw_can.imu_readers" in sys.modules)' % module
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == 'False'


def test_open_yaw_reader_knows_the_sources():
    assert imu_readers.READERS == {'lpbus': imu_readers.SerialYawReader,
                                   'can': imu_readers.CanYawReader}
    with pytest.raises(ValueError, match="unknown IMU source 'usb'"):
        imu_readers.open_yaw_reader('usb', {}, lambda yaw: None)
