"""Inference API used by the evaluation (``twin eval``) and by deployment.

    policy = Policy.load(run_dir)                    # EMA weights, CPU by default
    actions = policy.predict(cloud, state, seed=0)   # (N, 6|3) world cloud, (26,) -> (K, 14)
    keyposes = policy.predict_keyposes(cloud, start_keypose, seed=0)  # world-frame Keyposes

The output is the network's own prediction; nothing is looked up or substituted.
"""

from __future__ import annotations

import contextlib
import warnings
from pathlib import Path

import numpy as np

from ..demo import ArmState, Keypose
from ..errors import InputError
from ..dataset.features import PROPRIO_DIM, STATE_DIM, integrate_actions, keypose_state, proprio_to_pose
from ._torch import require_torch
from .checkpoint import checkpoint_path, load_checkpoint
from .config import TrainConfig


def keypose_from_state(state: np.ndarray) -> Keypose:
    """The start keypose described by a (26,) state (gripper closed when opening < 0.5)."""
    arms = []
    for i in range(2):
        p = state[i * PROPRIO_DIM:(i + 1) * PROPRIO_DIM]
        arms.append(ArmState(proprio_to_pose(p), int(p[12] < 0.5)))
    return Keypose(0.0, arms[0], arms[1])


@contextlib.contextmanager
def _no_onednn():
    """Plain ATen kernels for the tiny batch-1 convolutions: ~20% faster than oneDNN here."""
    import torch

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        with torch.backends.mkldnn.flags(enabled=False):
            yield


class Policy:
    """A trained policy (EMA weights) ready to predict K bimanual keypose actions."""

    def __init__(self, model, config: TrainConfig, horizon: int, task: str, path: Path, device: str = "cpu"):
        self.model, self.config, self.horizon, self.task, self.path = model, config, horizon, task, path
        self.device = device

    @classmethod
    def load(cls, run_dir: str | Path, device: str = "cpu", weights: str = "ema") -> "Policy":
        """Load ``RUN_DIR/checkpoint.pt``; ``weights`` is ``ema`` (default) or ``model``."""
        require_torch("loading a policy")
        from .model import BimanualDiffusionPolicy

        if weights not in ("ema", "model"):
            raise InputError(f"weights must be 'ema' or 'model', got {weights!r}", field="weights")
        data = load_checkpoint(run_dir, map_location=device)
        cfg = TrainConfig.from_json(data["train_config"])
        model = BimanualDiffusionPolicy(cfg.policy, int(data["horizon"]))
        model.load_state_dict(data[weights])
        model.to(device).eval()
        return cls(model, cfg, int(data["horizon"]), str(data.get("task", "")), checkpoint_path(run_dir), device)

    def predict(self, point_cloud: np.ndarray, state: np.ndarray, seed: int = 0) -> np.ndarray:
        """Actions (K, 14) from a world-frame object cloud (N, 6) or (N, 3) and a (26,) state.

        The cloud is subsampled to the trained point count with ``seed``, which also seeds
        the DDIM start noise, so a call is deterministic given its inputs.
        """
        import torch

        from .sampling import subsample

        pc = np.asarray(point_cloud, np.float32)
        st = np.asarray(state, np.float32)
        if pc.ndim != 2 or pc.shape[1] not in (3, 6) or len(pc) == 0:
            raise InputError(f"point_cloud must have shape (N, 3) or (N, 6) with N > 0, got {pc.shape}",
                             field="point_cloud")
        if st.shape != (STATE_DIM,):
            raise InputError(f"state must have shape ({STATE_DIM},), got {st.shape}", field="state")
        if not (np.all(np.isfinite(pc)) and np.all(np.isfinite(st))):
            raise InputError("point_cloud and state must be finite", field="point_cloud")
        gen = torch.Generator(device=self.device).manual_seed(int(seed))
        with torch.inference_mode(), _no_onednn():
            full = torch.as_tensor(pc[None, :, :3], device=self.device)
            pts = subsample(full, self.config.policy.points, gen)
            out = self.model.sample(pts, torch.as_tensor(st[None], device=self.device), gen, full_points=full)
        return out[0].cpu().numpy().astype(np.float64)

    def predict_keyposes(self, point_cloud: np.ndarray, start: Keypose, seed: int = 0,
                         openings: tuple[float, float] | None = None) -> list[Keypose]:
        """World-frame keyposes: predict from ``start``'s state, then ``integrate_actions``."""
        actions = self.predict(point_cloud, keypose_state(start, openings), seed)
        return integrate_actions(start, actions)
