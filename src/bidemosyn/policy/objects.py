"""Per-object decomposition of a task cloud and the robot-anchored canonical frame.

Everything here is a function of the (cloud, start state) pair that commutes with a
similarity transform ``x -> a G x + t`` applied to the scene (cloud, TCP poses and gravity
together), and none of it is learnt, so it does not turn when the cloud is re-sampled:

- :func:`split_objects`: k-means into ``M`` objects. The seeds are chosen geometrically
  (the point farthest from the centroid, then farthest-point from the seeds), so the
  labels are SIM(3)-equivariant (distances only scale); Lloyd iterations refine them.
- Arm order: objects sorted by their *arm affinity* ``|c - p_right| - |c - p_left|`` (the
  start TCP positions), so object 0 is the left arm's and object M-1 the right arm's.
- :func:`scene_frame`: object centroids c_m (B, M, 3) and spreads s_m (B, M) (RMS
  distance of the object's points to c_m), the arm distance L = |p_left - p_right| (the
  scale of robot-anchored quantities) and the rotation R (B, 3, 3) with columns
  e1 = horizontal part of p_right - p_left, e2 = up x e1, e3 = up (gravity from the state).
- :func:`object_yaw`: the angle psi_m of each object's horizontal principal axis in R's
  (e1, e2) plane, in (-pi/2, pi/2] (the axis is signed towards +e1, so an elongated object
  lying across the arms has a stable yaw; a round one has none, so it is used only with
  ``object_yaw``). An object's own frame is R_m = R Rz(psi_m).
"""

from __future__ import annotations

from typing import NamedTuple

import torch

from .vn import EPS

LLOYD_ITERATIONS = 8


class SceneFrame(NamedTuple):
    """Canonical quantities of a batch (all world frame, metres).

    Attributes:
        c: object centroids (B, M, 3), in arm order (0 = left arm's object).
        s: object spreads (B, M).
        labels: object index per point (B, N), in arm order.
        p0: start TCP positions (B, 2, 3) (left, right).
        L: arm distance (B,).
        R: canonical rotation (B, 3, 3), columns in world coordinates.
        ext: object extents (B, M, 6): min and max of each object's points along R's axes,
            relative to its centroid (metres).
        yaw: psi_m (B, M) (radians) of each object's horizontal principal axis about e3,
            from e1 (:func:`object_yaw`).
    """

    c: torch.Tensor
    s: torch.Tensor
    labels: torch.Tensor
    p0: torch.Tensor
    L: torch.Tensor
    R: torch.Tensor
    ext: torch.Tensor
    yaw: torch.Tensor


def split_objects(points: torch.Tensor, objects: int) -> torch.Tensor:
    """Object labels (B, N) in [0, objects) of points (B, N, 3), by seeded k-means."""
    B, N, _ = points.shape
    if objects == 1:
        return torch.zeros(B, N, dtype=torch.long, device=points.device)
    centre = points.mean(dim=1, keepdim=True)
    first = (points - centre).norm(dim=-1).argmax(dim=1)
    seeds = [points[torch.arange(B), first]]
    d = (points - seeds[0][:, None]).norm(dim=-1)
    for _ in range(objects - 1):
        nxt = d.argmax(dim=1)
        seeds.append(points[torch.arange(B), nxt])
        d = torch.minimum(d, (points - seeds[-1][:, None]).norm(dim=-1))
    cent = torch.stack(seeds, dim=1)  # (B, M, 3)
    for _ in range(LLOYD_ITERATIONS):
        labels = torch.cdist(points, cent).argmin(dim=-1)
        onehot = torch.nn.functional.one_hot(labels, objects).to(points.dtype)  # (B, N, M)
        count = onehot.sum(dim=1)  # (B, M)
        new = torch.einsum("bnm,bni->bmi", onehot, points) / count.clamp_min(1.0)[..., None]
        cent = torch.where(count[..., None] > 0, new, cent)  # an empty cluster keeps its seed
    return torch.cdist(points, cent).argmin(dim=-1)


def object_stats(points: torch.Tensor, labels: torch.Tensor, objects: int) -> tuple[torch.Tensor, torch.Tensor]:
    """Centroids (B, M, 3) and RMS spreads (B, M) of each labelled object."""
    onehot = torch.nn.functional.one_hot(labels, objects).to(points.dtype)
    count = onehot.sum(dim=1).clamp_min(1.0)
    c = torch.einsum("bnm,bni->bmi", onehot, points) / count[..., None]
    d2 = (points[:, :, None] - c[:, None]).pow(2).sum(-1)  # (B, N, M)
    s = ((onehot * d2).sum(dim=1) / count).sqrt().clamp_min(EPS)
    return c, s


