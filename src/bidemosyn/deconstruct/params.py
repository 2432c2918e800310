"""Thresholds of the deconstruction (section IV-A; appendix B "Hyperparameters")."""

from __future__ import annotations

from dataclasses import dataclass, fields
from ..errors import ConfigError


@dataclass(frozen=True)
class DeconstructionParams:
    """Fixed system constants of the deconstruction.

    The arm-state distance ``||s_e - s_s||`` of Eq. 4-6 is
    ``|dp| + rot_scale * angle + delta * |dgripper|`` (metres): translation, rotation scaled
    by ``rot_scale`` metres per radian, and a gripper switch that alone counts as salient.

    Attributes:
        delta: minimal motion saliency δ (m) of Eq. 4-5.
        zeta: static tolerance ζ (m) of Eq. 4.
        gamma: AEP refinement threshold γ (m) of Eq. 6.
        t_max: longest AEP duration T_max (s) of Eq. 6.
        rot_scale: metres per radian in the state distance.
        carry_tol: TCP translation (m) while holding an object beyond which the object
            counts as carried away from where it was placed.
        lift_ratio: a transition is a lift when its upward motion is at least this share of
            its translation...
        lift_max_rotation: ...and it turns the TCP by at most this angle (rad).
        contact_radius: a gripper closing within this distance (m) of the other gripper,
            while that one holds an object, acts on that object (not on its own).
    """

    delta: float = 0.02
    zeta: float = 0.005
    gamma: float = 0.01
    t_max: float = 8.0
    rot_scale: float = 0.1
    carry_tol: float = 0.02
    lift_ratio: float = 0.7
    lift_max_rotation: float = 0.26
    contact_radius: float = 0.15

    def __post_init__(self) -> None:
        for f in fields(self):
            if getattr(self, f.name) <= 0:
                raise ConfigError(f"deconstruction parameter {f.name} must be positive, got {getattr(self, f.name)}", f.name)
        if self.zeta >= self.delta:
            raise ConfigError(f"static tolerance zeta ({self.zeta}) must be below motion saliency delta ({self.delta})", "zeta")
        if not 0 < self.lift_ratio <= 1:
            raise ConfigError(f"lift_ratio must lie in (0, 1], got {self.lift_ratio}", "lift_ratio")

    @classmethod
    def names(cls) -> list[str]:
        return [f.name for f in fields(cls)]
