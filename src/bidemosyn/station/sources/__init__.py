"""Capture sources of the station: the protocol (:mod:`.base`), the twin's scene
(:mod:`.twin`), a watched folder (:mod:`.folder`) and a RealSense camera (:mod:`.realsense`)."""

from .base import Frame, Grab, Source, can_place

__all__ = ["Frame", "Grab", "Source", "can_place"]
