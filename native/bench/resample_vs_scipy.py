"""rotblend.resample against scipy on the same work, in one run: 1,000 keys, 1,000,000 samples, one
thread. Prints the medians of several runs of each, run in turn, and the median ratio. Speed is shown here, never asserted
in a test.

    python3 native/bench/resample_vs_scipy.py [--repeat N] [--samples S]
"""
import argparse
import os
import statistics
import sys
import time

import numpy as np
from scipy.spatial.transform import Rotation, RotationSpline, Slerp

sys.path.insert(0, os.environ.get("ROTBLEND_PYTHON_DIR", os.path.join(os.path.dirname(__file__), "..", "..", "build", "python")))
import rotblend  # noqa: E402


def seconds(f):
    t = time.perf_counter()
    f()
    return time.perf_counter() - t


def interleaved(ours, theirs, repeat):
    """Median times of ours and theirs, run in turn so that both meet the same load on this noisy
    machine, and the median of the runs' ratios."""
    pairs = [(seconds(ours), seconds(theirs)) for _ in range(repeat)]
    return (statistics.median(p[0] for p in pairs), statistics.median(p[1] for p in pairs),
            statistics.median(p[1] / p[0] for p in pairs))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--keys", type=int, default=1000)
    ap.add_argument("--samples", type=int, default=1_000_000)
    a = ap.parse_args()
    key_times = np.arange(a.keys, dtype=float)
    rots = Rotation.random(a.keys, random_state=1)
    key_quats = rots.as_quat()[:, [3, 0, 1, 2]]
    samples = np.linspace(0, a.keys - 1, a.samples)
    rows = [
        ("geodesic/linear", "scipy Slerp", lambda: rotblend.resample(key_times, key_quats, samples, "geodesic", "linear"),
         lambda: Slerp(key_times, rots)(samples)),
        ("geodesic/catmull_rom", "scipy RotationSpline",
         lambda: rotblend.resample(key_times, key_quats, samples, "geodesic", "catmull_rom"),
         lambda: RotationSpline(key_times, rots)(samples)),
        ("geodesic/bspline", "scipy RotationSpline",
         lambda: rotblend.resample(key_times, key_quats, samples, "geodesic", "bspline"),
         lambda: RotationSpline(key_times, rots)(samples)),
        ("geodesic/squad", "scipy RotationSpline",
         lambda: rotblend.resample(key_times, key_quats, samples, "geodesic", "squad"),
         lambda: RotationSpline(key_times, rots)(samples)),
        # the same spline (C2, through every key): rotblend solves its rates to convergence, scipy in 10 repeats
        ("geodesic/c2", "scipy RotationSpline",
         lambda: rotblend.resample(key_times, key_quats, samples, "geodesic", "c2"),
         lambda: RotationSpline(key_times, rots)(samples)),
    ]
    print(f"{a.keys} keys, {a.samples} samples, one thread, medians of {a.repeat} runs, each of ours beside one of "
          "the peer's (ratio: the median of the runs' ratios)")
    print(f"{'rotblend':22} {'ms':>8}   {'peer':22} {'ms':>8}   {'ratio':>6}")
    for name, peer, ours, theirs in rows:
        t_ours, t_peer, ratio = interleaved(ours, theirs, a.repeat)
        print(f"{name:22} {1e3 * t_ours:8.1f}   {peer:22} {1e3 * t_peer:8.1f}   {ratio:5.1f}x")


if __name__ == "__main__":
    main()
