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
CiA 306 electronic data sheets: a drive's object dictionary from its EDS / DCF.

A drive is described by the EDS (or, configured for one node, the DCF) its
vendor ships.  :func:`import_od` reads one with the ``canopen`` library, the
node id substituted for ``$NODEID``; :func:`entries` flattens it to what an
SDO server needs, one :class:`Entry` per (index, sub-index).  The simulated
drive answers from the shipped :data:`SIM_DRIVE_EDS`, and the bridge builds
its object dictionary from the file ``can.yaml`` names per node
(``drives.eds``), so both sides read the same description.
"""

import dataclasses
import functools
import os
import struct
import types

from canopen import objectdictionary
from canopen.objectdictionary import datatypes

#: EDS of the simulated CiA 402 drive (cdpr_hw_can.sim_cia402_drive), in the package.
SIM_DRIVE_EDS = os.path.join(os.path.dirname(os.path.abspath(__file__)), 'config',
                             'cdpr_sim_drive.eds')

#: Struct formats of the CiA 301 basic data types an SDO server here can hold.
FORMATS = {
    datatypes.BOOLEAN: '<?', datatypes.INTEGER8: '<b', datatypes.INTEGER16: '<h',
    datatypes.INTEGER32: '<i', datatypes.UNSIGNED8: '<B', datatypes.UNSIGNED16: '<H',
    datatypes.UNSIGNED32: '<I', datatypes.REAL32: '<f',
}


class EdsError(ValueError):
    """An EDS / DCF that cannot be read or describes an object this code cannot hold."""


@dataclasses.dataclass(frozen=True)
class Entry:
    """One object (index, sub-index) of a dictionary: type, access, PDO mapping, default."""

    index: int
    subindex: int
    name: str
    fmt: str            # struct format, little-endian
    access: str         # CiA 306 AccessType: ro, wo, rw, rwr, rww, const
    pdo_mappable: bool
    default: object

    @property
    def readable(self):
        """Tell whether an SDO upload may read the object."""
        return self.access != 'wo'

    @property
    def writable(self):
        """Tell whether an SDO download may write the object."""
        return self.access in ('rw', 'wo', 'rwr', 'rww')

    @property
    def bits(self):
        """Return the size of the object in bits: its PDO mapping length."""
        return 8 * struct.calcsize(self.fmt)

    @property
    def mapping_entry(self):
        """Return the u32 PDO mapping parameter of the object."""
        return (self.index << 16) | (self.subindex << 8) | self.bits


def import_od(path, node_id):
    """
    Return the ``canopen`` object dictionary of the EDS / DCF ``path`` for ``node_id``.

    Raises
    ------
    EdsError
        If the file is missing or not a valid EDS / DCF.

    """
    if not os.path.isfile(path):
        raise EdsError('EDS file %r does not exist' % (path,))
    try:
        return objectdictionary.import_od(path, node_id)
    except Exception as error:      # configparser, ObjectDictionaryError, ValueError
        raise EdsError('EDS file %r is not valid: %s' % (path, error)) from None


def variables(od):
    """Yield every variable of a ``canopen`` object dictionary, records' sub-indices too."""
    for obj in od.values():
        if isinstance(obj, objectdictionary.ODVariable):
            yield obj
        else:
            yield from obj.values()


@functools.lru_cache(maxsize=64)
def entries(path, node_id):
    """
    Return the read-only mapping ``(index, subindex) -> Entry`` of ``path`` for ``node_id``.

    Raises
    ------
    EdsError
        If the file is not valid or holds a data type outside :data:`FORMATS`.

    """
    table = {}
    for var in variables(import_od(path, node_id)):
        fmt = FORMATS.get(var.data_type)
        if fmt is None:
            raise EdsError('%s: 0x%04X:%d %r has data type 0x%04X, not a basic type'
                           % (path, var.index, var.subindex, var.name, var.data_type))
        default = var.default if var.default is not None else 0
        table[(var.index, var.subindex)] = Entry(
            var.index, var.subindex, var.name, fmt, var.access_type, bool(var.pdo_mappable),
            default)
    return types.MappingProxyType(table)
