"""gym-aloha (extra ``aloha``): its joint-controlled ViperX scenes, its scene samplers and its
tasks' own rewards, driven through bidemosyn's IK on the ``aloha`` workcell.

Nothing here imports gym_aloha at module level; :mod:`.peer_import` raises
:class:`~bidemosyn.errors.MissingExtraError` naming the extra when it is missing.
"""
