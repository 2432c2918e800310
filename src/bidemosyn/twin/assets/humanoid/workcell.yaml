# Auxiliary (humanoid-style) platform: two CR7-like arms (988 mm reach, 75 mm grippers)
# side by side on a torso behind the far long edge (y > 0), facing the table; head camera.
# Same world frame as primary: table-top centre, z up. Generated: python -m bidemosyn.robot.asset_gen
format: bidemosyn.workcell/1
name: humanoid
model: robot.xml
arms:
  left:
    joints: [left_j1, left_j2, left_j3, left_j4, left_j5, left_j6]
    tcp_site: left_tcp
    gripper_actuator: left_gripper
    gripper_joints: [left_finger_a_joint, left_finger_b_joint]
    gripper_max_opening: 0.075
    base_body: left_base
    home: [0.976, -0.381, 2.471, 1.052, -2.166, -0.524]
  right:
    joints: [right_j1, right_j2, right_j3, right_j4, right_j5, right_j6]
    tcp_site: right_tcp
    gripper_actuator: right_gripper
    gripper_joints: [right_finger_a_joint, right_finger_b_joint]
    gripper_max_opening: 0.075
    base_body: right_base
    home: [-0.976, 0.381, -2.471, -1.052, 2.166, 0.524]
camera: {name: head_cam, width: 960, height: 540}
table: {center: [0.0, 0.0, 0.0], size: [1.1, 0.7]}
workspace: {center: [0.0, 0.0], size: [0.675, 0.615]}
# robot geoms/bodies all start with these prefixes (for masking the robot out of captures)
robot_prefixes: [left_, right_, torso_]
tool_length: 0.16
finger_length: 0.05
