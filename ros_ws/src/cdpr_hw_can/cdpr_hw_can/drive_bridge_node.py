# Copyright 2026 The cdpr_schoenflies authors
# SPDX-License-Identifier: Apache-2.0
"""
Drive bridge node: the CiA 402 servo drives on SocketCAN behind the drive topics.

    ros2 run cdpr_hw_can drive_bridge_node --ros-args --params-file robot.yaml \
        -p can_config:=/path/can.yaml
    ros2 lifecycle set /drive_bridge configure   # (done at start with auto_configure)
    ros2 lifecycle set /drive_bridge activate    # torque on (needs a homing)

A lifecycle (managed) node over :class:`cdpr_hw_can.drive_bridge.DriveBridge`:

- ``on_configure``: load and check the CAN configuration (bus load refused
  above the ceiling), open the buses, NMT + SDO boot of every drive, load the
  homing calibration; create the (lifecycle) joint-state publisher and the
  command subscription; start the cycle with the drives parked (heartbeats
  watched, position feedback for homing);
- ``on_activate``: refuse without a valid homing calibration (the message says
  how to home: ``ros2 service call /cdpr/home std_srvs/srv/Trigger``), then
  enable operation (cyclic synchronous torque) and publish joint states;
- ``on_deactivate``: park the drives; ``on_cleanup``: quick stop, close the buses.

The cycle (``rate`` of the CAN config) runs on a RealtimeLoop thread
(``loop: thread``; ``loop: timer`` for the ROS-less tests): newest
``cdpr/drive_command`` -> ``write(torques)`` (the bridge's watchdog quick-stops
the drives when commands stop); ``read()`` -> ``cdpr/joint_states``
(position m, velocity m/s, effort N m). Bridge events (heartbeat lost, EMCY,
bus-off, watchdog, ...) are drained at ``diagnostics_period`` onto
``/diagnostics``. Services: ``cdpr/home`` (calibrate the cable-length offsets
at the home pose of the CAN config and save them), ``cdpr/fault_reset``.
"""

import sys

from cdpr_control import control_conversions as control_conv
from cdpr_control.realtime_loop import RealtimeLoop
from cdpr_hw_can import hw_conversions as conv
from cdpr_kinematics import names, ros_graph
from cdpr_kinematics.kinematics_conversions import MessageConversionError
from cdpr_kinematics.node_runner import run_node
from cdpr_kinematics.ros_parameters import (declare_options, declare_robot_parameters,
                                            OptionSpec)
from cdpr_msgs.msg import DriveCommand
from diagnostic_msgs.msg import DiagnosticArray
import numpy as np
from rclpy.lifecycle import LifecycleNode, TransitionCallbackReturn
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger

#: Options of the drive bridge node (the CAN layout comes from can_config).
DRIVE_BRIDGE_OPTIONS = (
    OptionSpec('can_config', '', 'CAN parameter file ("" = the shipped can.yaml)'),
    OptionSpec('diagnostics_period', 1.0, 'drive states and events on /diagnostics [s]',
               0.1, 60.0),
    OptionSpec('realtime', True, 'try SCHED_FIFO + mlockall for the cycle thread'),
    OptionSpec('loop', 'thread', 'what runs the CAN cycle', choices=('thread', 'timer')),
    OptionSpec('interface', '', 'python-can interface override ("" = the CAN config\'s)'),
    OptionSpec('auto_configure', True, 'configure at start (open the buses, boot)'),
    OptionSpec('auto_activate', False, 'also activate at start (needs a homing)'),
)


