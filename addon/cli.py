"""The `rotblend` command, run inside headless Blender (scripts/rotblend starts it):

    rotblend bake INPUT -o OUTPUT.blend [options] [--in-place] [--ghost] [--strict] [--allow-downgrade]
                  [--report REPORT.json]
    rotblend compare INPUT [options] [--report REPORT.json] [--plot PLOT.png] [--plot-targets N]
    rotblend bake|compare IN... -o OUTDIR/ [options] [--jobs N] [--resume] [--timeout SECONDS]
                  [--scheduler ADDRESS]   (batch.py)

options: --method M --scheme S --knots K --tangents T --timing T --quaternion-turns Q --order O --step N
         --tolerance DEG --smooth HZ --smooth-sigma FRAMES --smooth-order N --frame-start A --frame-end B
         --objects NAME,... --bones NAME,... --action NAME
         --all-actions --output-mode KEEP|QUATERNION --bake-modifiers --bvh-rotate-mode MODE --rekey N
         --max-samples N
         (--objects, --bones and --action repeat; in a NAME,... list \\, is a comma of a name)
Exits 0 when something was baked (a target refused alone is listed in the report and a note); 2
with one line `rotblend: error: ...`, having written nothing, where nothing could be, or the options,
paths or sample budget refuse the bake as a whole.
Every option and path is checked before Blender reads the input."""
import argparse
import contextlib
import re
import sys

from .core import files, interrupts
from .core import options as opts

BVH_ROTATE_MODES = ("NATIVE", "QUATERNION") + opts.ORDERS  # the BVH importer's rotate_mode
ANIMATION_FILES = (".bvh", ".glb", ".gltf")  # importers: every animation they bring in is baked by default


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, not argparse's usage block
        print(f"rotblend: error: {message}", file=sys.stderr)
        sys.exit(2)


def _common(p, many=False):
    if many:  # a batch (batch.py)
        p.add_argument("inputs", nargs="+", metavar="IN", help=".blend, .bvh, .glb or .gltf files, folders, globs")
    else:
        p.add_argument("input", help=".blend, .bvh, .glb or .gltf")
    p.add_argument("--method", default="geodesic", choices=list(opts.METHODS))
    p.add_argument("--scheme", default="catmull_rom", choices=list(opts.SCHEMES))
    p.add_argument("--knots", default="time", choices=list(opts.KNOTS))
    p.add_argument("--tangents", default="clamped", choices=list(opts.TANGENTS),
                   help="clamped: no key's handle reaches past its neighbour or far off its segment, so a "
                        "slow segment beside a fast one never loops (default); scheme: the scheme's own")
    p.add_argument("--timing", default="keys", choices=list(opts.TIMINGS),
                   help="keys: each segment keeps Blender's own timing (default); scheme: the scheme's")
    p.add_argument("--quaternion-turns", default="short", choices=list(opts.QUATERNION_TURNS),
                   help="short: quaternion targets take the short way between keys (default); keys: the turn "
                        "Blender plays, the long way where keys flip sign")
    p.add_argument("--order", default="XYZ", choices=list(opts.ORDERS),
                   help="Euler order for method euler on targets not in an Euler mode")
    p.add_argument("--step", type=float, default=1.0, help="frames between baked keys (default 1)")
    p.add_argument("--tolerance", type=float, default=0.0, metavar="DEG",
                   help="write the fewest BEZIER keys with which Blender plays the rebake within DEG degrees at "
                        "every step (default 0: a key every step)")
    p.add_argument("--smooth", type=float, default=0.0, metavar="HZ",
                   help="smooth captured motion on the rotations themselves: a Butterworth low-pass at HZ, run "
                        "forward and back, over every frame of the range but steps, holds and its ends (default 0: "
                        "none)")
    p.add_argument("--smooth-sigma", type=float, default=0.0, metavar="FRAMES",
                   help="smooth with a Gaussian FRAMES wide instead of a Butterworth")
    p.add_argument("--smooth-order", type=int, default=4, choices=opts.SMOOTH_ORDERS,
                   help="the Butterworth's order (default 4)")
    p.add_argument("--max-samples", type=int, default=opts.MAX_SAMPLES,
                   help=f"refuse a bake of more samples than this, all targets together (default {opts.MAX_SAMPLES:,})")
    p.add_argument("--frame-start", type=float)
    p.add_argument("--frame-end", type=float)
    p.add_argument("--objects", action="append", metavar="NAMES",
                   help="object names, comma-separated and repeatable; \\, is a comma in a name (default: every "
                        "object in the scene)")
    p.add_argument("--bones", action="append", metavar="NAMES",
                   help="bone names, comma-separated and repeatable; \\, is a comma in a name (default: every bone)")
    p.add_argument("--action", action="append", dest="actions", metavar="NAME",
                   help="bake this action of the targets (repeatable), also one in an NLA track "
                        "(default: the active action; for .bvh/.glb/.gltf input, every action the importer made)")
    p.add_argument("--all-actions", action="store_true",
                   help="bake every action of the targets: the active one and those of their NLA strips")
    p.add_argument("--output-mode", default="KEEP", choices=list(opts.OUTPUT_MODES))
    p.add_argument("--bake-modifiers", action="store_true", help="bake through F-curve modifiers")
    p.add_argument("--bvh-rotate-mode", choices=BVH_ROTATE_MODES,
                   help="rotation mode for .bvh import, e.g. QUATERNION (default: the importer's NATIVE Euler)")
    p.add_argument("--rekey", type=int, metavar="N",
                   help="first keep only every Nth key of each rotation F-curve (the first and last stay)")
    p.add_argument("--report", help="write the JSON report here")


