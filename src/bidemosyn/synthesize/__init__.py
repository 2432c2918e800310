"""The synthesis pipeline (issue #7): perceive, align, validate, write.

``synthesize(demo_dirs, captures_dir, out_dir)`` runs it over a folder of capture dirs;
:class:`Synthesizer` handles one capture; :mod:`.seed` prepares the demo(s).
"""

from .pipeline import SynthesisConfig, Synthesizer
from .run import list_captures, synthesize
from .seed import Seed, load_seed, select_seed

__all__ = ["Seed", "SynthesisConfig", "Synthesizer", "list_captures", "load_seed", "select_seed", "synthesize"]
