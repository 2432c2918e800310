"""EquiBot-style encoder with one equivariant encoding per object (``frame="objects"``).

The single learnt frame of :mod:`.equibot` is unstable on a cloud of two separate, nearly
round objects (re-sampling turns it by a median 21 deg, docs/policy.md), and its one
spread mixes the objects' distance with their size. Here (see :mod:`.objects`):

1. The cloud is split into ``cfg.objects`` objects (seeded k-means, equivariant), ordered
   by arm affinity. Each object is centred at its own centroid c_m and divided by its own
   spread s_m, then encoded by the shared vector-neuron stack (k-nearest neighbours and the
   per-block mean stay inside the object): Z_m (C, 3), rotation-equivariant and invariant
   to translation and scale of that object.
2. The rotation R comes from stable equivariant vectors of the (cloud, state) pair, not from
   a learnt head: gravity (from the proprioception) and the horizontal left-to-right arm
   axis. The scale of robot-anchored quantities is the arm distance L.
3. The UNet sees invariants only: R^T Z_m, the TCP rotation columns and gravity in R, the
   openings, each arm's offset to its object R^T(p_a - c_a) / L, every object's position
   R^T(c_m - p_left) / L, size s_m / L and extents along R's axes (min and max relative to
   c_m, / L: height, width, the handle side) (standardised with dataset statistics).
4. Keyposes are predicted as absolute TCP positions relative to an anchor chosen per
   keypose step and arm when fitting (the paper's object / world anchors of the task
   deconstruction): the arm's object (X = R^T(P - c_a) / s_a, so a larger instance moves
   the grasp proportionally) or the arm's start pose (X = R^T(P - p_a) / L), whichever
   has the smaller variance in metres on the training set. Orientations: R^T of the
   rotation from the start pose after each step (``rotations="start"``, composed exactly
   with quaternions, :mod:`.so3`) or of each step's increment w (``"steps"``).
   ``actions_out`` maps X back to world positions and differences them into the world
   (K, 14) actions that :func:`bidemosyn.dataset.features.integrate_actions` executes.
   ``anchors="all"`` adds candidates (``ANCHOR_*``): the other arm's object, the top of
   either object (/ L) and the own object's centroid / L, for steps placed relative to the
   other arm's object (pressing's cup under the spout) or on an object's top (the press).
5. Normalisation subtracts no data mean from X and R^T w (each is divided by its RMS per
   step, arm and dimension): the anchored mean trajectory alone is a strong pouring
   policy, so a mean-subtracting normaliser would hand it to even an untrained network;
   this way the network must produce the trajectory itself. The gripper is standardised.

6. ``object_yaw`` (for objects lying at a yaw, e.g. plugpen's marker and cap): each object
   also has its own frame R_m = R Rz(psi_m), psi_m its horizontal principal axis
   (:func:`.objects.object_yaw`). Its features are R_m^T Z_m (invariant to the object's
   yaw), the invariants gain (cos psi_m, sin psi_m), object-anchored positions become
   Rz(-psi_a) R^T (P - c_a) / s_a, and orientations are the TCP orientation relative to
   its anchor: D_k = F^T W_k R (W_k the rotation from the start after step k, F = R_a for
   an object-anchored step, R for a start-anchored one; with F = R this is the ``start``
   form R^T w). Orientations choose their anchor separately (``rot_anchor``), by the
   smaller angular variance. A grasp that turns with the object is then a constant.

The whole map (cloud, state) -> actions commutes with x -> a G x + t (tested), and with
``object_yaw`` the canonical actions are invariant to a yaw of one object about its own
centroid together with the object-anchored keyposes (tested).
"""

from __future__ import annotations

import numpy as np
import torch
from torch import nn

from .config import PolicyConfig
from .dp3 import STD_FLOOR, _t
from .equibot import _rot_in, _rot_out
from .objects import SceneFrame, scene_frame, world_gravity
from .so3 import aa_to_quat, cumulative, quat_mul, quat_to_aa, steps
from .vn import VNBlock

NEIGHBOURS = 8
FIT_CHUNK = 256
# Keypose anchors (values of the ``anchor`` buffer, stored in checkpoints): origin and scale.
ANCHOR_START = 0       # the arm's start TCP position, / L
ANCHOR_OBJECT = 1      # the arm's own object's centroid c_a, / s_a
ANCHOR_OTHER = 2       # the other arm's object's centroid, / its spread
ANCHOR_TOP = 3         # the top of the arm's own object (c_a + its highest extent along e3), / L, in R
ANCHOR_OTHER_TOP = 4   # the top of the other arm's object, / L, in R
ANCHOR_OBJECT_M = 5    # the arm's own object's centroid, / L: metric offsets (a lift) that do not scale
# With ``object_yaw`` the centroid anchors (1, 2, 5) turn with their object's yaw; the tops stay in
# R (a round object's yaw is noise, and a press from above does not depend on it).
ANCHOR_SETS = {"own": (ANCHOR_START, ANCHOR_OBJECT),
               "all": (ANCHOR_START, ANCHOR_OBJECT, ANCHOR_OTHER, ANCHOR_TOP, ANCHOR_OTHER_TOP, ANCHOR_OBJECT_M)}


