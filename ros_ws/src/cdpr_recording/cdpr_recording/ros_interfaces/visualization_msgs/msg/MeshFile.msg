# Source: ros2/common_interfaces, branch jazzy, visualization_msgs/msg/MeshFile.msg (fields exact, comments shortened).
# Used to send raw mesh files.

# The filename is used for both debug purposes and to provide a file extension.
string filename

# This stores the raw text of the mesh file.
uint8[] data
