"""The keys each target's Output is written with (after output.py, before write_plan): a key every
step whose playback follows the rebake between the samples too (write.hermite_keys), or with a
tolerance the fewest keys within it (write.fitted_keys, rotblend.fit_keys), fitted on all cores."""
import concurrent.futures
import math
import os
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
    """The keys a plan's Output is written with where it writes samples (fit_of)."""
    keys: dict  # write.fitted_keys' form: the fit's with a tolerance, else a key every step (write.hermite_keys)
    angle: float  # radians: the largest angle at a point between the rebake and the keys' playback
    frame: float  # where it is (a key every step; None for a fit)
    every: dict = None  # with a tolerance: the keys of a key every step, in the same form



def fit_of(native, plan, output, options, sampled=None):
    """The Fitted keys of the plan's Output (over the written samples: `sampled`, or written_samples):
    with a tolerance, the fit's (write.fitted_keys), else a key every step that plays the rebake
    between them too (write.hermite_keys). None where nothing is written, or, without a tolerance, no
    segment from its samples."""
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
    fit, fit_angle = write.fitted_keys(native, samples, values, output.modes[a:b], frames, output.mode,
                                       math.radians(options.tolerance) * (1 - 1e-3), options.step, held,
                                       fine & ~every["key"])
    return Fitted(fit, fit_angle, None, every)



def samples_and_fits(native, plans, outputs, options, which=None):
    """Per plan (where `which` is true, default all; None elsewhere): (written_samples, fit_of) of its
    Output. The fits of a bake with a tolerance run on all cores at once: Python threads, each mostly
    inside rotblend.fit_keys, which releases the GIL (numpy and native work alone, nothing of bpy)."""
    return steps.drain(fit_steps(native, plans, outputs, options, which))



def fit_steps(native, plans, outputs, options, which=None):
    """samples_and_fits, as steps (core.steps): ("fitting", plans done, plans) as each is done."""
    which = [True] * len(plans) if which is None else which

    def job(plan, output):
        sampled = written_samples(plan, output)
        return sampled, fit_of(native, plan, output, options, sampled)

    jobs = [n for n, w in enumerate(which) if w]
    out = [None] * len(plans)
    threads = min(len(jobs), os.cpu_count() or 1) if options.tolerance > 0 else 1
    if threads > 1:
        with concurrent.futures.ThreadPoolExecutor(threads) as pool:
            futures = {pool.submit(job, plans[n], outputs[n]): n for n in jobs}
            try:
                for done, f in enumerate(concurrent.futures.as_completed(futures)):
                    out[futures[f]] = f.result()
                    yield "fitting", done + 1, len(jobs)
            finally:  # stopped between steps: the fits not begun are dropped
                for f in futures:
                    f.cancel()
    else:
        for done, n in enumerate(jobs):
            out[n] = job(plans[n], outputs[n])
            yield "fitting", done + 1, len(jobs)
    return out
