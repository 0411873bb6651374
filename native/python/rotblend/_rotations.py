"""scipy's rotations and scalar-last quaternions at the package's door. rotblend's quaternions are
scalar-first, (w, x, y, z); scipy's are scalar-last, (x, y, z, w). The functions named in ROTATIONS
take, where they take quaternions, a scipy.spatial.transform.Rotation too, and give a Rotation back
where they were handed one; with scalar_first=False their quaternion arrays, in and out, are
(x, y, z, w). Only the order of the numbers changes here: the math is rotblend._core's."""
import functools
import re

import numpy as np

# name: (its quaternion parameters, whether it gives quaternions)
ROTATIONS = {
    "resample": (("key_quats",), True),
    "resample_many": (("key_quats",), True),
    "slerp": (("a", "b"), True),
    "smooth": (("quats",), True),
    "jitter": (("quats",), False),
    "quat_mul": (("p", "q"), True),
    "rotation_angles": (("a", "b"), False),
    "scheme_speeds": (("key_quats",), False),
    "way_speeds": (("key_quats",), False),
    "quats_to_eulers": (("quats",), False),
    "quat_to_matrix": (("q",), False),
    "eulers_to_quats": ((), True),
    "matrix_to_quat": ((), True),
}


def _is_rotation(x):
    return type(x).__module__.startswith("scipy.spatial.transform") and hasattr(x, "as_quat")


def _quats_in(x, scalar_first):
    """(x as scalar-first quaternions, whether it was a Rotation)."""
    if _is_rotation(x):
        return np.roll(x.as_quat(), 1, axis=-1), True  # as_quat is scalar-last in every scipy
    if scalar_first:
        return x, False
    q = np.asarray(x, dtype=float)
    return (np.roll(q, 1, axis=-1) if q.ndim and q.shape[-1] == 4 else x), False  # else the core says what is wrong


def _quats_out(q, scalar_first, as_rotation):
    if as_rotation:
        from scipy.spatial.transform import Rotation
        return Rotation.from_quat(np.roll(q, -1, axis=-1))
    return q if scalar_first else np.roll(q, -1, axis=-1)


def _parameters(f):
    """The parameter names off the first line of a pybind11 docstring."""
    inside = re.match(r"\w+\((.*)\)", f.__doc__.splitlines()[0]).group(1)
    return [a.split(":")[0].strip() for a in re.split(r",\s*(?=\w+:)", inside)]


def taking_rotations(f, quats, gives):
    params = _parameters(f)
    where = {name: params.index(name) for name in quats}

    @functools.wraps(f)
    def wrapper(*args, scalar_first=True, **kwargs):
        args, handed = list(args), False
        for name, i in where.items():
            if i < len(args):
                args[i], r = _quats_in(args[i], scalar_first)
            elif name in kwargs:
                kwargs[name], r = _quats_in(kwargs[name], scalar_first)
            else:
                r = False
            handed |= r
        out = f(*args, **kwargs)
        return _quats_out(out, scalar_first, handed) if gives else out

    wrapper.__doc__ = f.__doc__ + (
        "\n\nscalar_first (keyword): False for (x, y, z, w) quaternions, scipy's order, in and out"
        + (f"; {', '.join(quats)} may be a scipy.spatial.transform.Rotation" if quats else "")
        + (", and a Rotation handed over gives a Rotation back." if quats and gives else "."))
    return wrapper
