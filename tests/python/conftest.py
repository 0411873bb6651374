import os
import sys

# The module built by CMake (build/python), or where ROTBLEND_PYTHON_DIR points.
here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.environ.get("ROTBLEND_PYTHON_DIR", os.path.join(here, "..", "..", "build", "python")))
sys.path.insert(0, here)
