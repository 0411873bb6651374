"""Independent reference blends, written with numpy, scipy.spatial.transform and scipy.interpolate:
the oracle for rotblend.resample. The specification is rotblend's (see native/include/rotblend/
resample.hpp): phantom keys continue the end segments, bspline's phantoms make it start and end on
the end keys, knots extend by the end intervals."""
import numpy as np
from scipy.interpolate import BSpline
from scipy.spatial.transform import Rotation, RotationSpline, Slerp


def as_rotation(wxyz):
    return Rotation.from_quat(np.asarray(wxyz)[..., [1, 2, 3, 0]])


def angle_between(a_wxyz, b_wxyz):
    """Rotation angle between two arrays of quaternions, in radians (q ~ -q)."""
    return (as_rotation(a_wxyz).inv() * as_rotation(b_wxyz)).magnitude()


def extended_knots(times, knots, extra=3):
    """Knots t[-extra] .. t[K-1+extra] (index 0 is t[-extra])."""
    base = np.arange(len(times), dtype=float) if knots == "uniform" else np.asarray(times, float)
    h0, h1 = base[1] - base[0], base[-1] - base[-2]
    before = base[0] - h0 * np.arange(extra, 0, -1)
    after = base[-1] + h1 * np.arange(1, extra + 1)
    return np.concatenate([before, base, after])


def bspline_basis(kv, tau):
    """All cubic B-spline basis values at tau for the knot vector kv (scipy's BSpline)."""
    n = len(kv) - 4
    return BSpline(kv, np.eye(n), 3, extrapolate=False)(tau)


def catmull_rom_weights(t0, t1, t2, t3, tau):
    def lerp(a, b, ta, tb):
        u = (tau - ta) / (tb - ta)
        return (1 - u) * a + u * b
    e = np.eye(4)
    a1, a2, a3 = lerp(e[0], e[1], t0, t1), lerp(e[1], e[2], t1, t2), lerp(e[2], e[3], t2, t3)
    return lerp(lerp(a1, a2, t0, t2), lerp(a2, a3, t1, t3), t1, t2)


class Track:
    """Keys with their segments and knots; index k of a key is k + 1 in arrays with phantoms."""

    def __init__(self, times, quats, scheme, knots):
        self.t = np.asarray(times, float)
        q = np.asarray(quats, float)
        q = q / np.linalg.norm(q, axis=1)[:, None]
        for k in range(1, len(q)):  # each key the sign nearest the previous
            if np.dot(q[k], q[k - 1]) < 0:
                q[k] = -q[k]
        self.q = q
        self.scheme = scheme
        self.kv = extended_knots(self.t, knots)  # kv[3] is key 0's knot
        self.lam_start = self.lam_end = 1.0
        if scheme == "bspline":
            K = len(self.t)
            n0 = bspline_basis(self.kv, self.kv[3])  # basis of P[-1], P[0], ... at the first key
            n1 = bspline_basis(self.kv, self.kv[3 + K - 1])
            self.lam_start = n0[2] / n0[0]
            self.lam_end = n1[K - 1] / n1[K + 1]

    def segment(self, t):
        i = int(np.clip(np.searchsorted(self.t, t, side="right") - 1, 0, len(self.t) - 2))
        u = (t - self.t[i]) / (self.t[i + 1] - self.t[i])
        kn = self.kv[3 + i - 2: 3 + i + 4]  # knots of keys i-2 .. i+3
        return i, u, kn[2] + u * (kn[3] - kn[2]), kn

    def weights(self, i, u, tau, kn):
        if self.scheme == "linear":
            return np.array([0, 1 - u, u, 0])
        if self.scheme == "catmull_rom":
            return catmull_rom_weights(kn[1], kn[2], kn[3], kn[4], tau)
        return bspline_basis(self.kv, tau)[i: i + 4]

    def sample(self, sample_times, inside):
        """inside(i, u, tau, kn) -> wxyz for samples between the keys; the end keys are held."""
        out = []
        for t in sample_times:
            if len(self.t) == 1 or t <= self.t[0]:
                out.append(self.q[0])
            elif t >= self.t[-1]:
                out.append(self.q[-1])
            else:
                out.append(np.asarray(inside(*self.segment(t)), float))
        return np.array(out)


def vector_blend(track, points, back):
    p = np.vstack([points[0] + track.lam_start * (points[0] - points[1]), points,
                   points[-1] + track.lam_end * (points[-1] - points[-2])])

    def inside(i, u, tau, kn):
        w = track.weights(i, u, tau, kn)
        return back(w @ p[i: i + 4])
    return inside


def unwrap_rotvecs(rv):
    out = [rv[0]]
    for r in rv[1:]:
        angle = np.linalg.norm(r)
        axis = r / angle
        n = np.round((axis @ out[-1] - angle) / (2 * np.pi))
        out.append((angle + 2 * np.pi * n) * axis)
    return np.array(out)


def to_wxyz(rot):
    return rot.as_quat()[..., [3, 0, 1, 2]]


