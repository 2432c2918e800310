"""Per-axis position anchors with the other arm as a third choice (opt-in: ``partner_anchor``).

:class:`~.equibot_objects.ObjectEquiBotEncoder` anchors each step's and arm's TCP position
on the arm's object (X = R^T(P - c_a) / s_a) or on its start pose (X = R^T(P - p_a) / L).
Neither describes an arm that acts on an object the *other* arm has carried to a fixed
place. In reorient+unscrew the left arm stands the bottle up at a world hold point and the
right arm twists its cap: the cap's place is the hold point plus a length that grows with
the bottle. Start-anchored, that length is left to the network, which learns it for the
three training bottles but does not extrapolate it: on the held-out, longer `lbottle_tall`
the cap grasp came 22-33 mm too low (docs/results.md, Policies).

The *partner* anchor is the other arm's TCP at the same step, in units of the other arm's
object (the one it holds): X = R^T(P_a - P_o) / s_o. A longer bottle then moves the cap
proportionally, with no extrapolation by the network.

Anchors are chosen per step, arm **and axis** of R (e1, e2 horizontal, e3 up), by the
smaller positional variance in metres on the training set (as the parent chooses per step
and arm): the cap's height may follow the partner while its horizontal place stays on the
start. R's axes turn with the scene and every origin and scale is equivariant, so the map
stays SIM(3)-equivariant. Where both arms would pick the partner at one step and axis, the
arm with the larger partner variance takes its better other anchor, so decoding is one pass
(the other arm's coordinate is never itself partner-anchored there). No data mean is
subtracted: an untrained network puts a partner-anchored coordinate on the other arm's.

Orientations and the gripper are the parent's (this needs ``object_yaw`` off: a yawed
object frame would mix the horizontal axes).
"""

from __future__ import annotations

import numpy as np
import torch

from .config import PolicyConfig
from .dp3 import STD_FLOOR
from .equibot import _rot_in, _rot_out
from .equibot_objects import ANCHOR_OBJECT, ANCHOR_START, FIT_CHUNK, ObjectEquiBotEncoder
from .objects import SceneFrame

ANCHOR_PARTNER = 2
KINDS = (ANCHOR_START, ANCHOR_OBJECT, ANCHOR_PARTNER)


