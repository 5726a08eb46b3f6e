# Copyright 2026 The cdpr_schoenflies authors
# SPDX-License-Identifier: Apache-2.0
cmake_minimum_required(VERSION 3.8)
project(cdpr_msgs)

if(CMAKE_COMPILER_IS_GNUCXX OR CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_compile_options(-Wall -Wextra -Wpedantic)
endif()

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)

# Every interface of the package; keep in step with msg/ and action/
# (tests/test_interfaces_rosidl.py checks that this list matches the folders).
set(interface_files
  "msg/SchoenfliesPose.msg"
  "msg/SchoenfliesPoseStamped.msg"
  "msg/PoseGoal.msg"
  "msg/GoalStatus.msg"
  "msg/ControllerStatus.msg"
  "msg/ControlSamples.msg"
  "msg/CableTensions.msg"
  "msg/EndEffectorAngle.msg"
  "action/MoveToPose.action"
)

rosidl_generate_interfaces(${PROJECT_NAME}
  ${interface_files}
  DEPENDENCIES builtin_interfaces std_msgs
)

ament_export_dependencies(rosidl_default_runtime)

if(BUILD_TESTING)
  find_package(ament_lint_auto REQUIRED)
  # The interface files carry no copyright header (they are data, not code).
  set(ament_cmake_copyright_FOUND TRUE)
  set(ament_cmake_cpplint_FOUND TRUE)
  ament_lint_auto_find_test_dependencies()
endif()

ament_package()
