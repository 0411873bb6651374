"""A large rig, in one run of headless Blender: 300 quaternion bones keyed on every frame of 2,000 (2.4 M
rotation keys), saved and opened again; then the median time of opening it, of rotblend's bake and of
its comparison with the plot, each on the file as saved. With --profile, where the time of one bake and
one comparison goes (cProfile, the functions with the most time of their own). Nothing is asserted.

    blender -b --factory-startup --python tests/bench/large_rig.py -- [--repeat N] [--bones B]
        [--frames F] [--profile]
(scripts/bench.sh runs it.)"""
import argparse
import cProfile
import io
import os
import pstats
import statistics
import sys
import tempfile
import time

import bpy

sys.path.insert(0, os.path.dirname(__file__))
import bake_vs_nla  # noqa: E402  the synthetic rig, the add-on on the path

from rotblend_addon.blender import bake, compare, targets  # noqa: E402
from rotblend_addon.core import plot  # noqa: E402
from rotblend_addon.core.options import BakeOptions  # noqa: E402


def timed(setup, run, repeat):
    return bake_vs_nla.median_time(setup, run, repeat)[0]


def profiled(setup, run, top=12):
    setup()
    prof = cProfile.Profile()
    prof.runcall(run)
    out = io.StringIO()
    pstats.Stats(prof, stream=out).sort_stats("tottime").print_stats(top)
    lines = [ln for ln in out.getvalue().splitlines() if ln.strip()]
    start = next(i for i, ln in enumerate(lines) if ln.lstrip().startswith("ncalls"))
    return "\n".join("    " + ln for ln in lines[start - 1:])


def main():
    args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--bones", type=int, default=300)
    ap.add_argument("--frames", type=int, default=2000)
    ap.add_argument("--profile", action="store_true")
    a = ap.parse_args(args)
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "rig.blend")
        bake_vs_nla.synthetic(a.frames, bones=a.bones, key_every=1)
        bpy.ops.wm.save_as_mainfile(filepath=path)
        png = os.path.join(tmp, "plot.png")
        load = lambda: bpy.ops.wm.open_mainfile(filepath=path)  # noqa: E731

        def do_bake():
            return bake.bake(bake_vs_nla.rb, targets.from_names(), BakeOptions())

        def do_compare():
            report = compare.compare(bake_vs_nla.rb, targets.from_names(), BakeOptions())
            t = time.perf_counter()
            plot.write_plot(report, png)
            report["totals"]["phase_seconds"]["plot"] = time.perf_counter() - t
            return report

        t_open = timed(lambda: None, load, a.repeat)
        bakes, baked = bake_vs_nla.median_times(load, do_bake, a.repeat)
        compares, compared = bake_vs_nla.median_times(load, do_compare, a.repeat)
        print(f"{a.bones} bones x {a.frames} frames keyed every frame ({4 * a.bones * a.frames:,} rotation keys), "
              f"Blender {bpy.app.version_string}, median of {a.repeat} runs:")
        print(f"  open the file        {t_open:7.2f} s")
        print(f"  bake                 {statistics.median(bakes):7.2f} s   {bake_vs_nla.phases(baked)}")
        print(f"  compare, with plot   {statistics.median(compares):7.2f} s   {bake_vs_nla.phases(compared)}")
        if a.profile:
            print("  where one bake's time goes (cProfile, own time):")
            print(profiled(load, do_bake))
            print("  where one comparison's time goes:")
            print(profiled(load, do_compare))


main()