class PartnerAnchorEncoder(ObjectEquiBotEncoder):
    """The objects encoder with per-axis anchors, the other arm's TCP among them."""

    def __init__(self, cfg: PolicyConfig, horizon: int, state_dim: int = 26, action_dim: int = 14):
        super().__init__(cfg, horizon, state_dim, action_dim)
        self.register_buffer("anchor_axes", torch.full((horizon, 2, 3), ANCHOR_START, dtype=torch.long))

    def _origins(self, fr: SceneFrame) -> tuple[torch.Tensor, ...]:
        """In R coordinates: start origins (B, 1, 2, 3), object origins (B, 1, 2, 3), and the
        scales (B, 1, 2, 1) of the start, object and partner anchors of each arm."""
        arm = [0, self.objects - 1]
        s_arm = fr.s[:, arm]
        start = _rot_in(fr.R, fr.p0)[:, None]
        obj = _rot_in(fr.R, fr.c[:, arm])[:, None]
        L = fr.L[:, None, None, None].expand(-1, 1, 2, 1)
        return start, obj, L, s_arm[:, None, :, None], s_arm.flip(1)[:, None, :, None]

    def positions_in(self, P: torch.Tensor, fr: SceneFrame, anchor: torch.Tensor) -> torch.Tensor:
        """World TCP positions P (B, K, 2, 3) -> canonical X (B, K, 2, 3) under ``anchor`` (K, 2, 3)."""
        start, obj, L, s_obj, s_partner = self._origins(fr)
        Q = _rot_in(fr.R, P)
        X_start, X_obj, X_partner = (Q - start) / L, (Q - obj) / s_obj, (Q - Q.flip(2)) / s_partner
        return torch.where(anchor == ANCHOR_OBJECT, X_obj, torch.where(anchor == ANCHOR_PARTNER, X_partner, X_start))

    def positions_out(self, X: torch.Tensor, fr: SceneFrame, anchor: torch.Tensor) -> torch.Tensor:
        """Canonical X (B, K, 2, 3) -> world TCP positions (B, K, 2, 3) (inverse of :meth:`positions_in`)."""
        start, obj, L, s_obj, s_partner = self._origins(fr)
        Q = torch.where(anchor == ANCHOR_OBJECT, obj + X * s_obj, start + X * L)
        Q = torch.where(anchor == ANCHOR_PARTNER, Q.flip(2) + X * s_partner, Q)  # the other arm's is final
        return _rot_out(fr.R, Q)

    def actions_in(self, actions: torch.Tensor, fr: SceneFrame) -> torch.Tensor:
        c = self._canonical(actions, fr, self.anchor, self._rot_anchor()).reshape(*actions.shape[:2], 2, 7)
        P = fr.p0[:, None] + actions.reshape(*actions.shape[:2], 2, 7)[..., :3].cumsum(dim=1)
        c = torch.cat([self.positions_in(P, fr, self.anchor_axes), c[..., 3:]], dim=-1).reshape(actions.shape)
        return (c - self.c_mean) / self.c_std

    def actions_out(self, x: torch.Tensor, fr: SceneFrame) -> torch.Tensor:
        out = super().actions_out(x, fr).reshape(*x.shape[:2], 2, 7)  # orientations and grippers
        X = (x * self.c_std + self.c_mean).reshape(*x.shape[:2], 2, 7)[..., :3]
        dp = torch.diff(self.positions_out(X, fr, self.anchor_axes), dim=1, prepend=fr.p0[:, None])
        return torch.cat([dp, out[..., 3:]], dim=-1).reshape(x.shape)

    @torch.no_grad()
    def fit(self, points: np.ndarray, state: np.ndarray, actions: np.ndarray) -> None:
        """The parent's statistics, then the per-axis anchors and their position scales."""
        super().fit(points, state, actions)
        K = actions.shape[1]
        X = {kind: [] for kind in KINDS}
        scale = {kind: [] for kind in KINDS}
        for i in range(0, len(points), FIT_CHUNK):
            p = torch.as_tensor(points[i:i + FIT_CHUNK], dtype=torch.float64)
            st = torch.as_tensor(state[i:i + FIT_CHUNK], dtype=torch.float64)
            ac = torch.as_tensor(actions[i:i + FIT_CHUNK], dtype=torch.float64).reshape(len(p), K, 2, 7)
            fr = self.frame(p, st)
            P = fr.p0[:, None] + ac[..., :3].cumsum(dim=1)
            _, _, L, s_obj, s_partner = self._origins(fr)
            for kind, s in zip(KINDS, (L, s_obj, s_partner)):
                X[kind].append(self.positions_in(P, fr, torch.full((K, 2, 3), kind, dtype=torch.long)))
                scale[kind].append(s[:, 0, :, 0])
        X = {kind: torch.cat(v) for kind, v in X.items()}
        spread = torch.stack([X[kind].var(0, unbiased=False) * torch.cat(scale[kind]).mean(0)[:, None] ** 2
                              for kind in KINDS])  # (3, K, 2, 3): variance in m^2 per kind, step, arm, axis
        self.anchor_axes.copy_(choose_anchors(spread))
        chosen = torch.gather(torch.stack([X[kind] for kind in KINDS]), 0,
                              self.anchor_axes[None, None].expand(1, len(points), -1, -1, -1))[0]
        rms = chosen.pow(2).mean(0).sqrt().clamp_min(STD_FLOOR)  # (K, 2, 3)
        std = self.c_std.reshape(K, 2, 7).clone()
        std[..., :3] = rms.float()
        self.c_std.copy_(std.reshape(K, 14))


def choose_anchors(spread: torch.Tensor) -> torch.Tensor:
    """Anchor (K, 2, 3) of smallest variance ``spread`` (3, K, 2, 3) (start, object, partner);
    at a step and axis where both arms pick the partner, the arm with the larger partner
    variance takes its better other anchor."""
    best = spread.argmin(0)
    both = (best == ANCHOR_PARTNER).all(dim=1, keepdim=True)  # (K, 1, 3)
    worse = spread[ANCHOR_PARTNER].argmax(dim=1, keepdim=True)  # (K, 1, 3): the arm that gives way
    gives_way = both & (torch.arange(2)[None, :, None] == worse)
    return torch.where(gives_way, spread[:ANCHOR_PARTNER].argmin(0), best)
