"""The `rotblend` command, run inside headless Blender (scripts/rotblend starts it):

    rotblend bake INPUT -o OUTPUT.blend [--method M] [--scheme S] [--knots K] [--order O] [--step N]
                  [--frame-start A] [--frame-end B] [--objects NAME,...] [--bones NAME,...]
                  [--in-place] [--output-mode KEEP|QUATERNION] [--bake-modifiers] [--report REPORT.json]

Exits 0 on success; non-zero with a one-line reason on any refusal."""
import argparse
import sys

from .core import options as opts


def parser():
    ap = argparse.ArgumentParser(prog="rotblend", description="Bake smooth rotations with headless Blender.")
    sub = ap.add_subparsers(dest="command", required=True)
    b = sub.add_parser("bake", help="rebake the rotations of an animation file")
    b.add_argument("input", help=".blend, .bvh, .glb or .gltf")
    b.add_argument("-o", "--output", required=True, help="the .blend to write")
    b.add_argument("--method", default="geodesic", choices=list(opts.METHODS))
    b.add_argument("--scheme", default="catmull_rom", choices=list(opts.SCHEMES))
    b.add_argument("--knots", default="time", choices=list(opts.KNOTS))
    b.add_argument("--order", default="XYZ", choices=list(opts.ORDERS))
    b.add_argument("--step", type=float, default=1.0)
    b.add_argument("--frame-start", type=float)
    b.add_argument("--frame-end", type=float)
    b.add_argument("--objects", help="comma-separated object names (default: every object in the scene)")
    b.add_argument("--bones", help="comma-separated bone names (default: every bone)")
    b.add_argument("--in-place", action="store_true", help="overwrite the original actions")
    b.add_argument("--output-mode", default="KEEP", choices=list(opts.OUTPUT_MODES))
    b.add_argument("--bake-modifiers", action="store_true")
    b.add_argument("--bvh-rotate-mode", help="rotation mode for .bvh import (e.g. QUATERNION; default: the "
                                             "importer's, NATIVE Euler)")
    b.add_argument("--report", help="write the JSON report here")
    return ap


def _names(s):
    return [n for n in s.split(",") if n] if s else None


def main(argv):
    args = parser().parse_args(argv)
    import bpy

    from . import native
    from .blender import bake, importers, targets
    from .core import report as report_mod
    from .core.checks import Refusal

    try:
        mod = native.load()
        options = opts.BakeOptions(method=args.method, scheme=args.scheme, knots=args.knots, order=args.order,
                                   frame_start=args.frame_start, frame_end=args.frame_end, step=args.step,
                                   in_place=args.in_place, output_mode=args.output_mode,
                                   bake_modifiers=args.bake_modifiers).check()
        importers.open_input(args.input, args.bvh_rotate_mode)
        chosen = targets.from_names(_names(args.objects), _names(args.bones))
        report = bake.bake(mod, chosen, options)
        report["input"], report["output"] = args.input, args.output
        bpy.ops.wm.save_as_mainfile(filepath=args.output, check_existing=False)
    except (Refusal, opts.OptionError, KeyError, ValueError, OSError, ImportError, RuntimeError) as e:
        print(f"rotblend: error: {e.args[0] if isinstance(e, KeyError) else e}", file=sys.stderr)
        return 2
    if args.report:
        report_mod.write_json(report, args.report)
    print(report_mod.summary_line(report))
    return 0
