# Primary platform of the twin: two AUBO-i5-like arms on the short edges of a 1.1 x 0.7 m table.
# World origin = table-top centre, z up. Generated model: python -m bidemosyn.robot.asset_gen
format: bidemosyn.workcell/1
name: primary
model: robot.xml
arms:
  left:
    joints: [left_j1, left_j2, left_j3, left_j4, left_j5, left_j6]
    tcp_site: left_tcp
    gripper_actuator: left_gripper
    gripper_joints: [left_finger_a_joint, left_finger_b_joint]
    gripper_max_opening: 0.08
    base_body: left_base
    home: [0.086, -0.512, 1.522, 0.56, -1.571, 0.086]
  right:
    joints: [right_j1, right_j2, right_j3, right_j4, right_j5, right_j6]
    tcp_site: right_tcp
    gripper_actuator: right_gripper
    gripper_joints: [right_finger_a_joint, right_finger_b_joint]
    gripper_max_opening: 0.08
    base_body: right_base
    home: [-1.09, -0.512, 1.522, 0.56, -1.571, -1.09]
camera: {name: main_cam, width: 960, height: 540}
table: {center: [0.0, 0.0, 0.0], size: [1.1, 0.7]}
workspace: {center: [0.0, 0.0], size: [0.675, 0.615]}
# robot geoms/bodies all start with these prefixes (for masking the robot out of captures)
robot_prefixes: [left_, right_]
tool_length: 0.16
finger_length: 0.05
