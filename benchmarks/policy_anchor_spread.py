"""Spread over a dataset of the EquiBot ``objects`` frame's canonical keyposes, per step and arm,
with and without ``object_yaw``: how constant each step is in its anchor's frame.

    PYTHONPATH=src python benchmarks/policy_anchor_spread.py DATASET_DIR [OBJECTS] [own|all]

Prints the chosen anchors (0 = the arm's start pose, 1 = its object, with ``all`` also
2 = the other arm's object, 3 = the top of its object, 4 = the top of the other arm's; see
``equibot_objects.ANCHOR_*``) and the std of the canonical position (mm, scaled back by the
anchor's mean scale) and orientation (deg).
"""

import sys

import numpy as np
import torch

from bidemosyn.policy.config import PolicyConfig
from bidemosyn.policy.data import load_episodes
from bidemosyn.policy.model import BimanualDiffusionPolicy


def main(dataset: str, objects: int = 2, anchors: str = "own") -> None:
    eps = load_episodes(dataset)
    print("episodes", len(eps.points), "K", eps.horizon)
    for kw in (dict(rotations="start"), dict(rotations="start", object_yaw=True)):
        cfg = PolicyConfig(policy="equibot", points=256, encoder_hidden=32, objects=objects, anchors=anchors, **kw)
        m = BimanualDiffusionPolicy(cfg, eps.horizon)
        m.fit_normalizer(eps.points[..., :3], eps.state, eps.actions)
        e = m.encoder.double()
        with torch.no_grad():
            p = torch.as_tensor(eps.points[..., :3], dtype=torch.float64)
            fr = e.frame(p, torch.as_tensor(eps.state, dtype=torch.float64))
            acts = torch.as_tensor(eps.actions, dtype=torch.float64)
            c = e._canonical(acts, fr, e.anchor, e._rot_anchor()).reshape(len(p), -1, 2, 7)
            scale = e._anchors(fr, e.anchor)[1].mean(0)
        pos_mm = (c[..., :3].std(0) * scale[..., None]).norm(dim=-1).numpy() * 1000
        rot_deg = np.rad2deg(c[..., 3:6].std(0).norm(dim=-1).numpy())
        rot_anchor = getattr(e, "rot_anchor", e.anchor)
        print(kw, "anchor", e.anchor.T.tolist(), "rot_anchor", rot_anchor.T.tolist())
        print("  position std mm (left, right):", np.round(pos_mm.T, 1).tolist())
        print("  orientation std deg (left, right):", np.round(rot_deg.T, 1).tolist())


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]) if len(sys.argv) > 2 else 2, sys.argv[3] if len(sys.argv) > 3 else "own")
