"""The bake's options: the names are rotblend.resample's, shared by the operator, the command line,
the panel and the reports."""
import math
from dataclasses import asdict, dataclass

METHODS = {
    "geodesic": "Along great arcs on the rotation sphere (slerp family): even speed, shortest paths",
    "quaternion": "Blend quaternion components, then normalize (Blender's own idea, sign-aligned)",
    "expmap": "Blend rotation vectors (logarithms), then exponentiate",
    "euler": "Blend Euler angles, unwrapped to be continuous",
    "matrix": "Blend rotation matrices, then take the nearest rotation (SVD)",
}
SCHEMES = {
    "catmull_rom": "Interpolating cubic: passes through every key, smooth (C1)",
    "linear": "Between neighbouring keys only (geodesic: slerp)",
    "bspline": "Cubic B-spline: passes near the keys, smoother still (C2); starts and ends on the end keys",
    "squad": "Shoemake's spherical cubic (geodesic only): interpolating, C1",
    "c2": "Rotation spline (geodesic only): interpolating, and C2: no jump in angular acceleration at the keys",
}
KNOTS = {
    "time": "Key times as knots: unevenly spaced keys cause no speed jumps",
    "uniform": "Every segment on [0, 1], as in the lecture's weights",
}
TANGENTS = {
    "clamped": "No key's handle reaches past its neighbour or far off its segment (as Blender's Auto "
               "Clamped handles): a slow segment beside a fast one never loops out and back",
    "scheme": "The scheme's own tangents, as published (a slow segment beside a fast one can loop)",
}
TANGENT_SCHEMES = ("catmull_rom", "squad")  # the geodesic schemes with a tangent at each key


def takes_tangents(method, scheme):
    """Whether `tangents` shapes the curve of this method and scheme (geodesic catmull_rom and squad)."""
    return method == "geodesic" and scheme in TANGENT_SCHEMES


TIMINGS = {
    "keys": "Each segment keeps Blender's own timing (handles, easing); the scheme gives the path",
    "scheme": "The scheme's own timing through every key (turns, steps and holds are still kept)",
}
QUATERNION_TURNS = {
    "short": "Quaternion targets take the short way between keys (their long way is a sign flip)",
    "keys": "Quaternion targets keep the turn Blender plays, the long way where their keys flip sign",
}
# what the panel and the reports call each value (the values are the command line's and the module's)
LABELS = {
    "method": {"geodesic": "Geodesic", "quaternion": "Quaternion Components", "expmap": "Exponential Map",
               "euler": "Euler Angles", "matrix": "Matrices (SVD)"},
    "scheme": {"catmull_rom": "Catmull-Rom", "linear": "Linear", "bspline": "B-spline (C2, approximating)",
               "squad": "Squad", "c2": "C2 Interpolating"},
    "knots": {"time": "Key Times", "uniform": "Uniform"},
    "tangents": {"clamped": "Clamped", "scheme": "Scheme's Own"},
    "timing": {"keys": "Blender's Timing", "scheme": "Scheme's Own"},
    "quaternion_turns": {"short": "Short Way", "keys": "As Blender Plays"},
}
ORDERS = ("XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX")
OUTPUT_MODES = {  # identifier: (label, description)
    "KEEP": ("Keep Mode", "Keep each target's rotation mode (Euler written continuous, quaternions "
                                   "sign-continuous)"),
    "QUATERNION": ("Quaternion", "Switch every target to quaternion rotation"),
}

MIN_STEP = 0.02  # frames: Blender 4.0+ merges keys closer than 0.01 when an F-curve updates
MAX_SAMPLES = 10_000_000  # per bake, all targets together: about 1 GB of working arrays
MAX_TOLERANCE = 10.0  # degrees: beyond this a fit no longer plays the rebake, it replaces it
SMOOTH_ORDERS = (1, 2, 3, 4)  # the Butterworth's order, run forward and back


class OptionError(ValueError):
    """An option with a value rotblend does not know."""