def parser():
    ap = _Parser(prog="rotblend", description="Bake smooth rotations with headless Blender.")
    sub = ap.add_subparsers(dest="command", required=True)
    b = sub.add_parser("bake", help="rebake the rotations of an animation file into a .blend")
    _common(b)
    b.add_argument("-o", "--output", required=True, help="the .blend to write")
    b.add_argument("--in-place", action="store_true",
                   help="replace the original actions in the output (the input file is never written)")
    b.add_argument("--ghost", action="store_true", help="add a copy of each rig playing the original action")
    b.add_argument("--strict", action="store_true",
                   help="bake nothing where one target must be refused (default: bake the others, and say so)")
    b.add_argument("--allow-downgrade", action="store_true",
                   help="bake a .blend saved by a newer Blender than this one, losing what this one cannot read")
    c = sub.add_parser("compare", help="compare Blender's interpolation with rotblend's; changes nothing")
    _common(c)
    c.add_argument("--plot", help="write a PNG of the worst targets here (needs matplotlib)")
    c.add_argument("--plot-targets", type=int, default=3, metavar="N", help="targets in the plot (default 3)")
    return ap


def _names(option, given):
    """The names given with a repeatable option, each a comma-separated list in which `\\,` is a comma
    of a name; None where the option is not given. Raises OptionError where it names nothing."""
    if given is None:
        return None
    names = [n.replace("\\,", ",") for g in given for n in re.split(r"(?<!\\),", g) if n]
    if not names:
        raise opts.OptionError(f"{option}: no names in {' '.join(map(repr, given))}")
    return names


def _options(args):
    """The bake's options from the arguments, checked: raises OptionError."""
    options = opts.BakeOptions(method=args.method, scheme=args.scheme, knots=args.knots, tangents=args.tangents,
                               timing=args.timing, quaternion_turns=args.quaternion_turns, order=args.order,
                               frame_start=args.frame_start, frame_end=args.frame_end, step=args.step,
                               tolerance=args.tolerance, smooth=args.smooth, smooth_sigma=args.smooth_sigma,
                               smooth_order=args.smooth_order,
                               output_mode=args.output_mode, bake_modifiers=args.bake_modifiers,
                               in_place=getattr(args, "in_place", False), ghost=getattr(args, "ghost", False),
                               strict=getattr(args, "strict", False),
                               actions=tuple(args.actions or ()), max_samples=args.max_samples,
                               all_actions=args.all_actions or (not args.actions and args.input.lower().endswith(
                                   ANIMATION_FILES)))
    options.check()
    if args.rekey is not None and args.rekey < 1:
        raise opts.OptionError(f"rekey: must be 1 or more (got {args.rekey})")
    if getattr(args, "plot_targets", 1) < 1:
        raise opts.OptionError(f"plot-targets: must be 1 or more (got {args.plot_targets})")
    if args.bvh_rotate_mode and not args.input.lower().endswith(".bvh"):
        raise opts.OptionError(f"bvh-rotate-mode: {args.input} is not a .bvh file")
    args.objects, args.bones = _names("objects", args.objects), _names("bones", args.bones)
    return options


def _check_paths(args):
    """Every path, before anything is read: raises files.PathError."""
    files.check_input(args.input)
    outputs = [("-o", getattr(args, "output", None), ".blend"), ("--report", args.report, ".json"),
               ("--plot", getattr(args, "plot", None), ".png")]
    for n, (option, path, suffix) in enumerate(outputs):
        if path is not None:
            others = {"the input": args.input, **{o: p for o, p, _ in outputs[:n]}}
            files.check_output(option, path, suffix, others)