def relative_rotvec(a, b):
    return (a.inv() * b).as_rotvec()


def slerp(a, b, u):
    """The short way between two rotations (scipy's rotation vectors have angle <= pi)."""
    return a * Rotation.from_rotvec(u * relative_rotvec(a, b))


def moved(q, rotvec):
    """q (w, x, y, z) times the rotation rotvec, as a quaternion product that carries q's sign on along
    rotvec: a move of more than 180 degrees keeps its direction (scipy's Rotation would pick the sign)."""
    angle = np.linalg.norm(rotvec)
    e = np.r_[np.cos(angle / 2), np.sin(angle / 2) * (rotvec / angle if angle > 0 else np.zeros(3))]
    w, v = q[0], np.asarray(q[1:])
    return np.r_[w * e[0] - v @ e[1:], w * e[1:] + e[0] * v + np.cross(v, e[1:])]


def sphere_slerp(a, b, u):
    """Great-arc blend of two unit quaternions (w, x, y, z) as they are: no sign flip, so it is
    continuous in a and b; between moving points that is what keeps a curve from jumping."""
    omega = np.arctan2(np.linalg.norm(b - (a @ b) * a), a @ b)
    if omega < 1e-12:
        return (1 - u) * a + u * b
    return (np.sin((1 - u) * omega) * a + np.sin(u * omega) * b) / np.sin(omega)


def resample(times, quats, sample_times, method, scheme, knots, order="XYZ", tangents="scheme"):
    tr = Track(times, quats, scheme, knots)
    tr.tangents = tangents
    if len(tr.t) == 1:
        return tr.sample(sample_times, None)
    if method == "quaternion":
        inside = vector_blend(tr, tr.q, lambda v: v / np.linalg.norm(v))
    elif method == "expmap":
        inside = vector_blend(tr, unwrap_rotvecs(as_rotation(tr.q).as_rotvec()),
                              lambda v: to_wxyz(Rotation.from_rotvec(v)))
    elif method == "euler":
        seq = order.lower()  # Blender 'XYZ' applies X first: scipy's extrinsic 'xyz'
        idx = ["xyz".index(c) for c in seq]
        angles = as_rotation(tr.q).as_euler(seq)  # in application order
        angles = np.unwrap(angles, axis=0)
        xyz = np.empty_like(angles)
        xyz[:, idx] = angles
        inside = vector_blend(tr, xyz, lambda v: to_wxyz(Rotation.from_euler(seq, v[idx])))
    elif method == "matrix":
        def project(v):
            u, _, vt = np.linalg.svd(v.reshape(3, 3))
            d = np.sign(np.linalg.det(u @ vt))
            return to_wxyz(Rotation.from_matrix(u @ np.diag([1, 1, d]) @ vt))
        inside = vector_blend(tr, as_rotation(tr.q).as_matrix().reshape(-1, 9), project)
    else:
        inside = geodesic(tr)
    return tr.sample(sample_times, inside)


def catmull_rom_tangents(tr, r):
    """Per key, the non-uniform Catmull-Rom tangent (rotation vector per knot unit) from the logs towards
    the neighbouring keys (r holds the keys with phantoms, r[k + 1] is key k); with tr.tangents
    'clamped', the nearest tangent whose handles lie in their balls (clamped_tangent)."""
    K = len(tr.t)
    knot = tr.kv[2: 3 + K + 1]  # knots of keys -1 .. K
    out = []
    tr.clamped = np.zeros(K, bool)
    for k in range(K):
        lp, lm = relative_rotvec(r[k + 1], r[k + 2]), relative_rotvec(r[k + 1], r[k])
        h0, h1 = knot[k + 1] - knot[k], knot[k + 2] - knot[k + 1]
        v = -lm / h0 - (lp - lm) / (h0 + h1) + lp / h1
        if getattr(tr, "tangents", "scheme") == "clamped":
            # a plain resample's end keys have a phantom on one side, which does not count
            sides = ([] if k == 0 else [(-lm, h0)]) + ([] if k == K - 1 else [(lp, h1)])
            clamped = clamped_tangent(v, sides)
            tr.clamped[k] = not np.allclose(clamped, v, rtol=0, atol=1e-12)
            v = clamped if tr.clamped[k] else v
        out.append(v)
    return out


def clamped_tangent(v, sides):
    """The tangent nearest v whose handle v h / 3 lies, for each side (chord, h), in the ball whose
    diameter runs from the key to the chord's end (the handle of the segment before goes back along
    -v: its side is given as -chord). Found by scipy's SLSQP, not by rotblend's closed form."""
    from scipy.optimize import minimize
    balls = [(3 * c / (2 * h), 3 * np.linalg.norm(c) / (2 * h)) for c, h in sides]  # center, radius
    if all(np.linalg.norm(v - c) <= rad * (1 + 1e-12) for c, rad in balls):
        return v
    cons = [{"type": "ineq", "fun": lambda x, c=c, rad=rad: rad * rad - (x - c) @ (x - c),
             "jac": lambda x, c=c: -2 * (x - c)} for c, rad in balls]
    best = min((minimize(lambda x: (x - v) @ (x - v), x0, jac=lambda x: 2 * (x - v), constraints=cons,
                         method="SLSQP", options={"ftol": 1e-16, "maxiter": 500}).x
                for x0 in [c for c, _ in balls]), key=lambda x: (x - v) @ (x - v))
    return best


