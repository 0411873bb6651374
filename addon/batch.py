"""Many files in one command, run outside Blender (scripts/rotblend starts it):

    rotblend bake IN... -o OUTDIR/ [--jobs N] [--resume] [--timeout SECONDS] [--scheduler ADDRESS]
                  [bake options]
    rotblend compare IN... -o OUTDIR/ [the same]

IN: files, folders (every .blend, .bvh, .glb and .gltf in them and in their sub-folders) and globs.
Each input's output (its .blend baked, or compare's JSON report) mirrors its name under OUTDIR: a
folder's files keep their place under it, a file or a glob's match goes straight in. A few long-lived
headless Blenders (cli.serve, one a core by default) each take one file at a time, so Blender's
start-up is paid once a worker, not once a file. OUTDIR/summary.json holds one record a file,
rewritten as each one ends.

One bad file fails alone: its record says why in one line. A worker that dies or passes the timeout
on a file is replaced and the file tried once more, then marked failed. Ctrl-C (or SIGTERM) stops the
batch: the files being baked stop and leave nothing, finished outputs stay, the summary is written.
Exits 0 when every file was baked (compared), 1 when some failed, 2 when nothing could start, 128 + the signal when
stopped. With --scheduler, the files are tasks on a Dask cluster instead (cluster.py)."""
import argparse
import glob
import json
import os
import queue
import select
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time

from . import cli
from .core import files
from .core import options as opts

WORKER = """
import sys
args = sys.argv[sys.argv.index('--') + 1:]
sys.path.insert(0, args[0])
from rotblend_addon import cli
sys.exit(cli.serve(int(args[1])))
"""
BATCH_ONLY = ("inputs", "output", "jobs", "resume", "timeout", "scheduler", "help")
DONE = ("baked", "compared", "skipped")  # records --resume leaves, where the output is newer than the input
SUFFIX = {"bake": ".blend", "compare": ".json"}  # each file's output: the .blend baked, compare's report
NOT_STARTED = {"status": 128, "said": "", "digest": None}


class BatchError(Exception):
    """Nothing could start: bad options, no inputs, outputs that would collide. Nothing written."""


class Lost(Exception):
    """A worker died or passed the timeout on a file."""


class _Quiet(argparse.ArgumentParser):
    def error(self, message):  # wanted() asks, the command that runs says
        raise ValueError(message)