def _run(args, options, guard):
    """Reads the input, bakes or compares, writes every output: the report."""
    import bpy

    from . import native
    from .blender import bake, compare, importers, targets
    from .core import plot
    from .core import report as report_mod
    from .core.checks import Refusal

    mod = native.load()
    with interrupts.deferred():  # the importers hold the process's output: a signal waits until they end
        log = importers.open_input(args.input, args.bvh_rotate_mode)
    newer = importers.newer_file(args.input)
    ours = bpy.app.version_string
    if newer and args.command == "bake" and not args.allow_downgrade:
        raise Refusal(f"{args.input}: saved by Blender {newer}, newer than this Blender {ours}: its output would "
                      f"lose what this Blender cannot read; bake it with Blender {newer} or newer, or give "
                      "--allow-downgrade")
    chosen = targets.from_names(args.objects, args.bones)
    truth = None
    if args.rekey:
        truth = compare.key_rotations(mod, chosen)  # every original key: the ground truth
        importers.rekey_rotations(args.rekey)
    with contextlib.ExitStack() as outputs:  # each written beside its path, renamed once all are
        if args.command == "bake":
            report = bake.bake(mod, chosen, options, truth=truth)
            report["output"] = args.output
            tmp = outputs.enter_context(files.written_atomically(args.output))
            try:
                with interrupts.deferred():
                    importers.save_copy(tmp)
            except RuntimeError as e:
                raise files.save_failed(args.output, e, args.input) from None
        else:
            report = compare.compare(mod, chosen, options, truth)
        report["input"] = args.input
        if newer:
            report.setdefault("notes", []).append(
                f"{args.input} was saved by Blender {newer}, newer than this Blender {ours}: " +
                ("what this Blender cannot read is not in the output" if args.command == "bake" else
                 "it may not have read all of it"))
        report["import_log"] = [line for line in log.splitlines() if line.strip()]
        if args.command == "compare" and args.plot:
            try:
                with files.written_atomically(args.plot) as tmp:
                    w, h, drawn = plot.write_plot(report, tmp, args.plot_targets)
                report["plot"] = {"path": args.plot, "width": w, "height": h, "targets": drawn}
            except plot.NoMatplotlib as e:
                print(f"rotblend: {e}", file=sys.stderr)
        if args.report:
            report_mod.write_json(report, outputs.enter_context(files.written_atomically(args.report)))
        guard.hold()  # every output written: a signal now no longer stops their renames
    return report


def main(argv):
    return run(argv)[0]


def run(argv):
    """The command line's work for argv: (exit status, the report where there is one, else None)."""
    args = parser().parse_args(argv)
    try:
        options = _options(args)
        _check_paths(args)
    except (opts.OptionError, files.PathError) as e:
        print(f"rotblend: error: {e}", file=sys.stderr)
        return 2, None
    from .blender import importers
    from .core import report as report_mod
    from .core.checks import Refusal

    guard = interrupts.Guard()
    try:
        with interrupts.handled(guard):
            report = _run(args, options, guard)
    except Exception as e:
        stopped = guard.stopped()  # an error a signal caused on its way out is the interruption still
        if stopped:
            print(f"rotblend: {stopped}", file=sys.stderr)
            return stopped.exit_status, None
        if not isinstance(e, (Refusal, opts.OptionError, importers.ImportFailed, KeyError, ValueError, OSError,
                              ImportError, RuntimeError)):
            raise
        print(f"rotblend: error: {e.args[0] if isinstance(e, KeyError) else e}", file=sys.stderr)
        return 2, None
    if args.command == "compare":
        print("\n".join(report_mod.compare_lines(report)))
    for note in report.get("notes", []):
        print(f"note: {note}")
    print(report_mod.summary_line(report) if args.command == "bake" else
          f"rotblend: compared {len(report['targets'])} targets in {report['totals']['seconds']:.2f} s")
    return 0, report


DIGESTS = {"bake": ("keys_read", "keys_written", "worst_subframe_deg", "worst_subframe_frame"),
           "compare": ("targets", "max_deviation_deg", "worst_target", "rougher")}


def digest(command, report):
    """What a batch's summary keeps of a run's report (DIGESTS[command])."""
    if command == "bake":
        t = report["totals"]
        played = t.get("subframe") or {}
        return dict(zip(DIGESTS[command], (t["keys_read"], t["keys_written"], played.get("max_angle_deg"),
                                           played.get("frame"))))
    targets = report["targets"]
    worst = max(targets, key=lambda x: x["compare"]["max_deviation_deg"], default=None)
    rougher = sum(len(x["compare"]["rougher_corners_at"]) + len(x["compare"]["rougher_acceleration_at"])
                  for x in targets)
    return dict(zip(DIGESTS[command], (len(targets), worst and worst["compare"]["max_deviation_deg"],
                                       worst and worst["target"], rougher)))


def serve(results):
    """A batch's worker (batch.py starts it): runs the command line once for each line of standard
    input (a JSON list of its arguments), each from an empty scene, and writes one JSON line for each
    to the file descriptor `results`: {"status": its exit status, "said": what it printed, "digest":
    digest() of its report, or null}. Ends with standard input, or after a run a signal stopped."""
    import io
    import json
    import traceback

    import bpy

    with open(results, "w") as out:
        for line in sys.stdin:
            bpy.ops.wm.read_homefile(use_empty=True)
            said = io.StringIO()
            with contextlib.redirect_stdout(said), contextlib.redirect_stderr(said):
                try:
                    status, report = run(json.loads(line))
                except SystemExit as e:  # argparse's own exit
                    status, report = (e.code if isinstance(e.code, int) else 2), None
                except Exception:  # a fault of rotblend's own: this file fails, the next is baked
                    traceback.print_exc()
                    status, report = 3, None
            command = json.loads(line)[0]
            out.write(json.dumps({"status": status, "said": said.getvalue(),
                                  "digest": report and digest(command, report)}, default=_plain) + "\n")
            out.flush()
            if status >= 128:
                break
    return 0


def _plain(x):
    """A NumPy number as the Python number it holds, for json.dumps."""
    return x.item() if hasattr(x, "item") else str(x)