class DriveBridgeNode(LifecycleNode):
    """Lifecycle shell over the CAN drive bridge core (configure / activate / deactivate)."""

    def __init__(self, **kwargs):
        """Declare parameters; the buses open in on_configure."""
        super().__init__('drive_bridge', **kwargs)
        self.params = declare_robot_parameters(self)
        self.options = declare_options(self, DRIVE_BRIDGE_OPTIONS)
        self.bridge = None
        self.can_config = None
        self.loop = None
        self.joint_pub = None
        self.diagnostics_pub = None
        self._command = None     # (torques (8,), mode, receive time [s]), swapped whole
        self._applied = np.zeros(8)
        self._active = False
        self._timer = None
        self.buses = {}
        self._handles = []
        self.create_service(Trigger, ros_graph.SERVICE_HOME, self.home_callback)
        self.create_service(Trigger, ros_graph.SERVICE_FAULT_RESET, self.fault_reset_callback)
        self.create_timer(self.options['diagnostics_period'], self.diagnostics_callback)
        self.diagnostics_pub = self.create_publisher(DiagnosticArray,
                                                     names.TOPIC_DIAGNOSTICS, 10)
        if self.options['auto_configure'] or self.options['auto_activate']:
            configured = self.trigger_configure() == TransitionCallbackReturn.SUCCESS
            if configured and self.options['auto_activate']:
                self.trigger_activate()

    # ------------------------------------------------------------ lifecycle
    def on_configure(self, state):
        """Load the CAN configuration, open the buses, boot the drives, start the cycle."""
        import can
        from cdpr_hw_can import can_config, drive_bridge
        try:
            self.can_config = can_config.load_can_config(self.options['can_config'] or None)
            self.buses = drive_bridge.open_buses(self.can_config,
                                                 interface=self.options['interface'] or None)
            self.bridge = drive_bridge.DriveBridge(self.can_config, self.params.r_w,
                                                   self.buses)
            self.bridge.boot()
        except (ValueError, OSError, can.CanError) as error:  # bus load, no bus, no drive
            self.get_logger().error('configure failed: %s' % error)
            self._close_bridge()
            return TransitionCallbackReturn.FAILURE
        qos = ros_graph.qos_profile
        self.joint_pub = self.create_lifecycle_publisher(
            JointState, names.TOPIC_JOINT_STATES, qos('stream'))
        self._handles = [self.create_subscription(
            DriveCommand, names.TOPIC_DRIVE_COMMAND, self.drive_command_callback,
            qos('stream'))]
        # The cycle runs from configure on (drives parked): heartbeats are watched and
        # the position feedback that homing needs is there before any torque.
        if self.options['loop'] == 'thread':
            self.loop = RealtimeLoop(self.loop_callback, period=self.can_config.period,
                                     realtime=self.options['realtime'],
                                     warn=self.get_logger().warning, name='cdpr_drive_bridge')
            self.loop.start()
        else:
            self._timer = self.create_timer(self.can_config.period, self.timer_callback)
        self.get_logger().info('drives booted on %s' % ', '.join(self.can_config.bus_names))
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state):
        """Enable torque control; refuse without a valid homing calibration."""
        from cdpr_hw_can import homing
        try:
            self.bridge.enable()
        except homing.CalibrationError as error:
            message = ('refusing to enable torque: %s (ros2 service call /%s '
                       'std_srvs/srv/Trigger with the platform at the home pose %s)'
                       % (error, ros_graph.SERVICE_HOME, list(self.can_config.home_pose)))
            self.get_logger().error(message)
            return TransitionCallbackReturn.FAILURE
        except (ValueError, OSError) as error:
            self.get_logger().error('enable failed: %s' % error)
            return TransitionCallbackReturn.FAILURE
        self._active = True
        self.get_logger().info('torque control enabled')
        return super().on_activate(state)

    def on_deactivate(self, state):
        """Park the drives (no torque); the cycle keeps watching them."""
        self._active = False
        if self.bridge is not None:
            self.bridge.disable()
        return super().on_deactivate(state)

    def on_cleanup(self, state):
        """Stop the cycle, close the buses, destroy the handles of on_configure."""
        self._close_bridge()
        for handle in self._handles:
            self.destroy_subscription(handle)
        self._handles = []
        if self.joint_pub is not None:
            self.destroy_publisher(self.joint_pub)
            self.joint_pub = None
        return TransitionCallbackReturn.SUCCESS

    def on_shutdown(self, state):
        """Quick stop and close whatever is open."""
        self._close_bridge()
        return TransitionCallbackReturn.SUCCESS

    def _close_bridge(self):
        self._active = False
        if self.loop is not None:
            self.loop.stop()
            self.loop = None
        if self._timer is not None:
            self.destroy_timer(self._timer)
            self._timer = None
        if self.bridge is not None:
            self.bridge.shutdown()  # quick stop of every drive, periodic SYNC stopped
            self.bridge = None
        for bus in self.buses.values():
            bus.shutdown()
        self.buses = {}

    # --------------------------------------------------------------- topics
    def drive_command_callback(self, msg):
        """Swap in the newest command (a malformed one is dropped; the watchdog acts)."""
        try:
            _, mode, torques = conv.drive_command_arrays(msg)
        except MessageConversionError as error:
            self.get_logger().warning('dropped drive command: %s' % error,
                                      throttle_duration_sec=5.0)
            return
        self._command = (torques, mode, self._now())

    def _now(self):
        return self.get_clock().now().nanoseconds * 1e-9

    def timer_callback(self):
        """Run one CAN cycle from an executor timer (``loop: timer``)."""
        self.cycle()

    def loop_callback(self, t, deadline):
        """Run one CAN cycle on the RealtimeLoop thread (``loop: thread``)."""
        self.cycle()

    def cycle(self):
        """One CAN cycle: feedback in, newest command out, joint state published."""
        from cdpr_hw_can.drive_bridge import CommandMode
        bridge = self.bridge
        if bridge is None:
            return
        feedback = bridge.read()
        command = self._command
        if not self._active:
            self._applied[:] = 0.0
            bridge.write(self._applied, CommandMode.DISABLED)
        elif command is not None and self._now() - command[2] <= self.can_config.period * 1.5:
            # Only a fresh command is written: without one the bridge's watchdog counts
            # cycles and quick-stops the drives after watchdog_cycles.
            self._applied[:] = command[0]
            bridge.write(self._applied, CommandMode(command[1]))
        if self._active and feedback.calibrated:
            self.joint_pub.publish(conv.joint_state_msg(
                self.get_clock().now().to_msg(), feedback.lengths, feedback.velocities,
                self._applied))

    def diagnostics_callback(self):
        """Drain the bridge's events onto /diagnostics."""
        if self.bridge is None or self.diagnostics_pub is None:
            return
        statuses = []
        for event in self.bridge.drain_events():
            statuses.append((int(event.severity), 'cdpr drive %s' % (event.joint or event.bus),
                             event.message, 'node %d' % event.node_id,
                             {'kind': event.kind.name, 'code': '0x%04X' % event.code}))
        values = {'calibrated': self.bridge.calibration is not None,
                  'mode': self.bridge.mode.name}
        values.update(self.bridge.counters)
        if self.loop is not None:
            values.update(self.loop.stats())
        statuses.append((0, 'cdpr drive bridge', 'torque enabled' if self._active else 'parked',
                         'drive_bridge', values))
        self.diagnostics_pub.publish(control_conv.diagnostic_array_msg(
            self.get_clock().now().to_msg(), statuses))

    # ------------------------------------------------------------- services
    def home_callback(self, request, response):
        """Calibrate the cable-length offsets at the home pose (drives not moving)."""
        if self.bridge is None:
            response.success = False
            response.message = 'configure the bridge first (ros2 lifecycle set ... configure)'
            return response
        from cdpr_hw_can import homing
        try:
            home = homing.home_cable_lengths(self.can_config.home_pose, self.params)
            self.bridge.home(home)
            path = self.bridge.calibration_file
        except (ValueError, OSError) as error:
            response.success = False
            response.message = 'homing failed: %s' % error
            return response
        response.success = True
        response.message = 'homed at %s, calibration saved to %s' % (
            list(self.can_config.home_pose), path)
        return response

    def fault_reset_callback(self, request, response):
        """Reset the faults of every drive (CiA 402 fault reset)."""
        if self.bridge is None:
            response.success = False
            response.message = 'bridge not configured'
            return response
        try:
            self.bridge.fault_reset()
        except (ValueError, OSError) as error:
            response.success = False
            response.message = 'fault reset failed: %s' % error
            return response
        response.success = True
        response.message = 'fault reset done'
        return response

    def destroy_node(self):
        """Stop the cycle and close the buses before the handles go away."""
        if hasattr(self, 'buses'):  # the constructor got that far
            self._close_bridge()
        return super().destroy_node()


def main(args=None):
    """Run the drive bridge node (``ros2 run cdpr_hw_can drive_bridge_node``)."""
    return run_node(DriveBridgeNode, 'drive_bridge_node', args)


if __name__ == '__main__':
    sys.exit(main())