def parser(command="bake", kind=cli._Parser):
    p = kind(prog=f"rotblend {command}", add_help=kind is not _Quiet,
             description=f"{command.capitalize()} many animation files, each's {SUFFIX[command]} into OUTDIR.")
    cli._common(p, many=True)
    p.add_argument("-o", "--output", required=True, metavar="OUTDIR",
                   help=f"the folder the {SUFFIX[command]} files go in")
    p.add_argument("--jobs", type=int, default=os.cpu_count() or 1,
                   help="Blenders baking at once (default: one a core)")
    p.add_argument("--resume", action="store_true",
                   help="leave the files OUTDIR/summary.json says were baked, whose output is newer than the input")
    p.add_argument("--timeout", type=float, default=1800.0, metavar="SECONDS",
                   help="a file's longest bake before its worker is replaced (default 1800)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="bake on the Dask cluster this scheduler runs (tcp://HOST:PORT): one task a file")
    for flag in ("--in-place", "--ghost", "--strict", "--allow-downgrade") if command == "bake" else ():
        p.add_argument(flag, action="store_true")
    return p


def wanted(argv):
    """Whether a `bake` or `compare` command line is a batch: more than one input, a folder or a glob
    among them, or an output that ends with a slash (one file into a folder)."""
    try:
        args, _ = parser(argv[0], _Quiet).parse_known_args(argv[1:])
    except ValueError:
        return False
    return (len(args.inputs) > 1 or args.output.endswith(("/", os.sep)) or
            any(os.path.isdir(i) or (not os.path.exists(i) and glob.has_magic(i)) for i in args.inputs))


def inputs_of(given, suffix=".blend"):
    """[(input path, its output's place under OUTDIR, with `suffix`)] for the inputs given, each file
    once, in order. Raises BatchError where one names nothing or two outputs would be one."""
    found, seen, places = [], set(), {}
    for arg in given:
        if os.path.isdir(arg):
            here = [(os.path.join(d, n), os.path.relpath(os.path.join(d, n), arg))
                    for d, _, names in sorted(os.walk(arg)) for n in sorted(names)
                    if os.path.splitext(n)[1].lower() in files.INPUTS and not n.startswith(".")]
        elif os.path.exists(arg) or not glob.has_magic(arg):
            here = [(arg, os.path.basename(arg))]
        else:
            here = [(m, os.path.basename(m)) for m in sorted(glob.glob(arg, recursive=True)) if os.path.isfile(m)]
        if not here:
            raise BatchError(f"{arg}: no .blend, .bvh, .glb or .gltf file there")
        for path, rel in here:
            real = os.path.realpath(path)
            if real in seen:
                continue
            seen.add(real)
            place = os.path.splitext(rel)[0] + suffix
            if place in places:
                raise BatchError(f"{places[place]} and {path} would both be baked into {place}; bake them apart")
            places[place] = path
            found.append((path, place))
    return found


def file_argv(command, args, p, path, output):
    """The single-file command line for one input: its options as given."""
    out = [command, path, "-o" if command == "bake" else "--report", output]
    for a in p._actions:
        if a.dest in BATCH_ONLY or not a.option_strings:
            continue
        value, flag = getattr(args, a.dest), a.option_strings[-1]
        if a.dest == "bvh_rotate_mode" and not path.lower().endswith(".bvh"):
            continue  # for the .bvh files among them
        if isinstance(a, argparse._StoreTrueAction):
            out += [flag] if value else []
        elif isinstance(a, argparse._AppendAction):
            out += [x for v in value or () for x in (flag, v)]
        elif value != a.default:
            out += [flag, str(value)]
    return out


class Worker:
    """One headless Blender running cli.serve: bake() hands it one file and waits for its record."""

    def __init__(self, blender, addon_dir):
        r, w = os.pipe()
        env = dict(os.environ, PATH="/usr/bin:" + os.environ.get("PATH", ""))
        env.pop("ROTBLEND_SIGNALS", None)
        try:
            self.p = subprocess.Popen(
                [blender, "-b", "--factory-startup", "--python-exit-code", "3", "--python-expr", WORKER, "--",
                 addon_dir, str(w)], stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                pass_fds=(w,), env=env, preexec_fn=_own_group)
        finally:
            os.close(w)
        self.fd, self.pending, self.busy = r, b"", False

    def bake(self, argv, timeout):
        self.busy = True
        try:
            self.p.stdin.write((json.dumps(argv) + "\n").encode())
            self.p.stdin.flush()
        except BrokenPipeError:
            self.busy = False
            raise self.ended() from None
        try:
            return json.loads(self._line(time.monotonic() + timeout, timeout))
        except ValueError as e:
            raise Lost(f"its Blender said what is no result ({e})") from None
        finally:
            self.busy = False

    def ended(self):
        status = self.p.wait()
        return Lost(f"its Blender ended with status {status}" if status >= 0 else
                    f"its Blender was killed by {signal.Signals(-status).name}")

    def _line(self, deadline, timeout):
        while b"\n" not in self.pending:
            left = deadline - time.monotonic()
            if left <= 0 or not select.select([self.fd], [], [], left)[0]:
                self.kill()
                raise Lost(f"no result in {timeout:g} s: its Blender was stopped")
            chunk = os.read(self.fd, 65536)
            if not chunk:
                raise self.ended()
            self.pending += chunk
        line, self.pending = self.pending.split(b"\n", 1)
        return line

    def signal(self, signum):
        if self.p.poll() is None:
            self.p.send_signal(signum)

    def kill(self):
        if self.p.poll() is None:
            self.p.kill()
            self.p.wait()

    def close(self, grace=30.0):
        try:
            self.p.stdin.close()
            self.p.wait(grace)
        except (OSError, subprocess.TimeoutExpired):
            self.kill()
        os.close(self.fd)


def _own_group():  # in the child: its own process group, so a terminal's Ctrl-C comes only through here
    os.setpgrp()
    for s in (signal.SIGINT, signal.SIGTERM):
        signal.signal(s, signal.SIG_IGN)


def _left_over(output):
    """Removes what a killed worker left of an output: its temporary files (files.written_atomically)."""
    folder, name = os.path.split(os.path.abspath(output))
    ext = os.path.splitext(name)[1]
    for left in glob.glob(os.path.join(glob.escape(folder), f".{glob.escape(name)}.*.part{ext}*")):
        os.remove(left)


def record(command, path, output, result, seconds, attempts):
    """A file's line of the summary, from its worker's result (Lost: every attempt was lost)."""
    rec = dict({"input": path, "output": output, "host": socket.gethostname(), "status": "failed", "reason": None},
               **dict.fromkeys(cli.DIGESTS[command]), seconds=round(seconds, 3), attempts=attempts)
    if isinstance(result, Lost):
        rec["reason"] = f"worker lost twice: {result}"
        return rec
    if result["status"] == 0 and result.get("digest"):
        rec.update(result["digest"], status="baked" if command == "bake" else "compared")
        return rec
    said = [s for s in result["said"].splitlines() if s.strip()]
    errors = [s for s in said if s.startswith("rotblend:")]
    rec["status"] = "interrupted" if result["status"] >= 128 else "failed"
    reason = (errors or said or [f"exit status {result['status']}"])[-1]
    rec["reason"] = reason.removeprefix("rotblend: ").removeprefix("error: ")
    return rec


class Baker:
    """One place a file is baked at a time: its Blender worker, started when first needed and replaced
    when lost. bake() gives the file's record."""

    def __init__(self, blender, addon_dir):
        self.blender, self.addon_dir, self.worker = blender, addon_dir, None

    def bake(self, path, output, argv, timeout, stopping=lambda: False):
        t0, result, attempts = time.monotonic(), None, 0
        while attempts < 2:
            attempts += 1
            try:
                if self.worker is None:
                    self.worker = self.start()
                result = self.worker.bake(argv, timeout)
                break
            except Lost as e:
                result = e
                self.end(kill=True)
                _left_over(output)
                if stopping():
                    break
        if isinstance(result, dict) and result["status"] >= 128:  # it stopped, and its Blender ends
            self.end()
        return record(argv[0], path, output, result, time.monotonic() - t0, attempts)

    def start(self):
        try:
            return Worker(self.blender, self.addon_dir)
        except OSError as e:
            raise Lost(f"Blender ({self.blender}) would not start: {e.strerror}") from None

    def interrupt(self):
        """Stops the file being baked, if one is: it removes what it wrote of it, and its Blender ends."""
        w = self.worker
        if w is not None and w.busy:
            w.signal(signal.SIGTERM)

    def end(self, kill=False):
        w, self.worker = self.worker, None
        if w is not None:
            if kill:
                w.kill()
            w.close()


class Batch:
    """The files, their command lines and records, the summary and the progress line; run() bakes them
    on `workers` Bakers here (cluster.ClusterBatch: on a Dask cluster)."""

    def __init__(self, jobs, argvs, workers, timeout, summary_path, blender, addon_dir):
        self.jobs, self.argvs, self.timeout, self.summary_path = jobs, argvs, timeout, summary_path
        self.blender, self.addon_dir, self.n = blender, addon_dir, min(workers, max(1, len(jobs)))
        self.records, self.lock, self.stop = {}, threading.Lock(), None
        self.bakers, self.todo, self.start = [], queue.Queue(), time.monotonic()

    def run(self, resumed):
        for path, _ in self.jobs:
            if path in resumed:
                self.records[path] = resumed[path]
            else:
                self.todo.put(path)
        before = {s: signal.signal(s, self.on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
        try:
            self.dispatch()
        finally:
            for s, h in before.items():
                signal.signal(s, h)
        for path, output in self.jobs:
            self.records.setdefault(path, dict(record(self.argvs[path][0], path, output, NOT_STARTED, 0.0, 0),
                                               reason="not started: the batch was stopped"))
        self.write_summary()
        return self.records

    def dispatch(self):
        slots = [threading.Thread(target=self.slot, daemon=True) for _ in range(self.n)]
        for t in slots:
            t.start()
        for t in slots:
            while t.is_alive():
                t.join(0.2)

    def on_signal(self, signum, frame):
        if self.stop is None:
            self.stop = signum
            self.interrupt()

    def interrupt(self):
        for b in list(self.bakers):
            b.interrupt()

    def slot(self):
        baker, outputs = Baker(self.blender, self.addon_dir), dict(self.jobs)
        self.bakers.append(baker)
        try:
            while self.stop is None:
                try:
                    path = self.todo.get_nowait()
                except queue.Empty:
                    break
                self.done(path, baker.bake(path, outputs[path], self.argvs[path], self.timeout,
                                           lambda: self.stop is not None))
        finally:
            baker.end()

    def done(self, path, rec):
        with self.lock:
            self.records[path] = rec
            self.write_summary()
            finished = len(self.records)
            failed = sum(r["status"] == "failed" for r in self.records.values())
            rate = (time.monotonic() - self.start) / max(1, finished)
            left = rate * (len(self.jobs) - finished)
            line = (f"rotblend: {finished}/{len(self.jobs)} files, {failed} failed, "
                    f"{int(left // 60)}:{int(left % 60):02d} left")
            end = "\r" if sys.stderr.isatty() and finished < len(self.jobs) else "\n"
            print(line + (" " * 8 if end == "\r" else ""), end=end, file=sys.stderr, flush=True)

    def write_summary(self):
        order = [p for p, _ in self.jobs if p in self.records]
        summary = {"files": [self.records[p] for p in order],
                   "counts": {s: sum(self.records[p]["status"] == s for p in order)
                              for s in ("baked", "compared", "skipped", "failed", "interrupted")},
                   "seconds": round(time.monotonic() - self.start, 3)}
        with files.written_atomically(self.summary_path) as tmp:
            with open(tmp, "w") as f:
                json.dump(summary, f, indent=1)


def resumable(summary_path, jobs):
    """{input: its record, as skipped} for the files an earlier summary says are done and whose output
    is newer than their input."""
    try:
        with open(summary_path) as f:
            earlier = {r["input"]: r for r in json.load(f)["files"]}
    except (OSError, ValueError, KeyError, TypeError):
        return {}
    out = {}
    for path, output in jobs:
        r = earlier.get(path)
        if (r and r.get("status") in DONE and r.get("output") == output and os.path.isfile(output) and
                os.path.getmtime(output) > os.path.getmtime(path)):
            out[path] = dict(r, status="skipped", reason="baked before (--resume)")
    return out


def main(argv, addon_dir, blender):
    """`rotblend bake` or `compare` of many files (argv: from the command on). Returns the exit status."""
    command = argv[0]
    p = parser(command)
    args = p.parse_args(argv[1:])
    try:
        if args.report:
            raise BatchError("--report: a batch writes OUTDIR/summary.json, one record a file"
                             + (", and each file's report beside it" if command == "compare" else ""))
        if args.jobs < 1 or not args.timeout > 0:
            raise BatchError("--jobs must be 1 or more and --timeout more than 0 seconds")
        outdir = args.output
        if os.path.exists(outdir) and not os.path.isdir(outdir) or outdir.lower().endswith((".blend", ".json")):
            raise BatchError(f"-o {outdir}: a batch writes into a folder (OUTDIR/, with the slash)")
        jobs = [(path, os.path.join(outdir, place)) for path, place in inputs_of(args.inputs, SUFFIX[command])]
        argvs = {path: file_argv(command, args, p, path, output) for path, output in jobs}
        for path, output in jobs:  # (an input that cannot be read fails alone, in its record)
            if os.path.exists(path) and os.path.exists(output) and os.path.samefile(path, output):
                raise BatchError(f"{path}: its output is the file itself; give another OUTDIR")
        if shutil.which(blender) is None and not args.scheduler:  # (a cluster's hosts are checked there)
            raise BatchError(f"cannot start Blender ({blender}): not found")
        one = cli.parser().parse_args(argvs[jobs[0][0]])
        cli._options(one)  # the options, checked once before any Blender starts
        for _, output in jobs:
            os.makedirs(os.path.dirname(output) or ".", exist_ok=True)
    except (BatchError, opts.OptionError, files.PathError, OSError) as e:
        print(f"rotblend: error: {e}", file=sys.stderr)
        return 2
    summary_path = os.path.join(outdir, "summary.json")
    resumed = resumable(summary_path, jobs) if args.resume else {}
    setup = (jobs, argvs, args.jobs, args.timeout, summary_path, blender, addon_dir)
    try:
        if args.scheduler:
            from . import cluster
            batch = cluster.ClusterBatch(args.scheduler, *setup)
        else:
            batch = Batch(*setup)
    except BatchError as e:
        print(f"rotblend: error: {e}", file=sys.stderr)
        return 2
    records = batch.run(resumed)
    done = "baked" if command == "bake" else "compared"
    counts = {s: sum(r["status"] == s for r in records.values()) for s in (done, "skipped", "failed")}
    print(f"rotblend: {counts[done]} {done}, {counts['skipped']} skipped (--resume), {counts['failed']} failed "
          f"of {len(jobs)} files in {time.monotonic() - batch.start:.1f} s; {summary_path}")
    for r in records.values():
        if r["status"] == "failed":
            print(f"  failed: {r['input']}: {r['reason']}", file=sys.stderr)
    if batch.stop is not None:
        print(f"rotblend: stopped by {signal.Signals(batch.stop).name}; finished outputs kept", file=sys.stderr)
        return 128 + batch.stop
    return 1 if counts["failed"] else 0
