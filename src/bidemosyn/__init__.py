"""bidemosyn: one real bimanual demonstration in, thousands of feasible demonstrations out.

The public API re-exports the data model; subpackages hold the pipeline stages
(see docs/architecture.md).
"""

from .capture import Camera, Capture, load_capture, save_capture
from .demo import ARMS, Arm, ArmState, DemoObject, Demonstration, Keypose, Stream, load_demo, save_demo
from .errors import BiDemoSynError, InputError, MissingExtraError, UnknownNameError
from .workcell import Workcell, load_workcell

__version__ = "0.1.0"

__all__ = [
    "ARMS", "Arm", "ArmState", "BiDemoSynError", "Camera", "Capture", "DemoObject",
    "Demonstration", "InputError", "Keypose", "MissingExtraError", "Stream", "UnknownNameError",
    "Workcell", "load_capture", "load_demo", "load_workcell", "save_capture", "save_demo",
]
