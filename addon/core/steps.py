"""A long job as steps: a generator that yields (phase, done, total) as it goes and returns its result,
so that the panel can show its progress and stop it between steps (operators.py), and everything
else runs it through (drain)."""


def drain(steps, progress=None):
    """Runs the steps to the end; returns their result. progress(phase, done, total) after each."""
    while True:
        try:
            step = next(steps)
        except StopIteration as end:
            return end.value
        if progress is not None:
            progress(*step)


# the share of a bake's time each phase takes, roughly: where the progress bar stands after it
PHASES = {"reading": (0.0, 0.4), "resampling": (0.4, 0.5), "fitting": (0.5, 0.9), "writing": (0.9, 1.0)}


def fraction(phase, done, total):
    """How far a bake has come (0 to 1) after this step."""
    start, end = PHASES.get(phase, (0.0, 1.0))
    return start + (end - start) * (done / total if total else 1.0)
