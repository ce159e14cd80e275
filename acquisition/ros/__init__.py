"""ROS backends of RoCS: recorded bags (``bag``) and a live robot (``live``); the only
package that imports ROS libraries (rosbags, rospy)."""
