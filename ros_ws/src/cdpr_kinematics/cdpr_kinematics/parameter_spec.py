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
The one parameter-schema class: name, default, description, unit, allowed interval.

Three schemas describe parameters of the stack, each with its own value
rules and error type, and all build on :class:`ParameterSpec`:

- :class:`cdpr_kinematics.params.ParameterSpec`: the robot parameters (scalars,
  vectors, inertias, anchor offsets; :class:`~cdpr_kinematics.params.RobotParamsError`);
- :class:`cdpr_control.controller_config.ParameterSpec`: the controller
  parameters (doubles, integers, bools, enums;
  :class:`~cdpr_control.controller_config.ControllerConfigError`);
- :class:`cdpr_common.ros_parameters.OptionSpec`: the options of a node
  (:class:`~cdpr_common.ros_parameters.NodeParameterError`).

What they share lives here: the fields a ROS parameter descriptor and a
``--help`` text need, the interval test and its text, so that ``[0, 100] m``,
``(0, 100] m`` and the range check mean the same everywhere. No rclpy import.
"""

import dataclasses
import math

__all__ = ['ParameterSpec']


@dataclasses.dataclass(frozen=True)
class ParameterSpec:
    """
    One parameter of a schema.

    Attributes
    ----------
    name : str
        Parameter name (dotted for the namespaced schemas).
    default : object
        Default value, or None where the schema keeps its defaults elsewhere
        (the controller's are :class:`~cdpr_control.controller_config.ControllerConfig`'s).
    description : str
        Meaning of the parameter.
    low, high : float or None
        Bounds of every number of the parameter; None = unbounded on that side.
    unit : str
        SI unit ('' for none); keyword only.
    low_open, high_open : bool
        Whether the bound itself is excluded; keyword only.

    """

    name: str
    default: object = None
    description: str = ''
    low: float = None
    high: float = None
    _: dataclasses.KW_ONLY
    unit: str = ''
    low_open: bool = False
    high_open: bool = False

    def interval_text(self):
        """Return the allowed interval as text, e.g. ``(0, 100]`` (``-inf``/``inf`` if None)."""
        low = -math.inf if self.low is None else self.low
        high = math.inf if self.high is None else self.high
        return '%s%g, %g%s' % ('(' if self.low_open else '[', low, high,
                               ')' if self.high_open else ']')

    def range_text(self):
        """Return the interval and the unit, e.g. ``(0, 100] m`` (a space before the unit)."""
        return '%s %s' % (self.interval_text(), self.unit)

    def in_range(self, number):
        """
        Return whether a number lies in the allowed interval (NaN never does).

        Parameters
        ----------
        number : float
            The value, already checked to be a real number by the schema.

        Returns
        -------
        bool

        """
        if self.low is not None and not (number > self.low if self.low_open
                                         else number >= self.low):
            return False
        if self.high is not None and not (number < self.high if self.high_open
                                          else number <= self.high):
            return False
        return number == number     # NaN: False even without bounds
