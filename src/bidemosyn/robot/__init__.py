"""Robot model, IK, collision checking and motion planning for any MJCF/URDF dual-arm workcell.

Public API::

    robot = RobotModel.from_workcell("primary")          # or a workcell.yaml path
    T = robot.fk(Arm.LEFT, q)                            # (4, 4) T_world_tcp
    res = IKSolver(robot).solve(Arm.LEFT, T, q_ref=q0)   # IKResult(success, q, reason, ...)
    world = CollisionWorld(robot, [Obstacle.box("mug", T_world_mug, half)])
    out = TrajectoryValidator(world).validate(waypoints)  # straight checks, RRT-Connect if blocked
    hook = make_collision_free_hook(workcell)            # for bidemosyn.deconstruct
    reach = workspace_reach(robot, world)                # WorkspaceReach: each arm's half, top-down
"""

from .check import CheckReport, run_check
from .collision import CollisionReport, CollisionWorld
from .hook import make_collision_free_hook
from .ik import REASONS, IKConfig, IKResult, IKSolver
from .model import ArmModel, RobotModel
from .obstacles import Obstacle
from .path import RESOLUTION, DualArmSpace, interpolate
from .plan import PlannerConfig, PlanResult, plan
from .validate import SegmentResult, TrajectoryValidator, ValidationResult
from .workspace_reach import ArmReach, ReachConfig, WorkspaceReach, down_pose, workspace_reach

__all__ = [
    "RESOLUTION", "REASONS", "ArmModel", "ArmReach", "CheckReport", "CollisionReport", "CollisionWorld", "DualArmSpace",
    "IKConfig", "IKResult", "IKSolver", "Obstacle", "PlanResult", "PlannerConfig", "ReachConfig", "RobotModel", "SegmentResult",
    "TrajectoryValidator", "ValidationResult", "WorkspaceReach", "down_pose", "interpolate", "make_collision_free_hook",
    "plan", "run_check", "workspace_reach",
]
