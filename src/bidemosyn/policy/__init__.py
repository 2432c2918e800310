"""Bimanual diffusion policies (section III, appendix C): DP3-style and EquiBot-style.

Light to import: torch loads only when a model is built, trained or loaded. Public API:

- :class:`~bidemosyn.policy.config.PolicyConfig`, :class:`~bidemosyn.policy.config.TrainConfig`
- :func:`~bidemosyn.policy.train.train` (``bidemosyn train``)
- :class:`~bidemosyn.policy.inference.Policy` (``Policy.load(run_dir).predict(...)``)
- :func:`~bidemosyn.policy.synthetic.write_synthetic_dp3` (a learnable DP3 zarr for tests)
"""

from .config import POLICIES, SCHEDULES, PolicyConfig, TrainConfig, schedule_defaults
from .inference import Policy, keypose_from_state  # torch-free at import time

__all__ = ["POLICIES", "SCHEDULES", "Policy", "PolicyConfig", "TrainConfig", "keypose_from_state", "schedule_defaults"]
