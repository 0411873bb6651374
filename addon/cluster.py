"""A batch on a Dask distributed cluster (`rotblend bake IN... -o OUTDIR/ --scheduler ADDRESS`): one
task a file, each baked on a worker by a long-lived Blender of that worker's own (batch.Baker, one a
worker thread), its record sent back into the same summary and progress line as a local batch.

Every worker host needs Blender and the built add-on at the paths this command uses (ROTBLEND_BLENDER,
ROTBLEND_ADDON_DIR), and the inputs and OUTDIR at the same paths (a shared file system), with the
same Python and Dask as here: each worker is checked for Blender and the add-on before the first task.
Ctrl-C stops the files being baked on every worker, and the tasks not started end at once; when
the batch ends, so do the Blenders it started on the workers."""
import threading
import time
import uuid

from . import batch

_bakers = {}  # on a worker: {(batch token, thread): its Baker}: each batch its own Blenders
_stopped = set()  # on a worker: the batches Ctrl-C stopped (a cluster outlives them)
_lock = threading.Lock()


def _sent(addon_dir):
    """The functions a cluster runs: (check, bake, on_hosts), made here as local functions so that
    Dask sends them as code (a local function has no name for pickle to find it by, so Dask's
    cloudpickle sends it by value): the scheduler and the workers need not import rotblend_addon to
    read a task. On a worker each imports this module by name, whose state stays from task to task."""
    def reach():  # the worker's own rotblend_addon, from the add-on's folder there
        import sys
        if addon_dir not in sys.path:
            sys.path.insert(0, addon_dir)

    def check(blender):  # on every worker before the first task: what the host lacks
        import os
        import shutil
        import socket
        reach()
        lacks = []
        if not os.path.isdir(os.path.join(addon_dir, "rotblend_addon")):
            lacks.append(f"no built add-on in {addon_dir}")
        if shutil.which(blender) is None:
            lacks.append(f"no Blender ({blender})")
        return socket.gethostname(), lacks

    def bake(token, path, output, argv, timeout, blender):  # a task of batch `token`: one file
        reach()
        from rotblend_addon import cluster
        return cluster.bake_here(token, path, output, argv, timeout, blender, addon_dir)

    def on_hosts(what, token):  # on every worker: interrupt_here or end_here
        reach()
        from rotblend_addon import cluster
        getattr(cluster, what)(token)

    return check, bake, on_hosts


def bake_here(token, path, output, argv, timeout, blender, addon_dir):
    """On a worker: one file, baked on this thread's Blender; its record (which names this host)."""
    if token in _stopped:  # a task the worker had queued before the batch was stopped
        return dict(batch.record(argv[0], path, output, batch.NOT_STARTED, 0.0, 0),
                    reason="not started: the batch was stopped")
    with _lock:
        baker = _bakers.setdefault((token, threading.get_ident()), batch.Baker(blender, addon_dir))
    return baker.bake(path, output, argv, timeout, lambda: token in _stopped)


def interrupt_here(token):
    """On a worker: batch `token` is stopped; the files its Blenders bake stop."""
    _stopped.add(token)
    with _lock:
        ours = [b for (t, _), b in _bakers.items() if t == token]
    for b in ours:
        b.interrupt()


def end_here(token):
    """On a worker: batch `token` has ended; its Blenders end."""
    with _lock:
        ours = [_bakers.pop(k) for k in [k for k in _bakers if k[0] == token]]
    for b in ours:
        b.end()


class ClusterBatch(batch.Batch):
    """A Batch whose files are tasks on the Dask cluster at `address`."""

    def __init__(self, address, *args):
        super().__init__(*args)
        try:
            from distributed import Client
        except ImportError as e:
            raise batch.BatchError(f"--scheduler needs Dask's distributed (python3-distributed): {e}") from None
        self.check, self.bake, self.on_hosts = _sent(self.addon_dir)
        try:
            self.client = Client(address, timeout=10)
        except (OSError, TimeoutError) as e:
            raise batch.BatchError(f"--scheduler {address}: no Dask scheduler there ({e})") from None
        hosts = self.client.run(self.check, self.blender)
        if not hosts:
            self.client.close()
            raise batch.BatchError(f"--scheduler {address}: the cluster has no workers")
        bad = [f"{w} ({host}): {'; '.join(lacks)}" for w, (host, lacks) in sorted(hosts.items()) if lacks]
        if bad:
            self.client.close()
            raise batch.BatchError("each Dask worker host needs Blender and the add-on: " + ", ".join(bad))

    def dispatch(self):
        token, outputs, futures = uuid.uuid4().hex, dict(self.jobs), {}
        while not self.todo.empty():
            path = self.todo.get()
            futures[self.client.submit(self.bake, token, path, outputs[path], self.argvs[path], self.timeout,
                                       self.blender, pure=False)] = path
        pending, stopped = set(futures), False
        try:
            while pending:
                if self.stop is not None and not stopped:
                    # the files being baked stop; the tasks still queued end at once (bake_here)
                    stopped = True
                    self.client.run(self.on_hosts, "interrupt_here", token)
                for f in [f for f in pending if f.done()]:
                    pending.discard(f)
                    self.done(futures[f], self._record(f, futures[f], outputs[futures[f]]))
                time.sleep(0.05)
        finally:
            try:  # no Blender stays on the cluster once the batch ends
                self.client.run(self.on_hosts, "end_here", token)
            finally:
                self.client.close()

    def _record(self, future, path, output):
        if future.status == "finished":
            return future.result()
        lost = batch.Lost(f"its Dask task {future.status}: {future.exception()!r}")
        rec = batch.record(self.argvs[path][0], path, output, lost, 0.0, 1)
        rec.update(reason=rec["reason"].removeprefix("worker lost twice: "), host=None)
        return rec