def world_gravity(state: torch.Tensor) -> torch.Tensor:
    """Gravity direction (B, 2, 3) in world coordinates from each arm's 13-D proprioception
    (TCP rotation columns 3:6, 6:9 and gravity in the TCP frame 9:12)."""
    st = state.reshape(-1, 2, 13)
    c0, c1 = st[..., 3:6], st[..., 6:9]
    c2 = torch.cross(c0, c1, dim=-1)
    g = st[..., 9:12]
    return g[..., :1] * c0 + g[..., 1:2] * c1 + g[..., 2:3] * c2


def robot_rotation(state: torch.Tensor) -> torch.Tensor:
    """R (B, 3, 3): e3 = up (minus the left arm's gravity), e1 = horizontal p_right - p_left."""
    st = state.reshape(-1, 2, 13)
    g = world_gravity(state)[:, 0]
    up = -g / g.norm(dim=-1, keepdim=True).clamp_min(EPS)
    v = st[:, 1, :3] - st[:, 0, :3]
    h = v - (v * up).sum(-1, keepdim=True) * up
    e1 = h / h.norm(dim=-1, keepdim=True).clamp_min(EPS)  # exact: scale-invariant
    return torch.stack([e1, torch.cross(up, e1, dim=-1), up], dim=-1)


def scene_frame(points: torch.Tensor, state: torch.Tensor, objects: int,
                full_points: torch.Tensor | None = None) -> SceneFrame:
    """The :class:`SceneFrame` of points (B, N, 3) and start states (B, 26).

    With ``full_points`` (B, F, 3) (the whole cloud ``points`` was subsampled from), the
    objects, centroids and spreads come from it, which makes them independent of the
    subsample; ``labels`` are then the nearest centroid of each of ``points``.
    """
    full = points if full_points is None else full_points
    labels = split_objects(full, objects)
    c, s = object_stats(full, labels, objects)
    R = robot_rotation(state)
    ext = object_extents(full, labels, c, R, objects)
    yaw = object_yaw(full, labels, c, R, objects)
    if full_points is not None:
        labels = torch.cdist(points, c).argmin(dim=-1)
    p0 = state.reshape(-1, 2, 13)[..., :3]
    affinity = (c - p0[:, 1:2]).norm(dim=-1) - (c - p0[:, 0:1]).norm(dim=-1)  # (B, M): larger = left
    order = affinity.argsort(dim=1, descending=True)  # arm order -> old label
    rank = order.argsort(dim=1)  # old label -> arm order
    labels = torch.gather(rank, 1, labels)
    c = torch.gather(c, 1, order[..., None].expand(-1, -1, 3))
    s = torch.gather(s, 1, order)
    ext = torch.gather(ext, 1, order[..., None].expand(-1, -1, 6))
    yaw = torch.gather(yaw, 1, order)
    L = (p0[:, 0] - p0[:, 1]).norm(dim=-1).clamp_min(EPS)
    return SceneFrame(c, s, labels, p0, L, R, ext, yaw)


def object_extents(points: torch.Tensor, labels: torch.Tensor, c: torch.Tensor, R: torch.Tensor,
                   objects: int) -> torch.Tensor:
    """Min and max (B, M, 6) of each object's points along R's axes, relative to its centroid."""
    local = torch.einsum("bij,bni->bnj", R, points)  # coordinates along e1, e2, e3
    c_local = torch.einsum("bij,bmi->bmj", R, c)
    mine = (labels[..., None] == torch.arange(objects, device=points.device))[..., None]  # (B, N, M, 1)
    big = torch.finfo(points.dtype).max
    lo = torch.where(mine, local[:, :, None], big).amin(dim=1)
    hi = torch.where(mine, local[:, :, None], -big).amax(dim=1)
    return torch.cat([lo - c_local, hi - c_local], dim=-1)


def object_yaw(points: torch.Tensor, labels: torch.Tensor, c: torch.Tensor, R: torch.Tensor,
               objects: int) -> torch.Tensor:
    """psi (B, M) in (-pi/2, pi/2]: the direction of each object's largest horizontal spread
    (principal axis of its points' (e1, e2) coordinates), measured from e1 about e3.

    psi = atan2(2 Sxy, Sxx - Syy) / 2 for the object's 2x2 horizontal covariance S: it is
    invariant to translation, scale and rotation of the whole scene (S is expressed in R)
    and follows a yaw of the object alone, as long as its axis stays within 90 deg of e1.
    """
    onehot = torch.nn.functional.one_hot(labels, objects).to(points.dtype)  # (B, N, M)
    count = onehot.sum(dim=1).clamp_min(1.0)
    local = torch.einsum("bij,bni->bnj", R[..., :2], points)[:, :, None] \
        - torch.einsum("bij,bmi->bmj", R[..., :2], c)[:, None]  # (B, N, M, 2)
    cov = torch.einsum("bnm,bnmi,bnmj->bmij", onehot, local, local) / count[..., None, None]
    return 0.5 * torch.atan2(2.0 * cov[..., 0, 1], cov[..., 0, 0] - cov[..., 1, 1])
