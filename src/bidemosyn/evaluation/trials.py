"""``twin eval``: run a policy (or the training-free baseline) in re-placed twin scenes.

Per trial: sample a scene over the task's grid and split, render its capture with the
robot at home, perceive the objects (the same segmentation and cloud as synthesis), let the
predictor produce world-frame keyposes, execute them with the platform's own IK, and judge
success from physical state. Failures get one of the paper's five types
(:mod:`.failures`), decided against ground truth that the predictor never sees.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from typing import NamedTuple

from ..demo import ARMS, ArmState, Keypose
from ..errors import BiDemoSynError
from ..perception import ObjectSpec, perceive
from ..policy import Policy
from ..robot import RobotModel
from ..synthesize import SynthesisConfig
from ..synthesize.pipeline import object_cloud
from ..synthesize.run import build_synthesizer
from ..twin.executor import execute
from ..twin.oracle import demo_reference, retarget
from ..twin.sampler import sample_scenes
from ..twin.scene import build_scene
from ..twin.sensors import SensorModel, sense_capture
from ..twin.tasks import get_task
from ..workcell import load_workcell
from .failures import FailureTolerances, execution_failure, grasp_failure, perception_failed


class Outcome(NamedTuple):
    trial: int
    success: bool
    failure: str | None
    detail: str

    def to_json(self) -> dict:
        return {"trial": self.trial, "success": self.success, "failure": self.failure, "detail": self.detail}


class Observation(NamedTuple):
    """What a predictor gets: the capture, its perceived objects, and the start keypose."""

    capture: object
    estimates: dict
    start: Keypose


Predictor = Callable[[Observation, int], list[Keypose]]


def object_specs_of(task) -> list:
    """Perception specs from the twin task's category-level object descriptions."""
    return [ObjectSpec(o.name, o.prompt, o.category, o.arm.value, o.symmetry, o.rests) for o in task.objects]


def demo_sized(specs: list, task, platform: str, workcell, seed: int) -> list:
    """``specs`` with the sizes (``ObjectSpec.size``) perceived in the demo's scene (its
    clean render): among distractors the segmenter then takes the object like the demo's
    rather than a look-alike (docs/perception.md, *Segmenters*)."""
    demo = perceive(sense_capture(build_scene(task, platform=platform), None, {"task": task.name}), specs, "classic",
                    workcell=workcell, seed=seed)
    return [replace(s, size=tuple(float(v) for v in demo[s.name].size)) for s in specs]


def policy_predictor(run_dir, points: int = 1024, state_platform: str = "primary") -> Predictor:
    """The trained policy: cloud + start state in, K world-frame keyposes out.

    The state is the start of the platform the policy was trained on (``state_platform``,
    its home), so a policy runs unchanged on another embodiment: only its predicted
    world-frame TCP poses travel, through the new platform's own IK.
    """
    policy = Policy.load(run_dir)
    robot = RobotModel.from_workcell(state_platform)
    home = Keypose(0.0, *(ArmState(robot.fk(a, robot.home(a)), 0) for a in ARMS))

    def predict(obs: Observation, seed: int) -> list[Keypose]:
        cloud = object_cloud(obs.estimates, points, seed)
        return policy.predict_keyposes(cloud, home, seed=seed)

    return predict


def align_baseline(demo_dir) -> Predictor:
    """Training-free: perceive, align and validate at test time with the synthesis pipeline."""
    synth = build_synthesizer([demo_dir], SynthesisConfig())

    def predict(obs: Observation, seed: int) -> list[Keypose]:
        res = synth.run_capture(obs.capture)
        if not hasattr(res, "keyposes"):
            raise _Rejected(res.stage, f"{res.reason}: {res.detail}")
        return res.keyposes

    return predict


class _Rejected(Exception):
    def __init__(self, stage: str, detail: str):
        super().__init__(detail)
        self.stage = stage


def run_trials(task_name: str, predictor: Predictor, *, trials: int, split: str, seed: int, platform: str = "primary",
               tolerances: FailureTolerances = FailureTolerances(), progress: Callable[[], None] | None = None,
               sensor: SensorModel | None = None, distractors: int = 0) -> list[Outcome]:
    """``trials`` scenes of ``task_name`` sampled with ``seed``, one outcome each; each
    capture is recorded through ``sensor`` (default: the clean render), with ``distractors``
    objects of other categories around the task objects (:mod:`~bidemosyn.twin.distractors`);
    with distractors the specs carry the demo scene's perceived sizes (:func:`demo_sized`),
    as synthesis's carry its demo's."""
    task = get_task(task_name)
    wc = load_workcell(platform)
    specs = object_specs_of(task)
    if distractors:
        specs = demo_sized(specs, task, platform, wc, seed)
    ref = demo_reference(task_name, platform)
    out = []
    for spec in sample_scenes(task, wc, split, count=trials, seed=seed, distractors=distractors):
        scene = build_scene(task, spec.instances, spec.placement, platform=platform, distractors=spec.distractors)
        truth = {n: scene.object_pose(n) for n in scene.objects}
        meta = spec.meta(task, platform, seed)
        capture = sense_capture(scene, sensor, meta)
        start = Keypose(0.0, *(ArmState(scene.tcp_pose(a.value), 0, scene.joints(a.value)) for a in ARMS))
        try:
            est = perceive(capture, specs, "classic", workcell=wc, seed=seed)
        except BiDemoSynError as exc:
            out.append(Outcome(spec.index, False, "perception", str(exc)))
            _tick(progress)
            continue
        if perception_failed({n: e.points.mean(axis=0) for n, e in est.items()}, truth, tolerances.perception_tol):
            out.append(Outcome(spec.index, False, "perception", "a mask is off its object"))
            _tick(progress)
            continue
        try:
            keyposes = predictor(Observation(capture, est, start), seed + spec.index)
        except _Rejected as exc:
            kind = "perception" if exc.stage == "perceive" else "initial-grasp"
            out.append(Outcome(spec.index, False, kind, f"{exc.stage}: {exc}"))
            _tick(progress)
            continue
        oracle = retarget(task, ref, scene)
        res = execute(scene, keyposes)
        ok = bool(res.ok and task.check_success(scene))
        if ok:
            out.append(Outcome(spec.index, True, None, ""))
        else:
            kind = grasp_failure(keyposes, oracle, tolerances)
            kind = kind or execution_failure(keyposes, None if res.ok else res.keypose)
            out.append(Outcome(spec.index, False, kind, res.reason or "task not achieved"))
        _tick(progress)
    return out


def _tick(progress) -> None:
    if progress is not None:
        progress()


def summary(task: str, split: str, outcomes: list[Outcome]) -> dict:
    """The JSON document of ``twin eval``."""
    ok = sum(o.success for o in outcomes)
    return {
        "task": task,
        "split": split,
        "trials": len(outcomes),
        "succeeded": ok,
        "rate": ok / len(outcomes) if outcomes else 0.0,
        "outcomes": [{"trial": o.trial, "success": o.success, "failure": o.failure} for o in outcomes],
    }


__all__ = ["Observation", "Outcome", "align_baseline", "policy_predictor", "run_trials", "summary"]