@dataclass
class BakeOptions:
    method: str = "geodesic"
    scheme: str = "catmull_rom"
    knots: str = "time"
    tangents: str = "clamped"  # geodesic catmull_rom and squad: see TANGENTS
    timing: str = "keys"
    quaternion_turns: str = "short"
    order: str = "XYZ"  # for method euler, on targets not in an Euler mode (or all, see target_order)
    target_order: bool = True  # Euler-mode targets blend in their own order
    frame_start: float | None = None  # None: each target's first key
    frame_end: float | None = None  # None: each target's last key
    step: float = 1.0
    in_place: bool = False
    output_mode: str = "KEEP"
    bake_modifiers: bool = False  # evaluate through F-curve modifiers (then drop them from the output)
    ghost: bool = False  # add a copy of each rig playing the original action, beside the baked one
    actions: tuple[str, ...] = ()  # bake these actions of the targets (active or in NLA strips); () the active one
    all_actions: bool = False  # bake every action of the targets: the active one and their NLA strips'
    max_samples: int = MAX_SAMPLES  # refuse a bake of more samples than this, all targets together
    strict: bool = False  # refuse the whole bake where one target must be refused (else: bake the rest, and say so)
    tolerance: float = 0.0  # degrees: write the fewest BEZIER keys playing the rebake this close; 0: every step
    smooth: float = 0.0  # Hz: smooth the rotations with a Butterworth low-pass at this cutoff (rotblend.smooth); 0: not
    smooth_sigma: float = 0.0  # frames: smooth them with a Gaussian this wide instead; 0: not
    smooth_order: int = 4  # the Butterworth's order

    @property
    def smoothing(self):
        """rotblend.smooth's filter keywords but the frame rate (cutoff_hz and order, or sigma); None: none."""
        if self.smooth > 0:
            return {"cutoff_hz": self.smooth, "order": self.smooth_order}
        return {"sigma": self.smooth_sigma} if self.smooth_sigma > 0 else None

    def check(self):
        for name, allowed in (("method", METHODS), ("scheme", SCHEMES), ("knots", KNOTS), ("tangents", TANGENTS),
                              ("timing", TIMINGS), ("quaternion_turns", QUATERNION_TURNS), ("order", ORDERS),
                              ("output_mode", OUTPUT_MODES)):
            value = getattr(self, name)
            if value not in allowed:
                raise OptionError(f"{name}: unknown {name} {value!r} (expected one of {', '.join(allowed)})")
        if self.scheme in ("squad", "c2") and self.method != "geodesic":
            raise OptionError(f"scheme: {self.scheme!r} works only with method 'geodesic' (got method {self.method!r})")
        if self.ghost and self.in_place:
            raise OptionError("ghost: plays the original action, which baking in place overwrites; bake into a "
                              "new action to have a ghost")
        for name, unit in (("step", "frames"), ("frame_start", "frames"), ("frame_end", "frames"),
                           ("tolerance", "degrees"), ("smooth", "Hz"), ("smooth_sigma", "frames")):
            value = getattr(self, name)
            if value is not None and not math.isfinite(value):
                raise OptionError(f"{name}: must be a finite number of {unit} (got {value})")
        if not self.step >= MIN_STEP * (1 - 1e-6):  # the UI's float32 0.02 too
            raise OptionError(f"step: must be {MIN_STEP} frames or more (got {self.step}): Blender 4.0 and later "
                              "merge keys closer than 0.01 frame")
        if not 0.0 <= self.tolerance <= MAX_TOLERANCE:
            raise OptionError(f"tolerance: must be 0 (a key every step) to {MAX_TOLERANCE:g} degrees (got "
                              f"{self.tolerance})")
        for name, unit in (("smooth", "Hz: the cutoff"), ("smooth_sigma", "frames: the Gaussian's width")):
            if getattr(self, name) < 0:
                raise OptionError(f"{name}: must be 0 (none) or above, in {unit} (got {getattr(self, name)})")
        if self.smooth > 0 and self.smooth_sigma > 0:
            raise OptionError("smooth: a Butterworth cutoff (smooth) or a Gaussian (smooth_sigma), not both")
        if self.smooth_order not in SMOOTH_ORDERS:
            raise OptionError(f"smooth_order: 1 to 4 (got {self.smooth_order})")
        if not self.max_samples >= 1:
            raise OptionError(f"max_samples: must be 1 or more (got {self.max_samples})")
        if self.actions and self.all_actions:
            raise OptionError("actions: name the actions to bake, or ask for all of them, not both")
        if any(not a for a in self.actions):
            raise OptionError("actions: an action's name is empty")
        if self.frame_start is not None and self.frame_end is not None and self.frame_end < self.frame_start:
            raise OptionError(f"frame_end ({self.frame_end}) is before frame_start ({self.frame_start})")
        return self

    def as_dict(self):
        return {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(self).items()}
