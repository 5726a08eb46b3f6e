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
The experiment topics ``record:=true`` hands to ``ros2 bag record``.

The same topics (names and types) as the offline run writes to MCAP, so that
``cdpr report`` analyses a recording from the prototype like an offline run.
Names are absolute because ``ros2 bag record`` runs outside any namespace.
"""

from cdpr_common import names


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
    names.TOPIC_CONTROLLER_STATUS,
    names.TOPIC_DIAGNOSTICS,
    '/tf',
    '/tf_static',
))


def bag_record_command(output_dir, topics=RECORDED_TOPICS):
    """Return the ``ros2 bag record`` argument list with MCAP storage."""
    return ['ros2', 'bag', 'record', '-s', 'mcap', '-o', str(output_dir)] + list(topics)
