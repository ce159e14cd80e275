# Topic map of the RoCS set-up on ROS (acquisition/ros). The same map serves recorded bags
# (`rocs acquire --backend rosbag --bags DIR`), bags written from the twin
# (`--record-bags DIR`) and a live robot (`--backend ros`). Message types are ROS 2 style
# names (sensor_msgs/msg/Image); ROS 1 names (sensor_msgs/Image) are accepted too.
#
# A `trigger` topic (std_msgs/Header) makes a sensor answer on request: the live backend
# publishes on it and takes the next message. A lock-step simulator (the twin published as
# a ROS robot, acquisition/ros/twin_robot.py) needs it; a streaming driver leaves it out
# and the backend takes the next message that arrives after it asks.

cameras:
  side:
    rgb: {topic: /side/rgb/image_raw, type: sensor_msgs/msg/Image}
    # A registered depth image (32FC1 metres or 16UC1 millimetres), or an organised
    # sensor_msgs/msg/PointCloud2 in the camera's optical frame (z = depth).
    depth: {topic: /side/depth_registered/image_raw, type: sensor_msgs/msg/Image}
    camera_info: {topic: /side/rgb/camera_info, type: sensor_msgs/msg/CameraInfo}
    # world_from_camera (origin on the table top, z up), e.g. from a static calibration:
    # a geometry_msgs/msg/PoseStamped, or a row-major 4x4 std_msgs/msg/Float64MultiArray.
    # The matrix is exact; a pose's quaternion is not (1e-16), which moves ArUco-based
    # values by about 1e-6, so the twin's map uses matrices and replays bit for bit.
    pose: {topic: /side/pose, type: std_msgs/msg/Float64MultiArray}
    trigger: /side/trigger
  top:
    rgb: {topic: /top/rgb/image_raw, type: sensor_msgs/msg/Image}
    depth: {topic: /top/depth_registered/image_raw, type: sensor_msgs/msg/Image}
    camera_info: {topic: /top/rgb/camera_info, type: sensor_msgs/msg/CameraInfo}
    pose: {topic: /top/pose, type: std_msgs/msg/Float64MultiArray}
    trigger: /top/trigger
  ramp:
    rgb: {topic: /ramp_camera/rgb/image_raw, type: sensor_msgs/msg/Image}
    depth: {topic: /ramp_camera/depth/image_raw, type: sensor_msgs/msg/Image}
    camera_info: {topic: /ramp_camera/rgb/camera_info, type: sensor_msgs/msg/CameraInfo}
    pose: {topic: /ramp_camera/pose, type: std_msgs/msg/Float64MultiArray}
    trigger: /ramp_camera/trigger

arm:
  # Positions (rad) and external efforts (N m) of the arm's joints.
  joint_states: {topic: /arm/joint_states, type: sensor_msgs/msg/JointState}
  joint_states_trigger: /arm/joint_states/trigger
  # Height of the plate's contact face in the world frame (the driver's forward kinematics), m.
  tool_height: {topic: /arm/tool_height, type: std_msgs/msg/Float64}
  tool_height_trigger: /arm/tool_height/trigger
  # Move the plate, level, to a height: one point, positions [z], time_from_start the duration.
  command: {topic: /arm/tool_command, type: trajectory_msgs/msg/JointTrajectory}
  tool_joint: tool_z

ramp:
  joint_states: {topic: /ramp/joint_states, type: sensor_msgs/msg/JointState}
  joint_states_trigger: /ramp/joint_states/trigger
  joint: ramp_joint
  command: {topic: /ramp/command, type: trajectory_msgs/msg/JointTrajectory}

scale:
  weight: {topic: /scale/weight, type: std_msgs/msg/Float64}
  weight_trigger: /scale/weight/trigger
  unit: kg           # kg or g
  resolution: 0.001  # kg

# Which object, repetition and experiment a bag holds, as JSON (std_msgs/msg/String); bags
# written by RoCS carry it, a hand-recorded bag may leave it out (then the file's path
# <instance>/r<repetition>_<experiment>.bag says it).
session: {topic: /rocs/session, type: std_msgs/msg/String}

markers:
  reference: {dictionary: DICT_4X4_50, marker_id: 0, size: 0.14}
  cavity: {dictionary: DICT_4X4_50, marker_id: 1, size: 0.03}
  ramp: {dictionary: DICT_4X4_50, marker_id: 2, size: 0.05}

live:
  # A placement asks a person (the CLI prints the request and waits for Enter) and also
  # publishes it here; an acknowledgement (std_msgs/Header) on `operator_done` answers as
  # well, so a robot-side helper or the twin robot can place the object itself.
  operator_request: /rocs/operator/request
  operator_done: /rocs/operator/done
  # wall: the robot runs in real time; a command takes its duration and `wait` sleeps.
  # robot: the robot advances only when told (a lock-step simulator): it acknowledges every
  # command on `done` (std_msgs/Header, stamp = its clock) and `wait` becomes a `hold`
  # command (trajectory_msgs/msg/JointTrajectory without joints, time_from_start = duration).
  clock: robot
  done: /rocs/command/done
  hold: /rocs/command/hold
  connect_timeout: 20.0  # s for every mapped topic to connect
  message_timeout: 20.0  # s for a sensor's answer or a command's acknowledgement

# The robot these topics are of: a profile under config/robots/ (or a path), recorded with
# every observation. The twin published as a ROS robot is the default profile.
robot: xtion_iiwa
