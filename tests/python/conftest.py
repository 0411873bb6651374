import os
import sys

# The module built by CMake (build/python), or where ROTBLEND_PYTHON_DIR points.
here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.environ.get("ROTBLEND_PYTHON_DIR", os.path.join(here, "..", "..", "build", "python")))
sys.path.insert(0, here)

# Property tests draw the same examples on every run (a seed from each test's name): a run never
# fails by chance, and what a new Hypothesis finds is kept below the test as an @example once fixed.
from hypothesis import settings  # noqa: E402

settings.register_profile("rotblend", derandomize=True)
settings.load_profile("rotblend")
