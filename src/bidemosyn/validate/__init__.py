"""Collision-aware validation of adapted keyposes (section IV-C.1), the synthesis stage
after alignment.

- :mod:`.trajectory`: IK for every keypose and collision-checked segments between them;
- :mod:`.grasp_window`: where a gripper may touch the objects its arm acts on;
- :mod:`.detour`: the rules a planned detour must keep beyond its straight segment's;
- :mod:`.branches`: another IK branch for a keypose whose incoming motion is blocked.
"""
