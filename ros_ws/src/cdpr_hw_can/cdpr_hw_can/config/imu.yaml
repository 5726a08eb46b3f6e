# LPMS-IG1 on the end-effector (cdpr_hw_can IMU listener). ROS 2 parameter file.
/**:
  ros__parameters:
    source: 'ros'                 # 'ros' (vendor driver sensor_msgs/Imu), 'lpbus' (serial), 'can'
    ros_topic: '/openzen/data'    # vendor ROS 2 driver topic (frame 'imu')
    serial_port: '/dev/ttyUSB0'
    serial_baudrate: 921600
    lpbus_sensor_id: 1
    lpbus_fields: ['quaternion', 'euler']   # transmit data enabled on the sensor
    lpbus_low_precision: false    # int16 scaled instead of float32
    lpbus_degrees: false          # sensor set to degree output
    can_node_id: 32               # 0x20, no drive uses it (see can.yaml imu.node_id)
    can_precision_bits: 16
    can_mapping: ['quaternion.w', 'quaternion.x', 'quaternion.y', 'quaternion.z']
    mounting_offset: 0.0          # [rad] yaw of the IMU x axis in the end-effector frame
    sign: 1.0                     # -1.0 if the IMU z axis points down
