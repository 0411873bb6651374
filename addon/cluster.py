"""A batch on a Dask distributed cluster (`rotblend bake IN... -o OUTDIR/ --scheduler ADDRESS`): one
task a file, each baked on a worker by a long-lived Blender of that worker's own (batch.Baker, one a
worker thread), its record sent back into the same summary and progress line as a local batch.

Every worker host needs Blender and the built add-on at the paths this command uses (ROTBLEND_BLENDER,
ROTBLEND_ADDON_DIR), and the inputs and OUTDIR at the same paths (a shared file system), with the
same Python and Dask as here: each worker is checked for Blender and the add-on before the first task.
Ctrl-C stops the files being baked on every worker, and the tasks not started end at once; when
the batch ends, so do the Blenders it started on the workers."""
import socket
import sys
import threading
import time
import uuid

from . import batch

_bakers = {}  # on a worker: {(batch token, thread): its Baker}: each batch its own Blenders
_stopped = set()  # on a worker: the batches Ctrl-C stopped (a cluster outlives them)
_lock = threading.Lock()


def _on_host(addon_dir, blender):
    """Run on every worker before the first task: the add-on on its path, and what the host lacks."""
    import os
    import shutil
    if addon_dir not in sys.path:
        sys.path.insert(0, addon_dir)
    lacks = []
    if not os.path.isdir(os.path.join(addon_dir, "rotblend_addon")):
        lacks.append(f"no built add-on in {addon_dir}")
    if shutil.which(blender) is None:
        lacks.append(f"no Blender ({blender})")
    return socket.gethostname(), lacks


def _bake_on_host(token, path, output, argv, timeout, blender, addon_dir):
    """A task of batch `token` (sent as code): the worker's own copy of this module, imported by name,
    bakes it, so that its Blenders stay from task to task."""
    if addon_dir not in sys.path:
        sys.path.insert(0, addon_dir)
    from rotblend_addon import cluster
    return cluster.bake_here(token, path, output, argv, timeout, blender, addon_dir)


def _on_hosts(what, token, addon_dir):
    """Run on every worker (sent as code): interrupt_here or end_here of its own copy of this module."""
    if addon_dir not in sys.path:
        sys.path.insert(0, addon_dir)
    from rotblend_addon import cluster
    getattr(cluster, what)(token)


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
            import cloudpickle
            from distributed import Client
        except ImportError as e:
            raise batch.BatchError(f"--scheduler needs Dask's distributed (python3-distributed): {e}") from None
        cloudpickle.register_pickle_by_value(sys.modules[__name__])  # the tasks go as code, not by name
        try:
            self.client = Client(address, timeout=10)
        except (OSError, TimeoutError) as e:
            raise batch.BatchError(f"--scheduler {address}: no Dask scheduler there ({e})") from None
        hosts = self.client.run(_on_host, self.addon_dir, self.blender)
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
            futures[self.client.submit(_bake_on_host, token, path, outputs[path], self.argvs[path], self.timeout,
                                       self.blender, self.addon_dir, pure=False)] = path
        pending, stopped = set(futures), False
        try:
            while pending:
                if self.stop is not None and not stopped:
                    # the files being baked stop; the tasks still queued end at once (bake_here)
                    stopped = True
                    self.client.run(_on_hosts, "interrupt_here", token, self.addon_dir)
                for f in [f for f in pending if f.done()]:
                    pending.discard(f)
                    self.done(futures[f], self._record(f, futures[f], outputs[futures[f]]))
                time.sleep(0.05)
        finally:
            try:  # no Blender stays on the cluster once the batch ends
                self.client.run(_on_hosts, "end_here", token, self.addon_dir)
            finally:
                self.client.close()

    def _record(self, future, path, output):
        if future.status == "finished":
            return future.result()
        lost = batch.Lost(f"its Dask task {future.status}: {future.exception()!r}")
        rec = batch.record(self.argvs[path][0], path, output, lost, 0.0, 1)
        rec.update(reason=rec["reason"].removeprefix("worker lost twice: "), host=None)
        return rec
