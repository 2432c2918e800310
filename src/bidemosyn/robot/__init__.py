"""Robot model, IK, collision checking and motion planning for any MJCF/URDF dual-arm workcell."""
