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
CiA 301 / CiA 402 object indices, COB-ID bases and protocol specifiers.

Every number the bridge and the simulated drive put on the wire is named here,
with the object's name from the standards beside it.  COB-IDs are written as
base + node id (predefined connection set, CiA 301 §7.3.5).
"""

# --- CiA 301 predefined connection set: COB-ID bases (11-bit identifiers) ---
COB_NMT = 0x000          # NMT module control (node id 0 = all nodes)
COB_SYNC = 0x080         # SYNC
COB_EMCY = 0x080         # EMCY, + node id (1..127)
COB_TPDO1 = 0x180        # TPDO1, + node id (drive -> master)
COB_RPDO1 = 0x200        # RPDO1, + node id (master -> drive)
COB_TPDO2 = 0x280
COB_RPDO2 = 0x300
COB_TPDO3 = 0x380
COB_RPDO3 = 0x400
COB_TPDO4 = 0x480
COB_RPDO4 = 0x500
COB_SDO_TX = 0x580       # SDO server -> client, + node id
COB_SDO_RX = 0x600       # SDO client -> server, + node id
COB_HEARTBEAT = 0x700    # NMT error control (heartbeat / boot-up), + node id

#: Bases of the TPDOs 1..4 and RPDOs 1..4 (index 0 = PDO 1).
COB_TPDO = (COB_TPDO1, COB_TPDO2, COB_TPDO3, COB_TPDO4)
COB_RPDO = (COB_RPDO1, COB_RPDO2, COB_RPDO3, COB_RPDO4)

#: Node id range of CiA 301.
NODE_ID_MIN = 1
NODE_ID_MAX = 127

#: Bit 31 of a PDO COB-ID entry (0x1400/0x1800 sub 1): PDO not valid.
PDO_COB_ID_INVALID = 0x80000000
#: PDO transmission type 1: synchronous, every SYNC (CiA 301 §7.2.2.2).
TRANSMISSION_SYNC_EVERY = 0x01

# --- CiA 301 communication profile objects ---
OD_DEVICE_TYPE = 0x1000
OD_ERROR_REGISTER = 0x1001
OD_COB_ID_SYNC = 0x1005
OD_COMMUNICATION_CYCLE_PERIOD = 0x1006    # u32, microseconds
OD_COB_ID_EMCY = 0x1014
OD_CONSUMER_HEARTBEAT_TIME = 0x1016       # sub n: u32 (node id << 16 | ms)
OD_PRODUCER_HEARTBEAT_TIME = 0x1017       # u16, milliseconds
OD_IDENTITY = 0x1018                      # record: sub 1..4 u32
OD_COMMUNICATION_AREA_END = 0x2000        # 0x1000..0x1FFF: communication profile area
OD_RPDO_COMMUNICATION = 0x1400            # + n - 1
OD_RPDO_MAPPING = 0x1600                  # + n - 1
OD_TPDO_COMMUNICATION = 0x1800            # + n - 1
OD_TPDO_MAPPING = 0x1A00                  # + n - 1

#: Subindices of the identity object 0x1018.
IDENTITY_SUB_VENDOR_ID = 1
IDENTITY_SUB_PRODUCT_CODE = 2
IDENTITY_SUB_REVISION = 3
IDENTITY_SUB_SERIAL_NUMBER = 4

#: Subindices of the PDO communication parameter records.
PDO_SUB_COB_ID = 1
PDO_SUB_TRANSMISSION_TYPE = 2

# --- CiA 402 drive profile objects ---
OD_ERROR_CODE = 0x603F                    # u16
OD_CONTROLWORD = 0x6040                   # u16
OD_STATUSWORD = 0x6041                    # u16
OD_QUICK_STOP_OPTION_CODE = 0x605A        # i16
OD_MODES_OF_OPERATION = 0x6060            # i8
OD_MODES_OF_OPERATION_DISPLAY = 0x6061    # i8
OD_POSITION_ACTUAL_VALUE = 0x6064         # i32, increments
OD_VELOCITY_ACTUAL_VALUE = 0x606C         # i32, increments per second here
OD_TARGET_TORQUE = 0x6071                 # i16, per mille of rated torque
OD_MAX_TORQUE = 0x6072                    # u16, per mille of rated torque
OD_MOTOR_RATED_TORQUE = 0x6076            # u32, mN m
OD_TORQUE_ACTUAL_VALUE = 0x6077           # i16, per mille of rated torque
OD_INTERPOLATION_TIME_PERIOD = 0x60C2     # record: sub 1 u8 value, sub 2 i8 exponent
OD_SUPPORTED_DRIVE_MODES = 0x6502         # u32, bit per mode

#: Modes of operation (0x6060).
MODE_CYCLIC_SYNC_POSITION = 8
MODE_CYCLIC_SYNC_VELOCITY = 9
MODE_CYCLIC_SYNC_TORQUE = 10

# --- NMT command specifiers (CiA 301 §7.2.8.3.1.1) ---
NMT_START_REMOTE_NODE = 0x01
NMT_STOP_REMOTE_NODE = 0x02
NMT_ENTER_PRE_OPERATIONAL = 0x80
NMT_RESET_NODE = 0x81
NMT_RESET_COMMUNICATION = 0x82

# --- SDO command specifiers (CiA 301 §7.2.4.3) ---
SDO_CCS_DOWNLOAD_INITIATE = 0x20   # client command specifier 1 << 5
SDO_CCS_UPLOAD_INITIATE = 0x40     # client command specifier 2 << 5
SDO_SCS_DOWNLOAD_INITIATE = 0x60   # server command specifier 3 << 5
SDO_SCS_UPLOAD_INITIATE = 0x40     # server command specifier 2 << 5
SDO_ABORT = 0x80
SDO_EXPEDITED = 0x02
SDO_SIZE_INDICATED = 0x01

#: SDO abort codes used by the simulated drive (CiA 301 Table 22).
SDO_ABORT_COMMAND_INVALID = 0x05040001
SDO_ABORT_READ_ONLY = 0x06010002
SDO_ABORT_WRITE_ONLY = 0x06010001
SDO_ABORT_OBJECT_DOES_NOT_EXIST = 0x06020000
SDO_ABORT_CANNOT_BE_MAPPED = 0x06040041       # object cannot be mapped to the PDO
SDO_ABORT_PDO_LENGTH_EXCEEDED = 0x06040042    # number and length exceed the PDO length
SDO_ABORT_PARAMETER_INCOMPATIBLE = 0x06040043  # general parameter incompatibility
SDO_ABORT_LENGTH_MISMATCH = 0x06070010
SDO_ABORT_SUBINDEX_DOES_NOT_EXIST = 0x06090011
SDO_ABORT_VALUE_RANGE = 0x06090030
SDO_ABORT_GENERAL = 0x08000000
SDO_ABORT_STATE = 0x08000022


def cob_id(base, node_id):
    """
    Return the COB-ID ``base + node_id`` after checking the node id.

    Raises
    ------
    ValueError
        If ``node_id`` is not an integer in 1..127.

    """
    if isinstance(node_id, bool) or not isinstance(node_id, int) or not (
            NODE_ID_MIN <= node_id <= NODE_ID_MAX):
        raise ValueError('CANopen node id %r outside the allowed range %d..%d'
                         % (node_id, NODE_ID_MIN, NODE_ID_MAX))
    return base + node_id
