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
Drive bridge node: the CiA 402 servo drives on SocketCAN, as a lifecycle node.

Hardware backend ``can`` of the controller process (entry point of group
``cdpr_control.hardware``). Its life cycle is driven from outside, by the
launch or by the user, never by the node itself::

    ros2 launch cdpr_bringup cdpr.launch.py sim:=false      # /drive_bridge unconfigured
    ros2 lifecycle set /drive_bridge configure   # open the buses, boot the drives (parked)
    ros2 service call /cdpr/home std_srvs/srv/Trigger   # once, platform at the home pose
    ros2 lifecycle set /drive_bridge activate    # torque on

or ``autostart:=configure`` (the launch configures) or ``autostart:=true`` (the
launch configures, then activates; refused without a homing)
(:mod:`cdpr_bringup.lifecycle_start`).

The node ``/drive_bridge`` lives in the controller's process; the loop thread
reads and writes the drives through :attr:`DriveBridgeNode.hardware`
(:class:`cdpr_hw_can.can_hardware.CanDriveHardware`) every control cycle, with
no message in between. This node runs its life cycle:

- ``on_configure``: load and check the CAN configuration (bus load refused
  above the ceiling), open the buses, NMT + SDO boot of every drive, load the
  homing calibration; the drives stay parked, their feedback and heartbeats
  are read from now on;
- ``on_activate``: refuse without a valid homing calibration (the message says
  how to home), else enable operation (cyclic synchronous torque); the
  controller engages at the first valid measurement, which only an active,
  homed and enabled bridge gives;
- ``on_deactivate``: park the drives (the controller loses its feedback and
  holds in FAULT until ``cdpr/reset``); ``on_cleanup``, ``on_shutdown``: quick
  stop, close the buses.

Bridge events (heartbeat lost, EMCY, bus-off, watchdog, ...) are drained at
``diagnostics_period`` onto ``/diagnostics``. Services (std_srvs/Trigger):
``cdpr/home`` (calibrate the cable-length offsets at the home pose of the CAN
config and save them), ``cdpr/fault_reset``.