def geodesic(tr):
    keys = as_rotation(tr.q)
    first = keys[0] * Rotation.from_rotvec(-tr.lam_start * relative_rotvec(keys[0], keys[1]))
    last = keys[-1] * Rotation.from_rotvec(tr.lam_end * relative_rotvec(keys[-2], keys[-1]))
    r = Rotation.concatenate([first, keys, last])  # r[k + 1] is key k
    if tr.scheme == "linear":
        slerp_scipy = Slerp(tr.t, keys)
        return lambda i, u, tau, kn: to_wxyz(slerp_scipy([tr.t[i] + u * (tr.t[i + 1] - tr.t[i])]))[0]
    if tr.scheme == "catmull_rom":
        # On the 3-sphere: the keys (and phantoms) sign-aligned, each level a great-arc blend as it is.
        q = np.vstack([to_wxyz(first), tr.q, to_wxyz(last)])
        q[0] = q[0] if q[0] @ q[1] >= 0 else -q[0]
        q[-1] = q[-1] if q[-1] @ q[-2] >= 0 else -q[-1]

        omega = [0.5 * angle for angle in (r[:-1].inv() * r[1:]).magnitude()]  # between keys j-1, j on S^3
        v = catmull_rom_tangents(tr, r)

        def inside(i, u, tau, kn):
            t0, t1, t2, t3 = kn[1:5]
            beyond = max(((t2 - t0) / (t1 - t0) - 1) * omega[i], (t2 - t1) / (t3 - t2) * omega[i + 2])
            if beyond + omega[i + 1] > 2 * np.pi / 3 or tr.clamped[i] or tr.clamped[i + 1]:
                # wraps too far for the pyramid: the spherical Bezier with the same end tangents
                h = t2 - t1
                b = [q[i + 1], moved(q[i + 1], v[i] * h / 3), moved(q[i + 2], -v[i + 1] * h / 3), q[i + 2]]
                while len(b) > 1:  # De Casteljau
                    b = [sphere_slerp(x, y, u) for x, y in zip(b[:-1], b[1:])]
                return b[0]
            a1 = sphere_slerp(q[i], q[i + 1], (tau - t0) / (t1 - t0))
            a2 = sphere_slerp(q[i + 1], q[i + 2], (tau - t1) / (t2 - t1))
            a3 = sphere_slerp(q[i + 2], q[i + 3], (tau - t2) / (t3 - t2))
            b1 = sphere_slerp(a1, a2, (tau - t0) / (t2 - t0))
            b2 = sphere_slerp(a2, a3, (tau - t1) / (t3 - t1))
            return sphere_slerp(b1, b2, (tau - t1) / (t2 - t1))
        return inside
    if tr.scheme == "bspline":
        def inside(i, u, tau, kn):
            n = bspline_basis(tr.kv, tau)[i: i + 4]
            c = [1, n[1] + n[2] + n[3], n[2] + n[3], n[3]]
            out = r[i]
            for j in range(1, 4):
                out = out * Rotation.from_rotvec(c[j] * relative_rotvec(r[i + j - 1], r[i + j]))
            return to_wxyz(out)
        return inside
    if tr.scheme == "c2":
        # scipy's RotationSpline on the knots (key indices for uniform knots): its ends are rotblend's
        # at a track's ends, each end segment's mean rate
        knot = tr.kv[3: 3 + len(tr.t)]
        spline = RotationSpline(knot, keys) if len(tr.t) > 1 else None
        return lambda i, u, tau, kn: to_wxyz(spline([tau]))[0]
    # squad: Shoemake's inner points from the Catmull-Rom tangent on the knots (rotation vectors)
    K = len(tr.t)
    knot = tr.kv[2: 3 + K + 1]  # knots of keys -1 .. K
    v = catmull_rom_tangents(tr, r)
    q = np.vstack([to_wxyz(r[k + 1]) for k in range(K)])
    for k in range(1, K):  # the keys' signs, as rotblend aligns them; s_in, s_out carry their key's
        q[k] = q[k] if q[k] @ q[k - 1] >= 0 else -q[k]
    so, si = [], []
    for k in range(K):
        lp = relative_rotvec(r[k + 1], r[k + 2])
        lm = relative_rotvec(r[k + 1], r[k])
        h0, h1 = knot[k + 1] - knot[k], knot[k + 2] - knot[k + 1]
        so.append(moved(q[k], 0.5 * (v[k] * h1 - lp)))
        si.append(moved(q[k], -0.5 * (lm + v[k] * h0)))

    def inside(i, u, tau, kn):
        return sphere_slerp(sphere_slerp(q[i], q[i + 1], u), sphere_slerp(so[i], si[i + 1], u), 2 * u * (1 - u))
    return inside
