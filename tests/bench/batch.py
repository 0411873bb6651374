"""A motion library in one command: `rotblend bake DIR -o OUTDIR/` (a few long-lived Blenders, one a
core) against a shell loop of single `rotblend bake` calls, and the same batch on a real Dask
scheduler with as many workers on 127.0.0.1 (`--scheduler`, started here; where Dask's distributed is
installed), on the same files, in one run (each batch twice, in turn). The files
are copies of the CMU capture in tests/data, each a different stretch of it (time-shifted) with its
channels moved by a small random offset (perturbed). Nothing is asserted (numbers, not a test).

    python3 tests/bench/batch.py [--files N] [--frames F] [--jobs J]
(scripts/bench.sh runs it; ROTBLEND_ADDON_DIR and ROTBLEND_BLENDER as for scripts/rotblend.)"""
import argparse
import os
import random
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
ROTBLEND = os.path.join(ROOT, "scripts", "rotblend")


def library(folder, files, frames, seed=7):
    """`files` BVH files in folder, each `frames` frames of the CMU capture from its own start frame, its
    values moved by up to 0.5 (degrees, and centimetres at the root)."""
    src = open(os.path.join(ROOT, "tests", "data", "cmu_131_01.bvh")).read().splitlines()
    i = src.index("MOTION")
    motion = src[i + 3:]
    rng = random.Random(seed)
    for n in range(files):
        start = rng.randrange(0, len(motion) - frames)
        offset = [rng.uniform(-0.5, 0.5) for _ in motion[0].split()]
        body = [" ".join(f"{float(v) + d:.4f}" for v, d in zip(line.split(), offset))
                for line in motion[start:start + frames]]
        with open(os.path.join(folder, f"clip{n:03d}.bvh"), "w") as f:
            f.write("\n".join(src[:i + 1] + [f"Frames: {frames}", src[i + 2]] + body) + "\n")


def timed(cmd):
    t = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True)
    return time.perf_counter() - t, p


def batches(lib, out, jobs, runs=2):
    """The batch here and on a Dask scheduler with `jobs` one-thread workers on 127.0.0.1 (where Dask's
    distributed is installed: else None), in turn, `runs` times each: ([seconds here], [on Dask])."""
    here, there = [], []
    try:
        from distributed import LocalCluster
    except ImportError:
        LocalCluster = None
    cluster = LocalCluster(n_workers=jobs, threads_per_worker=1, processes=True, host="127.0.0.1",
                           dashboard_address=None) if LocalCluster else None
    try:
        ways = [("here", here, ["--jobs", str(jobs)])]
        if cluster:
            ways.append(("dask", there, ["--scheduler", cluster.scheduler_address]))
        for n in range(runs):
            for name, times, extra in ways:
                t, p = timed([ROTBLEND, "bake", lib, "-o", f"{out}-{name}{n}/", *extra])
                if p.returncode:
                    sys.exit(f"rotblend bake {' '.join(extra)} exited {p.returncode}: {p.stdout}{p.stderr}")
                times.append(t)
    finally:
        if cluster:
            cluster.close()
    return here, there if cluster else None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--files", type=int, default=100)
    ap.add_argument("--frames", type=int, default=300)
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    a = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="rotblend-batch-")
    try:
        lib, loop_out, batch_out = (os.path.join(tmp, n) for n in ("lib", "loop", "batch"))
        for d in (lib, loop_out):
            os.makedirs(d)
        library(lib, a.files, a.frames)
        names = sorted(os.listdir(lib))
        t_loop = time.perf_counter()
        for n in names:
            p = subprocess.run([ROTBLEND, "bake", os.path.join(lib, n), "-o",
                                os.path.join(loop_out, n.replace(".bvh", ".blend"))], capture_output=True, text=True)
            if p.returncode:
                sys.exit(f"rotblend bake {n} exited {p.returncode}: {p.stdout}{p.stderr}")
        t_loop = time.perf_counter() - t_loop
        here, there = batches(lib, batch_out, a.jobs)
        t_batch = min(here)
        print(f"{a.files} BVH files of {a.frames} frames (31 bones), {os.cpu_count()} cores; each batch the "
              "faster of two runs (the other in brackets)")
        print("| how | seconds | files a second | against the loop |")
        print("| --- | --- | --- | --- |")
        print(f"| shell loop of `rotblend bake FILE` | {t_loop:.1f} | {a.files / t_loop:.2f} | 1.00x |")
        print(f"| `rotblend bake DIR -o OUTDIR/ --jobs {a.jobs}` | {t_batch:.1f} ({max(here):.1f}) | "
              f"{a.files / t_batch:.2f} | {t_loop / t_batch:.2f}x |")
        if there:
            t = min(there)
            print(f"| the same with `--scheduler`, {a.jobs} Dask workers | {t:.1f} ({max(there):.1f}) | "
                  f"{a.files / t:.2f} | {t_loop / t:.2f}x ({t / t_batch:.2f}x the local batch's time) |")
    finally:
        shutil.rmtree(tmp)


if __name__ == "__main__":  # (Dask's workers start by importing this file)
    main()
