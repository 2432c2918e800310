"""The peer's two tasks: scene file, objects (body, free joint, size, the arm that grasps
first), scene sampler and reward (``gym_aloha.tasks.sim``)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from ...errors import UnknownNameError
from .peer_import import peer_module


@dataclass(frozen=True)
class PeerObject:
    """A task object of the peer's scene: ``name`` (demo and gt key), its MuJoCo body and free
    joint, its size (l, w, h) in metres and the arm that grasps it first."""

    name: str
    body: str
    joint: str
    size: tuple[float, float, float]
    arm: str
    category: str = "box"


@dataclass(frozen=True)
class PeerTask:
    """``xml``: the joint-controlled scene in gym_aloha/assets; ``task_class``: the name of the
    dm_control task in gym_aloha.tasks.sim whose ``get_reward`` judges success."""

    name: str
    xml: str
    objects: tuple[PeerObject, ...]
    task_class: str

    def sample(self, seed: int) -> dict[str, np.ndarray]:
        """The peer's own scene sampler: object name -> pose7 (position, wxyz) before settling."""
        utils = peer_module("utils")
        if self.name == "insertion":
            peg, socket = utils.sample_insertion_pose(seed)
            return {"peg": np.asarray(peg, float), "socket": np.asarray(socket, float)}
        return {"box": np.asarray(utils.sample_box_pose(seed), float)}

    def reward_task(self) -> Any:
        """The peer's task object (``max_reward``, ``get_reward(physics)``)."""
        sim = peer_module("tasks.sim")
        cls: Callable[[], Any] = getattr(sim, self.task_class)
        return cls()


TASKS: dict[str, PeerTask] = {
    "insertion": PeerTask(
        "insertion", "bimanual_viperx_insertion.xml",
        (PeerObject("peg", "peg", "red_peg_joint", (0.12, 0.02, 0.02), "right"),
         PeerObject("socket", "socket", "blue_socket_joint", (0.12, 0.044, 0.044), "left")),
        "InsertionTask"),
    "transfer-cube": PeerTask(
        "transfer-cube", "bimanual_viperx_transfer_cube.xml",
        (PeerObject("box", "box", "red_box_joint", (0.04, 0.04, 0.04), "right"),),
        "TransferCubeTask"),
}


def get_peer_task(name: str) -> PeerTask:
    if name not in TASKS:
        raise UnknownNameError("gym-aloha task", name, sorted(TASKS))
    return TASKS[name]
