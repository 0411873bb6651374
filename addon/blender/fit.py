"""The keys each target's Output is written with (after output.py, before write_plan): a key every
step whose playback follows the rebake between the samples too (write.hermite_keys), or with a
tolerance the fewest keys within it (write.fitted_keys, rotblend.fit_keys_many), fitted on all cores."""
import math
from dataclasses import dataclass

import numpy as np

from ..core import segments, steps
from . import write


def written_samples(plan, output):
    """The samples of the plan's range that its Output is written at, with their values, the holds
    before jumps (write.with_holds) and which are points between the samples (Plan.fine)."""
    a, b = plan.span
    frames = plan.key_frames[a:b + 1]
    inside = (plan.samples >= frames[0]) & (plan.samples <= frames[-1])
    if inside.all():  # views, not copies: a large rig holds these until it is written
        inside = slice(None)
    samples, values, held = write.with_holds(plan.samples[inside], output.values[inside], output.continued[inside],
                                             frames, output.modes[a:b])
    fine = np.zeros(len(samples), bool)
    if plan.fine is not None:
        fine[~held] = plan.fine[inside]
    return samples, values, held, fine


@dataclass
class Fitted:
    """The keys a plan's Output is written with where it writes samples (fit_of, fit_steps)."""
    keys: dict  # write.fitted_keys' form: the fit's with a tolerance, else a key every step (write.hermite_keys)
    angle: float  # radians: the largest angle at a point between the rebake and the keys' playback
    frame: float  # where it is (a key every step; None for a fit)
    every: dict = None  # with a tolerance: the keys of a key every step, in the same form


@dataclass
class ToFit:
    """A plan's keys with a tolerance, waiting for their fits (rotblend.fit_keys' arguments, `curves`)."""
    every: Fitted  # a key every step
    fit: dict  # write.fit_curves' keys kept
    curves: list  # write.fit_curves' (first sample, fit_keys' arguments)

    def fitted(self, results):
        fit, angle = write.fitted_keys(self.fit, self.curves, results)
        return Fitted(fit, angle, None, self.every.keys)


def fit_of(native, plan, output, options, sampled=None):
    """The Fitted keys of the plan's Output (over the written samples: `sampled`, or written_samples):
    without a tolerance a key every step that plays the rebake between them too (write.hermite_keys);
    with one, the fits still to make (a ToFit; its fitted() gives the Fitted keys of
    write.fitted_keys). None where nothing is written, or, without a tolerance, no segment from its
    samples."""
    a, b = plan.span
    if not output.channels or not (options.tolerance > 0 or (output.modes[a:b] == segments.SAMPLES).any()):
        return None
    samples, values, held, fine = sampled or written_samples(plan, output)
    frames = plan.key_frames[a:b + 1]
    linear = ((plan.kinds == segments.LINE) & ~plan.as_blender)[a:b]
    every, angle, frame = write.hermite_keys(native, samples, values, output.modes[a:b], linear, frames, output.mode,
                                             fine, held, math.radians(write.SUBFRAME_BOUND) * 0.9)
    if not options.tolerance > 0:
        return Fitted(every, angle, frame)
    # a hair inside the tolerance: Blender realigns ALIGNED handles in single precision. The fit may key
    # what a key every step keys (the points between samples it needed where the curve turns fast)
    fit, curves = write.fit_curves(samples, values, output.modes[a:b], frames, output.mode,
                                   math.radians(options.tolerance) * (1 - 1e-3), options.step, held,
                                   fine & ~every["key"])
    return ToFit(Fitted(every, angle, frame), fit, curves)


def samples_and_fits(native, plans, outputs, options, which=None):
    """Per plan (where `which` is true, default all; None elsewhere): (written_samples, its Fitted
    keys) of its Output. The fits of a bake with a tolerance run on all cores."""
    return steps.drain(fit_steps(native, plans, outputs, options, which))


def fit_steps(native, plans, outputs, options, which=None):
    """samples_and_fits, as steps (core.steps): ("fitting", plans done, plans) as each is done; with a
    tolerance, every plan's key every step first, then all plans' fits at once (rotblend.fit_keys_many:
    the core's workers and this thread), a plan done when all its curves are."""
    which = [True] * len(plans) if which is None else which
    jobs = [n for n, w in enumerate(which) if w]
    out = [None] * len(plans)
    waiting = []  # (plan, its written_samples, its ToFit)
    finished = 0
    for n in jobs:
        sampled = written_samples(plans[n], outputs[n])
        keys = fit_of(native, plans[n], outputs[n], options, sampled)
        if isinstance(keys, ToFit):
            waiting.append((n, sampled, keys))
        else:
            out[n] = sampled, keys
            finished += 1
            yield "fitting", finished, len(jobs)
    curves = [c for _, _, keys in waiting for _, c in keys.curves]
    counts = np.array([len(keys.curves) for _, _, keys in waiting], int)
    ends = np.cumsum(counts)
    spans = list(zip(ends - counts, ends))  # each plan's curves
    pending = native.fit_keys_many(curves)
    if waiting:
        yield "fitting", finished, len(jobs)  # begun; stopped between steps, the fits not begun are left out
    while not pending.wait(0.1):
        ended = pending.ended()  # a plan is done when all its curves are
        yield "fitting", finished + sum(bool(ended[a:b].all()) for a, b in spans), len(jobs)
    results = iter(pending.result())
    for n, sampled, keys in waiting:
        out[n] = sampled, keys.fitted([next(results) for _ in keys.curves])
    if waiting:
        yield "fitting", len(jobs), len(jobs)
    return out
