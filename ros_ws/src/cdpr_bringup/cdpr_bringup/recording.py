# Copyright 2026 The cdpr_schoenflies authors
# SPDX-License-Identifier: Apache-2.0
"""
The experiment topics ``record:=true`` hands to ``ros2 bag record``.

The same topics (names and types) as the offline run writes to MCAP, so that
``cdpr report`` analyses a recording from the prototype like an offline run.
Names are absolute because ``ros2 bag record`` runs outside any namespace.
"""

from cdpr_kinematics import names


def _absolute(topic):
    return topic if topic.startswith('/') else '/' + topic


#: Topics recorded by ``record:=true`` (absolute names), in a stable order.
RECORDED_TOPICS = tuple(_absolute(topic) for topic in (
    names.TOPIC_POSE_GOAL,
    names.TOPIC_GOAL_STATUS,
    names.TOPIC_CABLE_TRAJECTORY,
    names.TOPIC_CONTROL_SAMPLES,     # every 1 kHz cycle, in batches
    names.TOPIC_JOINT_STATES,
    names.TOPIC_POSE,
    names.TOPIC_DESIRED_POSE,
    names.TOPIC_CABLE_TENSIONS,
    names.TOPIC_IMU,
    names.TOPIC_EE_ANGLE,
    names.TOPIC_DIAGNOSTICS,
    '/tf',
    '/tf_static',
))


def bag_record_command(output_dir, topics=RECORDED_TOPICS):
    """Return the ``ros2 bag record`` argument list with MCAP storage."""
    return ['ros2', 'bag', 'record', '-s', 'mcap', '-o', str(output_dir)] + list(topics)
