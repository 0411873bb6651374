"""Ctrl-C and SIGTERM on the command line: the run stops where it is, its outputs not yet renamed into
place are removed (files.written_atomically), and it exits 128 + the signal's number (130 for Ctrl-C)
with one line. A signal that comes once the outputs are being renamed into place no longer stops the
run: it has written everything, and ends as it would have. A signal that came while Blender was still
starting, before the handlers here were set, is read from the file scripts/rotblend wrote it to."""
import contextlib
import os
import signal

SIGNALS = (signal.SIGINT, signal.SIGTERM)


class Interrupted(Exception):
    """The run was interrupted by a signal; nothing was written."""

    def __init__(self, signum):
        super().__init__(f"interrupted by {signal.Signals(signum).name}: nothing written")
        self.exit_status = 128 + signum


class Guard:
    """What handled() yields: hold() once every output is written, before they are renamed."""

    def __init__(self):
        self.signum, self.holding, self.stopping, self.deferring = None, False, False, False

    def on_signal(self, signum, frame):
        if self.signum is None:  # the first only: a terminal's Ctrl-C and the wrapper forwarding it are one
            self.signum = signum
            if not self.holding and not self.deferring:
                self.stopping = True
                raise Interrupted(signum)

    def hold(self):
        self.holding = True

    def stopped(self):
        """The Interrupted that stopped the run, where a signal did: an error it caused on its way out
        (an importer turning it into a failure of its own) is still the interruption."""
        return Interrupted(self.signum) if self.stopping else None


def _early_signal():
    """A signal scripts/rotblend passed on before these handlers were set, while Blender was starting
    (whose own handler only flags a Ctrl-C): the number it wrote to the file ROTBLEND_SIGNALS names."""
    path = os.environ.get("ROTBLEND_SIGNALS")
    try:
        with open(path) as f:
            said = f.read().split()
    except (TypeError, OSError):
        return None
    return int(said[0]) if said and said[0].isdigit() else None


_active = []  # the Guard of the handled() block the run is in


@contextlib.contextmanager
def deferred():
    """Within the block a signal waits, and is raised as the block ends: around a call that holds the
    process's output (importers: Python checks for signals wherever it likes, also on the way out of a
    with block, where an exception would leave the output held)."""
    guard = _active[-1] if _active else None
    if guard is None or guard.deferring:
        yield
        return
    guard.deferring = True
    try:
        yield
    finally:
        guard.deferring = False
        guard.stopping |= guard.signum is not None and not guard.holding  # what the block raised, if it did, is it
    if guard.stopping:
        raise Interrupted(guard.signum)


@contextlib.contextmanager
def handled(guard):
    """Within the block, SIGINT and SIGTERM raise Interrupted (in the main thread, between two Python
    steps: a save under way ends first), until the guard holds."""
    before = {s: signal.signal(s, guard.on_signal) for s in SIGNALS}
    _active.append(guard)
    try:
        early = _early_signal()
        if early:
            guard.on_signal(early, None)
        yield guard
    finally:
        _active.remove(guard)
        guard.hold()  # where a handler was Blender's own (set from C, not Python's to give back), ours stays, idle
        for s, handler in before.items():
            if handler is not None:
                signal.signal(s, handler)
