"""Loads the native rotblend module bundled beside this file, or says why it cannot."""
import glob
import os
import re
import sys
import sysconfig


class NativeModuleError(ImportError):
    pass


def _python_of(filename):
    """'rotblend.cpython-310-x86_64-linux-gnu.so' -> 'Python 3.10'."""
    m = re.search(r"cpython-(\d)(\d+)", filename)
    return f"Python {m.group(1)}.{m.group(2)}" if m else f"an unknown Python ({filename})"


def load():
    try:
        from . import rotblend  # the compiled module, bundled in this package
        return rotblend
    except ImportError as e:
        here = os.path.dirname(os.path.abspath(__file__))
        found = [os.path.basename(p) for p in glob.glob(os.path.join(here, "rotblend*.so")) +
                 glob.glob(os.path.join(here, "rotblend*.pyd"))]
        running = f"Python {sys.version_info.major}.{sys.version_info.minor}"
        wanted = "rotblend" + (sysconfig.get_config_var("EXT_SUFFIX") or ".so")
        if not found:
            why = f"no native module in {here}"
        else:
            built = sorted({_python_of(f) for f in found})
            why = (f"the bundled module ({', '.join(found)}) was built for {' and '.join(built)}, or does not "
                   f"load ({e})")
        raise NativeModuleError(
            f"rotblend: {why}. This Blender runs {running} and needs {wanted}: build the add-on for it with "
            f"cmake -DROTBLEND_BLENDER=/path/to/blender (see docs/install.md, 'Official Blender builds').") from e
