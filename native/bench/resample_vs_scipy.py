"""rotblend.resample against scipy on the same work, in one run: 1,000 keys, 1,000,000 samples, one
thread. Prints the medians of several runs of each, run in turn, and the median ratio. Then the same
at the densities bakes have (1 sample a segment: motion capture at step 1; 4: quarter frames; up to
1,000), with resample_many as a bake calls it (turns, kinds and progress given) and the cost of a
segment before its first sample. Speed is shown here, never asserted in a test.

    python3 native/bench/resample_vs_scipy.py [--repeat N] [--samples S] [--density-samples S]
"""
import argparse
import os
import statistics
import sys
import time

import numpy as np
from scipy.spatial.transform import Rotation, RotationSpline, Slerp

BUILT = os.path.join(os.path.dirname(__file__), "..", "..", "build", "python")
sys.path.insert(0, os.environ.get("ROTBLEND_PYTHON_DIR", BUILT))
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
    ap.add_argument("--density-samples", type=int, default=200_000)
    a = ap.parse_args()
    key_times = np.arange(a.keys, dtype=float)
    rots = Rotation.random(a.keys, random_state=1)
    key_quats = rots.as_quat()[:, [3, 0, 1, 2]]
    samples = np.linspace(0, a.keys - 1, a.samples)
    rows = [
        ("geodesic/linear", "scipy Slerp",
         lambda: rotblend.resample(key_times, key_quats, samples, "geodesic", "linear"),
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
    densities(a.density_samples, a.repeat)


def densities(S, repeat):
    """Per density (samples a segment, keys a frame apart, S samples in all): ns a sample of
    geodesic/linear and catmull_rom, each with its scipy peer's ratio, and of resample_many with the
    intent a bake passes (curve segments timed by their time fraction); then the cost of a segment
    before its first sample, fitted over the densities (t = segments x setup + samples x each)."""
    print(f"\n{S:,} samples at each density, keys a frame apart, one thread (ns a sample; ratio: the peer's time "
          "over ours)")
    print(f"{'samples a segment':>17} {'linear':>8} {'vs Slerp':>9} {'catmull_rom':>12} {'vs RotationSpline':>18} "
          f"{'resample_many':>14}")
    rng = np.random.default_rng(3)
    per_sample = {}
    for per in (1, 2, 4, 10, 100, 1000):
        K = S // per + 1
        key_times = np.arange(K, dtype=float)
        rots = Rotation.from_rotvec(np.cumsum(rng.normal(size=(K, 3)) * 0.05, axis=0))
        key_quats = rots.as_quat()[:, [3, 0, 1, 2]]
        samples = (np.arange(S) + 0.5) / per
        turns = (rots[:-1].inv() * rots[1:]).as_rotvec()
        kinds = np.zeros(K - 1, np.int32)
        progress = np.full(S, np.nan)
        slerp, spline = Slerp(key_times, rots), RotationSpline(key_times, rots)
        lin, _, lin_ratio = interleaved(lambda: rotblend.resample(key_times, key_quats, samples, scheme="linear"),
                                        lambda: slerp(samples), repeat)
        cr, _, cr_ratio = interleaved(lambda: rotblend.resample(key_times, key_quats, samples),
                                      lambda: spline(samples), repeat)
        many = statistics.median(seconds(lambda: rotblend.resample_many(
            [0, K], key_times, key_quats, [0, S], samples, threads=1, turns=turns, kinds=kinds, progress=progress))
            for _ in range(repeat))
        per_sample[per] = (lin, cr, many, K)
        print(f"{per:>17} {1e9 * lin / S:8.0f} {lin_ratio:8.1f}x {1e9 * cr / S:12.0f} {cr_ratio:17.1f}x "
              f"{1e9 * many / S:14.0f}")
    # t = segments x setup + a constant (the samples are the same at every density): least squares
    rows = np.array(list(per_sample.values()))
    fit = np.linalg.lstsq(np.c_[rows[:, 3], np.ones(len(rows))], rows[:, :3], rcond=None)[0]
    setup = 1e9 * fit[0]
    print(f"a segment before its first sample: linear {setup[0]:.0f} ns, catmull_rom {setup[1]:.0f} ns, "
          f"resample_many {setup[2]:.0f} ns")


if __name__ == "__main__":
    main()
