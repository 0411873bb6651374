"""Loads the package rotblend (its compiled module rotblend._core), or says why it cannot: bundled in
this add-on (the legacy zip, Blender 3.x, and build/addon), or installed by Blender 4.2+ from one of
the extension's wheels (wheels/, one per Python)."""
import glob
import os
import re
import sys
import sysconfig


class NativeModuleError(ImportError):
    pass


def _python_of(filename):
    """'_core.cpython-310-x86_64-linux-gnu.so' or 'rotblend-0.1.0-cp310-cp310-linux_x86_64.whl' ->
    'Python 3.10'."""
    m = re.search(r"(?:cpython-|-cp)(\d)(\d+)", filename)
    return f"Python {m.group(1)}.{m.group(2)}" if m else f"an unknown Python ({filename})"


def load():
    here = os.path.dirname(os.path.abspath(__file__))
    try:
        if os.path.isdir(os.path.join(here, "rotblend")):
            from . import rotblend  # bundled
        else:
            import rotblend  # the extension's wheel, which Blender installed
        return rotblend
    except ImportError as e:
        found = [os.path.basename(p) for p in glob.glob(os.path.join(here, "rotblend", "_core*.so")) +
                 glob.glob(os.path.join(here, "rotblend", "_core*.pyd")) +
                 glob.glob(os.path.join(here, "wheels", "rotblend-*.whl"))]
        running = f"Python {sys.version_info.major}.{sys.version_info.minor}"
        wanted = "_core" + (sysconfig.get_config_var("EXT_SUFFIX") or ".so")
        if not found:
            why = f"no native module in {here}"
        else:
            built = sorted({_python_of(f) for f in found})
            why = (f"the bundled module ({', '.join(found)}) was built for {' and '.join(built)}, or does not "
                   f"load ({e})")
        raise NativeModuleError(
            f"rotblend: {why}. This Blender runs {running} and needs {wanted}: build the add-on for it with "
            f"cmake -DROTBLEND_BLENDER=/path/to/blender (see docs/install.md, 'Official Blender builds').") from e
