# sensor_msgs/msg/JointState.msg (ros2/common_interfaces): the field lines as ROS 2 defines them.
# This is a message that holds data to describe the state of a set of torque controlled joints.

std_msgs/Header header

string[] name
float64[] position
float64[] velocity
float64[] effort
