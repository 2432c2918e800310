"""Typed, validated configuration of a policy (architecture) and of its training run.

Both are frozen dataclasses checked in ``__post_init__``; a bad value raises
:class:`~bidemosyn.errors.InputError` that names the field and says how to fix it.
``schedule_defaults`` gives the two built-in schedules: ``fast`` (fits 1000 demos in
30 minutes on a 2-core CPU, see docs/policy.md) and ``paper`` (appendix C: 1024 points,
500 epochs, batch 64, EquiBot encoder hidden 128).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, fields
from typing import Any

from ..errors import InputError, UnknownNameError

POLICIES = ("dp3", "equibot")
FRAMES = ("objects", "sim3", "gravity", "translation")
ROTATIONS = ("start", "steps")
ANCHORS = ("own", "all")
SCHEDULES = ("fast", "paper")
DEVICES = ("cpu", "cuda")


def _positive(name: str, value: float, hint: str = "") -> None:
    if not value > 0 or not math.isfinite(value):
        raise InputError(f"must be > 0 and finite, got {value}{'; ' + hint if hint else ''}", field=name)


LIMITS = {
    "points": 65536, "encoder_hidden": 4096, "encoder_layers": 64, "obs_dim": 4096, "state_embed": 4096,
    "arm_channels": 4096, "fused_channels": 8192, "diffusion_steps": 10000, "objects": 64,
    "epochs": 100_000, "batch_size": 65536, "warmup_steps": 10_000_000, "checkpoint_every": 100_000,
    "threads": 1024,
}
"""The largest value of each size setting (a count; the field help states it): a size beyond it
would only run the machine out of memory or time, so it is refused before any work starts."""


def _types(obj: Any) -> None:
    """Every field of the dataclass ``obj`` of its declared scalar type (bool, int, float, str)
    and within :data:`LIMITS`; numbers finite."""
    for f in fields(obj):
        value, tp = getattr(obj, f.name), f.type
        if tp in ("int", int) and (not isinstance(value, int) or isinstance(value, bool)):
            raise InputError(f"expected an integer, got {value!r}", field=f.name)
        if tp in ("float", float):
            if not isinstance(value, (int, float)) or isinstance(value, bool) or not math.isfinite(value):
                raise InputError(f"expected a finite number, got {value!r}", field=f.name)
        if f.name in LIMITS and value > LIMITS[f.name]:
            raise InputError(f"must be at most {LIMITS[f.name]}, got {value}", field=f.name)


@dataclass(frozen=True)
class PolicyConfig:
    """Architecture and diffusion settings (stored in every checkpoint).

    Attributes:
        policy: ``dp3`` (PointNet MLP encoder) or ``equibot`` (SIM(3)-equivariant encoder).
        points: object points fed to the encoder per sample (subsampled from the cloud).
        encoder_hidden: PointNet base width (dp3) or vector-neuron channels (equibot).
        encoder_layers: equivariant layers (equibot; appendix C uses 4).
        obs_dim: size of the point-cloud embedding.
        state_embed: output size of the 2-layer proprioception MLP.
        arm_channels: UNet channels per arm in the early, per-arm stage.
        fused_channels: UNet channels in the deeper stage that fuses both arms.
        diffusion_steps: training noise levels of the cosine schedule.
        inference_steps: DDIM steps at inference (appendix C: 8).
        rho: coordination strength of Eq. 1, in [0, 1].
        length_scale: temporal smoothness of the per-arm blocks, in keypose steps.
        jitter: diagonal added to Sigma; bounds the Mahalanobis weight W = Sigma^-1.
        frame: EquiBot's canonical frame: ``objects`` (default: one equivariant encoding per
            object, rotation from gravity and the arm axis, keyposes anchored per step on the
            arm's object or start pose; :mod:`.equibot_objects`), ``sim3`` (one frame learnt
            from the whole cloud, full SIM(3) equivariance), ``gravity`` (z up, yaw learnt:
            equivariant to rotations about gravity), ``translation`` (no rotation:
            equivariant to translation and scale).
        objects: objects the ``objects`` frame splits the cloud into (the task's object
            count; the first is the left arm's, the last the right arm's).
        rotations: how the ``objects`` frame predicts orientations: ``steps`` (default:
            each step's axis-angle increment) or ``start`` (the rotation from the start pose
            after each step, so errors do not accumulate over the K steps).
        extents: the ``objects`` frame also feeds each object's extents along the canonical
            axes. ``start`` + extents had the lower offline error but scored 5/20 against
            11/20 OOD in the twin (docs/results.md), hence the defaults.
        object_yaw: the ``objects`` frame also gives every object its own yaw (horizontal
            principal axis) and expresses object-anchored keyposes in it (needs
            ``rotations="start"``; for objects lying at a yaw, e.g. plugpen).
        anchors: the candidate anchors of the ``objects`` frame's keyposes (chosen per step
            and arm by the smaller spread on the training set): ``own`` (default: the arm's
            start pose or its own object's centroid) or ``all`` (also the other arm's
            object and the top of either object: for steps placed relative to the other
            arm's object, e.g. pressing's cup under the bottle's spout, or on an object's
            top, e.g. pressing's pump head; :mod:`.equibot_objects`).
        clamp_invariants: the ``objects`` frame clips its standardised invariants (object
            positions, sizes, proprioception) to +-this many training-set standard
            deviations (0 = off, the default): an unseen, larger instance then cannot push
            the network beyond the training range (inserting's held-out marker sits at
            +3-4 sigma in size).
    """

    policy: str = field(default="dp3", metadata={"help": "dp3 | equibot"})
    points: int = field(default=512, metadata={"help": "Points per cloud fed to the encoder, 1 to 65536."})
    encoder_hidden: int = field(default=64, metadata={
        "help": "dp3: PointNet base width; equibot: vector-neuron channels; 1 to 4096."})
    encoder_layers: int = field(default=4, metadata={"help": "Equivariant layers (equibot), 1 to 64."})
    obs_dim: int = field(default=128, metadata={"help": "Size of the point-cloud embedding, 1 to 4096."})
    state_embed: int = field(default=64, metadata={"help": "Output size of the proprioception MLP, 1 to 4096."})
    arm_channels: int = field(default=32, metadata={
        "help": "UNet channels per arm in the early, per-arm stage (a multiple of 4, up to 4096)."})
    fused_channels: int = field(default=128, metadata={
        "help": "UNet channels in the deeper stage that fuses both arms (a multiple of 8, up to 8192)."})
    diffusion_steps: int = field(default=100, metadata={"help": "Training noise levels (cosine schedule), 1 to 10000."})
    inference_steps: int = field(default=8, metadata={"help": "DDIM steps at inference (<= diffusion steps)."})
    rho: float = field(default=0.5, metadata={
        "help": "Coordination strength of the noise covariance, in [0, 1]."})
    length_scale: float = field(default=1.0, metadata={
        "help": "Temporal smoothness of the per-arm noise blocks, in keypose steps."})
    jitter: float = field(default=0.05, metadata={
        "help": "Diagonal added to the noise covariance (> 0: bounds the Mahalanobis weight)."})
    frame: str = field(default="objects", metadata={
        "help": "EquiBot canonical frame: objects | sim3 | gravity | translation."})
    objects: int = field(default=2, metadata={"help": "Objects in the cloud (EquiBot --frame objects), 1 to 64."})
    rotations: str = field(default="steps", metadata={"help": "EquiBot objects: orientations as steps | start."})
    extents: bool = field(default=False, metadata={"help": "EquiBot objects: feed the objects' extents."})
    object_yaw: bool = field(default=False, metadata={
        "help": "EquiBot objects: each object's own yaw (principal axis) for its keyposes; needs --rotations start."})
    anchors: str = field(default="own", metadata={
        "help": "EquiBot objects: keypose anchors own (start pose, own object) | all (also the other arm's "
                "object and the objects' tops)."})
    clamp_invariants: float = field(default=0.0, metadata={
        "help": "EquiBot objects: clip the standardised invariants to +-Z training std (0 = off)."})

    def __post_init__(self) -> None:
        _types(self)
        if self.policy not in POLICIES:
            raise UnknownNameError("policy", self.policy, POLICIES)
        if self.frame not in FRAMES:
            raise UnknownNameError("frame", self.frame, FRAMES)
        if self.rotations not in ROTATIONS:
            raise UnknownNameError("rotations", self.rotations, ROTATIONS)
        if self.anchors not in ANCHORS:
            raise UnknownNameError("anchors", self.anchors, ANCHORS)
        for name in ("points", "encoder_hidden", "encoder_layers", "obs_dim", "state_embed",
                     "fused_channels", "diffusion_steps", "inference_steps", "objects"):
            _positive(name, getattr(self, name))
        if self.arm_channels <= 0 or self.arm_channels % 4:
            raise InputError(f"must be a positive multiple of 4 (GroupNorm groups stay inside one arm), "
                             f"got {self.arm_channels}", field="arm_channels")
        if self.fused_channels % 8:
            raise InputError(f"must be a multiple of 8, got {self.fused_channels}", field="fused_channels")
        if self.inference_steps > self.diffusion_steps:
            raise InputError(f"must be <= diffusion_steps ({self.diffusion_steps}), got {self.inference_steps}",
                             field="inference_steps")
        if not 0.0 <= self.rho <= 1.0:
            raise InputError(f"coordination strength must lie in [0, 1], got {self.rho}", field="rho")
        if self.object_yaw and (self.frame != "objects" or self.rotations != "start"):
            raise InputError(f"needs frame='objects' and rotations='start' (orientations relative to the "
                             f"object's frame), got frame={self.frame!r}, rotations={self.rotations!r}",
                             field="object_yaw")
        if self.clamp_invariants < 0:
            raise InputError(f"must be >= 0 (0 = off), got {self.clamp_invariants}", field="clamp_invariants")
        _positive("length_scale", self.length_scale)
        _positive("jitter", self.jitter, "a positive diagonal keeps Sigma invertible even at rho = 1")

    def to_json(self) -> dict[str, Any]:
        return asdict(self)


@dataclass(frozen=True)
class TrainConfig:
    """One training run.

    Attributes:
        epochs: passes over the episodes (one sample per episode: observation horizon 1).
        batch_size: samples per optimiser step.
        lr: peak AdamW learning rate (linear warm-up, cosine decay to 10%).
        weight_decay: AdamW weight decay.
        ema_decay: maximum EMA decay of the weights used for inference.
        warmup_steps: learning-rate warm-up steps.
        grad_clip: gradient-norm clip.
        checkpoint_every: epochs between checkpoints (the last epoch always writes one).
        seed: seeds initialisation, shuffling, point subsampling and noise.
        device: ``cpu`` or ``cuda``.
        threads: torch CPU threads; 0 = auto (:func:`auto_threads`).
        policy: the architecture.
    """

    epochs: int = field(default=150, metadata={"help": "Total epochs, 1 to 100000."})
    batch_size: int = field(default=32, metadata={"help": "Samples per optimiser step, 1 to 65536."})
    lr: float = field(default=1e-3, metadata={"help": "Peak AdamW learning rate (linear warm-up, cosine decay), > 0 and finite."})
    weight_decay: float = field(default=1e-6, metadata={"help": "AdamW weight decay."})
    ema_decay: float = field(default=0.995, metadata={
        "help": "Maximum EMA decay of the weights used for inference, in [0, 1)."})
    warmup_steps: int = field(default=50, metadata={"help": "Learning-rate warm-up steps, 0 to 10000000."})
    grad_clip: float = field(default=1.0, metadata={"help": "Gradient-norm clip, > 0 and finite."})
    checkpoint_every: int = field(default=25, metadata={
        "help": "Epochs between checkpoints (the last epoch always writes one)."})
    seed: int = field(default=0, metadata={"help": "Seed of initialisation, shuffling, point subsampling and noise."})
    device: str = field(default="cpu", metadata={"help": "cpu | cuda"})
    threads: int = field(default=0, metadata={"help": "torch CPU threads, 0 to 1024 (0 = the cores not busy)."})
    policy: PolicyConfig = field(default_factory=PolicyConfig)

    def __post_init__(self) -> None:
        _types(self)
        for name in ("epochs", "batch_size", "lr", "checkpoint_every", "grad_clip"):
            _positive(name, getattr(self, name))
        if self.threads < 0:
            raise InputError(f"must be >= 0 (0 = auto), got {self.threads}", field="threads")
        if self.warmup_steps < 0 or self.weight_decay < 0:
            raise InputError("warmup_steps and weight_decay must be >= 0", field="warmup_steps")
        if not 0.0 <= self.ema_decay < 1.0:
            raise InputError(f"must lie in [0, 1), got {self.ema_decay}", field="ema_decay")
        if self.device not in DEVICES:
            raise UnknownNameError("device", self.device, DEVICES)

    def to_json(self) -> dict[str, Any]:
        out = asdict(self)
        out["policy"] = self.policy.to_json()
        return out

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> "TrainConfig":
        data = dict(data)
        pol = dict(data["policy"])
        pol.setdefault("rotations", "steps")  # the representations before the fields existed
        pol.setdefault("extents", False)
        pol.setdefault("object_yaw", False)
        pol.setdefault("anchors", "own")
        pol.setdefault("clamp_invariants", 0.0)
        data["policy"] = PolicyConfig(**pol)
        return cls(**data)


def auto_threads() -> int:
    """CPU threads for training: the cores not already busy (1-minute load average), >= 1.

    On a shared machine two OpenMP threads that keep getting descheduled spin-wait on each
    other; a busy 2-core machine trains 3-8x faster with one thread (docs/policy.md).
    """
    import os

    cores = os.cpu_count() or 1
    try:
        load = os.getloadavg()[0]
    except OSError:
        load = 0.0
    return max(1, min(cores, int(round(cores - load))))


FAST_SAMPLE_BUDGET = 150_000  # 150 epochs of 1000 demos: <= 30 min on the 2-core CPU
MAX_EPOCHS = 1000


def epochs_for(schedule: str, policy: str, episodes: int | None) -> int:
    """Default epochs. ``fast`` spends a fixed sample budget, so a smaller dataset gets more
    epochs (same wall time): ``clamp(ceil(150000 / episodes), 150, 1000)``."""
    base = schedule_defaults(schedule, policy)["epochs"]
    if schedule != "fast" or not episodes:
        return base
    return int(min(MAX_EPOCHS, max(base, -(-FAST_SAMPLE_BUDGET // episodes))))


def schedule_defaults(schedule: str, policy: str) -> dict[str, Any]:
    """Default ``points``, ``epochs``, ``batch_size`` and ``encoder_hidden`` of a schedule
    (``epochs`` for 1000 demos; see :func:`epochs_for`)."""
    if schedule not in SCHEDULES:
        raise UnknownNameError("schedule", schedule, SCHEDULES)
    if policy not in POLICIES:
        raise UnknownNameError("policy", policy, POLICIES)
    if schedule == "paper":  # DP3 keeps its own 64-128-256 PointNet; EquiBot hidden 128 (appendix C)
        return {"points": 1024, "epochs": 500, "batch_size": 64, "encoder_hidden": 64 if policy == "dp3" else 128}
    # fast: measured on the 2-core CPU (docs/policy.md), 1000 demos in <= 30 minutes.
    if policy == "dp3":
        return {"points": 512, "epochs": 150, "batch_size": 32, "encoder_hidden": 64}
    return {"points": 256, "epochs": 150, "batch_size": 32, "encoder_hidden": 32}
