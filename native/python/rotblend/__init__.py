"""rotblend without Blender: rotations between keys blended properly, the comparison with Blender's
own interpolation, and Blender's F-curve playback, over numpy arrays (docs/python-package.md). Every
name comes from the compiled module rotblend._core; quaternions are scalar-first, (w, x, y, z), and
those that take or give quaternions also take scipy's Rotation and scalar_first=False (_rotations.py)."""
from . import _core
from ._rotations import ROTATIONS, taking_rotations

__version__ = _core.__version__
__all__ = sorted(n for n in dir(_core) if not n.startswith("_"))
globals().update({n: getattr(_core, n) for n in __all__})
globals().update({n: taking_rotations(getattr(_core, n), *ROTATIONS[n]) for n in ROTATIONS})
