"""Alignment of a demo to a new scene (paper section IV-C): Eq. 11 per object, Eq. 12 per
instance, and the recombination of the demo's blocks into adapted keyposes.

- :mod:`.types`: ``ObjectPose``, ``AlignParams``;
- :mod:`.transform`: Eq. 11, ``T_demo_capture``;
- :mod:`.offsets`: Eq. 12 on a point and on a TCP pose;
- :mod:`.contact`: where two carried objects meet (insertions) and the carry offsets that keep it;
- :mod:`.carry_targets`: a carry that ends at a placed object follows that object;
- :mod:`.recombine`: ``align_keyposes``, every keypose by the label of its transition.
"""

from .offsets import eq12_point, instance_offset
from .recombine import align_keyposes, identity_alignment
from .transform import T_demo_capture, align, align_all
from .types import AlignParams, ObjectPose

__all__ = ["AlignParams", "ObjectPose", "T_demo_capture", "align", "align_all", "align_keyposes", "eq12_point",
           "identity_alignment", "instance_offset"]