``simulate_drives: true`` starts simulated CiA 402 drives on private
``virtual`` channels in this process (tests of the CAN path without hardware).
"""

import can
from cdpr_common import diagnostics_conversions, names, ros_graph
from cdpr_common.ros_parameters import declare_options, declare_robot_parameters, OptionSpec
from cdpr_hw_can import can_config, homing
from cdpr_hw_can.can_hardware import CanDriveHardware, CanHardwareError
from cdpr_hw_can.drive_bridge import BridgeError
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.lifecycle import LifecycleNode, TransitionCallbackReturn
from std_srvs.srv import Trigger

#: Options of the drive bridge node (the CAN layout comes from can_config).
DRIVE_BRIDGE_OPTIONS = (
    OptionSpec('can_config', '', 'CAN parameter file ("" = the shipped can.yaml)'),
    OptionSpec('diagnostics_period', 1.0, 'drive states and events on /diagnostics [s]',
               0.1, 60.0),
    OptionSpec('interface', '', 'python-can interface override ("" = the CAN config\'s)'),
    OptionSpec('calibration_file', '', 'homing file override ("" = the CAN config\'s)'),
    OptionSpec('simulate_drives', False, 'simulated CiA 402 drives on private virtual '
               'buses in this process (no hardware)'),
    # Deprecated, ignored (a warning at start when true): the node no longer runs
    # its own transitions; the launch (autostart:=) or the user does.
    OptionSpec('auto_configure', False, 'DEPRECATED, ignored: use the launch argument '
               'autostart:=configure or ros2 lifecycle set /drive_bridge configure'),
    OptionSpec('auto_activate', False, 'DEPRECATED, ignored: use the launch argument '
               'autostart:=true or ros2 lifecycle set /drive_bridge activate'),
)

#: Deprecated options -> what replaces them.
DEPRECATED_OPTIONS = {
    'auto_configure': 'autostart:=configure (cdpr.launch.py) or ros2 lifecycle set '
                      '/drive_bridge configure',
    'auto_activate': 'autostart:=true (cdpr.launch.py) or ros2 lifecycle set '
                     '/drive_bridge activate',
}


class DriveBridgeNode(LifecycleNode):
    """Life cycle, homing and diagnostics of the CAN drives the loop commands."""

    def __init__(self, **kwargs):
        """Declare parameters and services; unconfigured until a configure request."""
        super().__init__('drive_bridge', **kwargs)
        self.params = declare_robot_parameters(self)
        self.options = declare_options(self, DRIVE_BRIDGE_OPTIONS)
        self.hardware = CanDriveHardware(self.params.r_w, plant_factory=self._plant)
        self.create_service(Trigger, ros_graph.SERVICE_HOME, self.home_callback)
        self.create_service(Trigger, ros_graph.SERVICE_FAULT_RESET, self.fault_reset_callback)
        self.create_timer(self.options['diagnostics_period'], self.diagnostics_callback)
        self.diagnostics_pub = self.create_publisher(DiagnosticArray,
                                                     names.TOPIC_DIAGNOSTICS, 10)
        self.get_logger().info('unconfigured (buses closed) until a configure request: '
                               'ros2 lifecycle set /%s configure, or the launch argument '
                               'autostart:=configure|true' % self.get_name())
        for name, replacement in DEPRECATED_OPTIONS.items():
            if self.options[name]:
                self.get_logger().warning(
                    'parameter %s is deprecated and ignored: the node stays unconfigured '
                    'until a lifecycle request; use %s' % (name, replacement))

    def _plant(self, home_pose):
        """Return the simulated robot that the simulated drives move (at the home pose)."""
        from cdpr_hw_can.sim_can_robot import simulated_robot_plant
        return simulated_robot_plant(self.params, initial_pose=home_pose)

    # ------------------------------------------------------------ lifecycle
    def on_configure(self, state):
        """Load the CAN configuration, open the buses, boot the drives (parked)."""
        try:
            config = can_config.load_can_config(self.options['can_config'] or None)
            if self.options['calibration_file']:
                config = config.replace(calibration_file=self.options['calibration_file'])
            self.hardware.configure(config, interface=self.options['interface'] or None,
                                    simulate_drives=self.options['simulate_drives'])
        except (ValueError, OSError, can.CanError) as error:  # bus load, no bus, no drive
            self.get_logger().error('configure failed: %s' % error)
            return TransitionCallbackReturn.FAILURE
        self.get_logger().info('drives booted on %s%s' % (
            ', '.join(self.hardware.config.bus_names),
            ' (simulated drives)' if self.options['simulate_drives'] else ''))
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state):
        """Enable torque control; refuse without a valid homing calibration."""
        try:
            self.hardware.activate()
        except homing.CalibrationError as error:
            self.get_logger().error(
                'refusing to enable torque: %s (ros2 service call /%s std_srvs/srv/Trigger '
                'with the platform at the home pose %s)'
                % (error, ros_graph.SERVICE_HOME, list(self.hardware.config.home_pose)))
            return TransitionCallbackReturn.FAILURE
        except (ValueError, OSError) as error:
            self.get_logger().error('enable failed: %s' % error)
            return TransitionCallbackReturn.FAILURE
        self.get_logger().info('torque control enabled')
        return super().on_activate(state)

    def on_deactivate(self, state):
        """Park the drives (no torque); the cycle keeps watching them."""
        self.hardware.deactivate()
        self.get_logger().info('drives parked')
        return super().on_deactivate(state)

    def on_cleanup(self, state):
        """Quick-stop the drives and close the buses."""
        self.hardware.cleanup()
        return TransitionCallbackReturn.SUCCESS

    def on_shutdown(self, state):
        """Quick stop and close whatever is open."""
        self.hardware.cleanup()
        return TransitionCallbackReturn.SUCCESS

    # ---------------------------------------------------------- diagnostics
    def diagnostics_callback(self):
        """Drain the bridge's events onto /diagnostics."""
        bridge = self.hardware.bridge
        if bridge is None:
            return
        statuses = []
        for event in bridge.drain_events():
            statuses.append((int(event.severity), 'cdpr drive %s' % (event.joint or event.bus),
                             event.message, 'node %d' % event.node_id,
                             {'kind': event.kind.name, 'code': '0x%04X' % event.code}))
        values = {'calibrated': bridge.calibration is not None, 'mode': bridge.mode.name,
                  'skipped_cycles': self.hardware.skipped_cycles}
        values.update(bridge.counters)
        statuses.append((0, 'cdpr drive bridge',
                         'torque enabled' if self.hardware.active else 'parked',
                         'drive_bridge', values))
        self.diagnostics_pub.publish(diagnostics_conversions.diagnostic_array_msg(
            self.get_clock().now().to_msg(), statuses))

    # ------------------------------------------------------------- services
    def home_callback(self, request, response):
        """Calibrate the cable-length offsets at the home pose (drives not moving)."""
        try:
            bridge = self.hardware.configured_bridge()
            home = homing.home_cable_lengths(self.hardware.config.home_pose, self.params)
            bridge.home(home)
        except (ValueError, OSError) as error:
            response.success = False
            response.message = 'homing failed: %s' % error
            return response
        response.success = True
        response.message = 'homed at %s, calibration saved to %s' % (
            list(self.hardware.config.home_pose), bridge.calibration_file)
        return response

    def fault_reset_callback(self, request, response):
        """Reset the faults of every drive (CiA 402 fault reset)."""
        try:
            self.hardware.fault_reset()
        except (CanHardwareError, BridgeError, OSError) as error:
            response.success = False
            response.message = 'fault reset failed: %s' % error
            return response
        response.success = True
        response.message = 'fault reset done'
        return response

    def destroy_node(self):
        """Quick-stop the drives and close the buses before the handles go away."""
        hardware = getattr(self, 'hardware', None)   # None when the constructor failed
        if hardware is not None:
            hardware.cleanup()
        return super().destroy_node()