class ObjectEquiBotEncoder(nn.Module):
    """points (B, N, 3) world, state (B, 26) -> invariant embedding and :class:`SceneFrame`."""

    def __init__(self, cfg: PolicyConfig, horizon: int, state_dim: int = 26, action_dim: int = 14):
        super().__init__()
        h, M = cfg.encoder_hidden, cfg.objects
        self.objects = M
        self.from_start = cfg.rotations == "start"
        self.blocks = nn.ModuleList([VNBlock(3, h)] + [VNBlock(2 * h, h) for _ in range(cfg.encoder_layers - 1)])
        self.feat_head = nn.Sequential(nn.Linear(M * 3 * h, cfg.obs_dim), nn.LayerNorm(cfg.obs_dim))
        self.extents = cfg.extents
        self.object_yaw = cfg.object_yaw
        self.kinds = ANCHOR_SETS[cfg.anchors]  # the candidates ``fit`` chooses from
        self.clamp = cfg.clamp_invariants
        self.inv_dim = state_dim + ((10 if cfg.extents else 4) + (2 if cfg.object_yaw else 0)) * M
        self.state_mlp = nn.Sequential(nn.Linear(self.inv_dim, cfg.state_embed), nn.ReLU(),
                                       nn.Linear(cfg.state_embed, cfg.state_embed))
        self.out_dim = cfg.obs_dim + cfg.state_embed
        self.register_buffer("inv_mean", torch.zeros(self.inv_dim))
        self.register_buffer("inv_std", torch.ones(self.inv_dim))
        self.register_buffer("anchor", torch.full((horizon, 2), ANCHOR_START, dtype=torch.long))
        self.register_buffer("c_mean", torch.zeros(horizon, action_dim))
        self.register_buffer("c_std", torch.ones(horizon, action_dim))
        if cfg.object_yaw:  # orientations' anchors (K, 2), chosen apart from the positions'
            self.register_buffer("rot_anchor", torch.full((horizon, 2), ANCHOR_START, dtype=torch.long))

    # -- point features -------------------------------------------------------------------
    def frame(self, points: torch.Tensor, state: torch.Tensor, full_points: torch.Tensor | None = None) -> SceneFrame:
        return scene_frame(points, state, self.objects, full_points)

    def vector_features(self, points: torch.Tensor, fr: SceneFrame) -> torch.Tensor:
        """Per-object equivariant features Z (B, M, C, 3)."""
        M = self.objects
        onehot = nn.functional.one_hot(fr.labels, M).to(points.dtype)  # (B, N, M)
        count = onehot.sum(dim=1).clamp_min(1.0)  # (B, M)
        c_pt = torch.gather(fr.c, 1, fr.labels[..., None].expand(-1, -1, 3))
        s_pt = torch.gather(fr.s, 1, fr.labels)
        x = (points - c_pt) / s_pt[..., None]  # each point in its own object's units
        other = (fr.labels[:, :, None] != fr.labels[:, None, :]).to(points.dtype)
        k = min(NEIGHBOURS, x.shape[1])
        idx = (torch.cdist(x, x) + 1e6 * other).topk(k, dim=-1, largest=False).indices  # same object only
        nbr = torch.gather(x[:, None].expand(-1, x.shape[1], -1, -1), 2,
                           idx[..., None].expand(-1, -1, -1, 3)).mean(2)
        f = torch.stack([x, nbr - x, torch.cross(x, nbr, dim=-1)], dim=1).transpose(2, 3)  # (B, 3, 3, N)

        def object_mean(g: torch.Tensor) -> torch.Tensor:  # (B, C, 3, N) -> (B, C, 3, M)
            return torch.einsum("bcin,bnm->bcim", g, onehot) / count[:, None, None]

        f = self.blocks[0](f)
        for block in self.blocks[1:]:
            per_point = torch.einsum("bcim,bnm->bcin", object_mean(f), onehot)
            f = block(torch.cat([f, per_point], dim=1))
        return object_mean(f).permute(0, 3, 1, 2)  # (B, M, C, 3)

    def invariants(self, state: torch.Tensor, fr: SceneFrame) -> torch.Tensor:
        """Raw invariant proprioception and object geometry (B, 26 + 10M; 26 + 4M without extents)."""
        st = state.reshape(-1, 2, 13)
        c_arm = fr.c[:, [0, self.objects - 1]]  # (B, 2, 3): each arm's object
        L = fr.L[:, None, None]
        arm = torch.cat([_rot_in(fr.R, fr.p0 - c_arm) / L, _rot_in(fr.R, st[..., 3:6]), _rot_in(fr.R, st[..., 6:9]),
                         _rot_in(fr.R, world_gravity(state)), st[..., 12:13]], dim=-1)
        geo = [_rot_in(fr.R, fr.c - fr.p0[:, :1]) / L, (fr.s / fr.L[:, None])[..., None]]
        geo += [fr.ext / L] if self.extents else []
        geo += [torch.stack([fr.yaw.cos(), fr.yaw.sin()], dim=-1)] if self.object_yaw else []
        geo = torch.cat(geo, dim=-1)
        return torch.cat([arm.flatten(1), geo.flatten(1)], dim=-1)

    def encode(self, points: torch.Tensor, state: torch.Tensor,
               full_points: torch.Tensor | None = None) -> tuple[torch.Tensor, SceneFrame]:
        """``points`` (B, N, 3) feed the features; the frame comes from ``full_points``
        (B, F, 3), the cloud they were subsampled from, when given."""
        fr = self.frame(points, state, full_points)
        Z = _rot_in(fr.R, self.vector_features(points, fr))  # (B, M, C, 3) in R
        if self.object_yaw:
            Z = _yaw(Z, -fr.yaw[:, :, None])  # R_m^T Z_m: each object in its own frame
        feat = self.feat_head(Z.flatten(1))
        inv = (self.invariants(state, fr) - self.inv_mean) / self.inv_std
        if self.clamp > 0:  # an unseen instance stays inside the training range
            inv = inv.clamp(-self.clamp, self.clamp)
        return torch.cat([feat, self.state_mlp(inv)], dim=-1), fr

    # -- actions --------------------------------------------------------------------------
    def _candidates(self, fr: SceneFrame) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """Origin (B, A, 2, 3), scale (B, A, 2) and yaw (B, A, 2) of every anchor kind
        (A = 6, indexed by the ``ANCHOR_*`` values) for each arm (left, right)."""
        own, other = [0, self.objects - 1], [self.objects - 1, 0]
        top = fr.c + fr.ext[..., 5:6] * fr.R[:, None, :, 2]  # (B, M, 3): highest point along e3
        origin = torch.stack([fr.p0, fr.c[:, own], fr.c[:, other], top[:, own], top[:, other], fr.c[:, own]], dim=1)
        L = fr.L[:, None].expand(-1, 2)
        scale = torch.stack([L, fr.s[:, own], fr.s[:, other], L, L, L], dim=1)
        psi = torch.zeros_like(scale)
        if self.object_yaw:
            zero = psi[:, 0]
            psi = torch.stack([zero, fr.yaw[:, own], fr.yaw[:, other], zero, zero, fr.yaw[:, own]], dim=1)
        return origin, scale, psi

    def _anchors(self, fr: SceneFrame, anchor: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """Origin (B, K, 2, 3), scale (B, K, 2) and yaw (B, K, 2) about e3 of every step's
        and arm's anchor (``anchor`` (K, 2) of ``ANCHOR_*``); the yaw is the anchoring
        object's psi with ``object_yaw``, else 0 (the frame R itself)."""
        origin, scale, psi = self._candidates(fr)
        arm = torch.arange(2, device=anchor.device).expand_as(anchor)
        return origin[:, anchor, arm], scale[:, anchor, arm], psi[:, anchor, arm]

    def _canonical(self, actions: torch.Tensor, fr: SceneFrame, anchor: torch.Tensor,
                   rot_anchor: torch.Tensor | None = None) -> torch.Tensor:
        a = actions.reshape(*actions.shape[:2], 2, 7)
        P = fr.p0[:, None] + a[..., :3].cumsum(dim=1)  # absolute TCP positions (B, K, 2, 3)
        origin, scale, psi = self._anchors(fr, anchor)
        X = _yaw(_rot_in(fr.R, P - origin), -psi) / scale[..., None]
        w = cumulative(a[..., 3:6]) if self.from_start else a[..., 3:6]
        w = _rot_in(fr.R, w)
        if self.object_yaw:  # D = Rz(-psi) R^T W R
            w = _turn(w, -(psi if rot_anchor is None else self._anchors(fr, rot_anchor)[2]))
        return torch.cat([X, w, a[..., 6:7]], dim=-1).reshape(actions.shape)

    def _rot_anchor(self) -> torch.Tensor | None:
        return self.rot_anchor if self.object_yaw else None

    def actions_in(self, actions: torch.Tensor, fr: SceneFrame) -> torch.Tensor:
        """World actions (B, K, 14) -> normalised canonical model space."""
        return (self._canonical(actions, fr, self.anchor, self._rot_anchor()) - self.c_mean) / self.c_std

    def actions_out(self, x: torch.Tensor, fr: SceneFrame) -> torch.Tensor:
        """Model space (B, K, 14) -> world actions."""
        a = (x * self.c_std + self.c_mean).reshape(*x.shape[:2], 2, 7)
        origin, scale, psi = self._anchors(fr, self.anchor)
        P = origin + _rot_out(fr.R, _yaw(a[..., :3], psi)) * scale[..., None]
        dp = torch.diff(P, dim=1, prepend=fr.p0[:, None])
        w = a[..., 3:6]
        if self.object_yaw:
            w = _turn(w, self._anchors(fr, self.rot_anchor)[2])
        w = _rot_out(fr.R, w)
        w = steps(w) if self.from_start else w
        return torch.cat([dp, w, a[..., 6:7]], dim=-1).reshape(x.shape)

    # -- statistics -----------------------------------------------------------------------
    @torch.no_grad()
    def fit(self, points: np.ndarray, state: np.ndarray, actions: np.ndarray) -> None:
        """Anchors and invariant statistics from points (E, P, 3), state (E, 26), actions (E, K, 14)."""
        inv, canon = [], {kind: [] for kind in self.kinds}
        scales = {kind: [] for kind in self.kinds}
        K = actions.shape[1]
        for i in range(0, len(points), FIT_CHUNK):
            p = torch.as_tensor(points[i:i + FIT_CHUNK], dtype=torch.float64)
            st = torch.as_tensor(state[i:i + FIT_CHUNK], dtype=torch.float64)
            ac = torch.as_tensor(actions[i:i + FIT_CHUNK], dtype=torch.float64)
            fr = self.frame(p, st)
            inv.append(self.invariants(st, fr))
            for kind in canon:
                anchor = torch.full((K, 2), kind, dtype=torch.long)
                canon[kind].append(self._canonical(ac, fr, anchor, anchor).reshape(len(p), K, 2, 7))
                scales[kind].append(self._anchors(fr, anchor)[1])
        inv_t = torch.cat(inv)
        self.inv_mean.copy_(inv_t.mean(0).float())
        self.inv_std.copy_(inv_t.std(0, unbiased=False).clamp_min(STD_FLOOR).float())
        kinds = torch.tensor(self.kinds)
        X = torch.stack([torch.cat(canon[kind]) for kind in self.kinds])  # (A, E, K, 2, 7)
        s = torch.stack([torch.cat(scales[kind]).mean(0) for kind in self.kinds])  # (A, K, 2)
        spread = X[..., :3].var(1, unbiased=False).sum(-1) * s**2  # positional variance, m^2
        best = spread.argmin(0)  # (K, 2); ties keep the earlier kind (the start pose first)
        self.anchor.copy_(kinds[best])
        pick = best[None, None, ..., None].expand(1, *X.shape[1:])
        c = X.gather(0, pick)[0]
        if self.object_yaw:  # orientations: the anchor with the smaller angular variance
            rbest = X[..., 3:6].var(1, unbiased=False).sum(-1).argmin(0)
            self.rot_anchor.copy_(kinds[rbest])
            c[..., 3:6] = X.gather(0, rbest[None, None, ..., None].expand(1, *X.shape[1:]))[0][..., 3:6]
        c = c.numpy()
        c = c.reshape(len(points), K, 14)
        # No data mean for the pose parts: scaled only, by their RMS per step, arm and
        # dimension, so that an untrained network (x0 ~ 0) puts every keypose on its anchor
        # and fails; the trajectory itself must be learnt. The gripper is standardised.
        mean = np.zeros((K, 2, 7))
        scale = np.sqrt((c.reshape(-1, K, 2, 7) ** 2).mean(0))
        g = c.reshape(-1, K, 2, 7)[..., 6]
        mean[..., 6], scale[..., 6] = g.mean(0), g.std(0)
        self.c_mean.copy_(_t(mean.reshape(K, 14)))
        self.c_std.copy_(_t(np.maximum(scale.reshape(K, 14), STD_FLOOR)))


def _yaw(v: torch.Tensor, psi: torch.Tensor) -> torch.Tensor:
    """Rz(psi) v for vectors v (..., 3) in R's coordinates and angles psi broadcasting to v[..., 0]."""
    cos, sin = psi.cos(), psi.sin()
    x, y = v[..., 0], v[..., 1]
    return torch.stack([cos * x - sin * y, sin * x + cos * y, v[..., 2]], dim=-1)


def _turn(r: torch.Tensor, psi: torch.Tensor) -> torch.Tensor:
    """Axis-angle of Rz(psi) exp(r) for r (..., 3) (exact, through quaternions)."""
    half = 0.5 * psi
    q = torch.stack([half.cos(), torch.zeros_like(half), torch.zeros_like(half), half.sin()], dim=-1)
    return quat_to_aa(quat_mul(q.expand(*r.shape[:-1], 4), aa_to_quat(r)))
