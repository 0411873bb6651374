"""rotblend.smooth against an independent construction of the same filter: scipy's Rotation for the
angular displacements, their running sum, scipy.signal.filtfilt (butter) or scipy.ndimage's Gaussian
on it, and each rotation moved by the difference; and its promises and refusals."""
import numpy as np
import pytest
import rotblend
from scipy.ndimage import gaussian_filter1d
from scipy.signal import butter, filtfilt
from scipy.spatial.transform import Rotation


def wxyz(r):
    return r.as_quat()[:, [3, 0, 1, 2]]


def rotations(q):
    return Rotation.from_quat(np.asarray(q)[:, [1, 2, 3, 0]])


def angles_deg(a, b):
    return np.degrees((rotations(a).inv() * rotations(b)).magnitude())


def captured(n=400, noise_deg=2.0, seed=4):
    """A joint swinging through large angles on three axes, with white jitter, and the quaternions'
    signs flipped at random (as files store them)."""
    rng = np.random.default_rng(seed)
    t = np.arange(n, dtype=float)
    clean = Rotation.from_euler("ZXY", np.c_[2.5 * np.sin(t / 40), 1.2 * np.sin(t / 23 + 1), 2.0 * np.cos(t / 31)])
    jitter = Rotation.from_rotvec(rng.normal(scale=np.radians(noise_deg) / np.sqrt(3), size=(n, 3)))
    q = wxyz(clean * jitter)
    q[rng.random(n) < 0.3] *= -1
    return t, q, clean


def oracle(q, smooth):
    """The filter built from scipy: each rotation moved by smooth(x) - x, x the running sum of the
    displacements r_i^-1 r_(i+1) as rotation vectors."""
    r = rotations(q)
    steps = (r[:-1].inv() * r[1:]).as_rotvec()
    x = np.vstack([np.zeros(3), np.cumsum(steps, axis=0)])
    y = np.column_stack([smooth(x[:, c]) for c in range(3)])
    return wxyz(r * Rotation.from_rotvec(y - x))


@pytest.mark.parametrize("order", [1, 2, 3, 4])
@pytest.mark.parametrize("cutoff", [1.5, 6.0, 20.0])
def test_butterworth_is_the_filter_built_from_scipy(order, cutoff):
    t, q, _ = captured()
    b, a = butter(order, cutoff / (120.0 / 2))
    pad = min(len(t) - 1, max(3 * (order + 1), int(np.ceil(3 * 120.0 / cutoff))))  # three periods of the cutoff
    out = rotblend.smooth(t, q, cutoff_hz=cutoff, fps=120.0, order=order)
    # the two transfer functions agree to rounding, which a low cutoff's poles near 1 amplify along the
    # curve (scipy 1.15 against 1.10: 1.5e-8 degrees at 1.5 Hz, order 4)
    assert angles_deg(out, oracle(q, lambda x: filtfilt(b, a, x, padlen=pad))).max() < 1e-6
    assert np.allclose(np.linalg.norm(out, axis=1), 1.0, atol=1e-14)
    assert (np.einsum("ij,ij->i", out, q) >= 0).all()  # each on its input's side


@pytest.mark.parametrize("sigma", [0.7, 2.0, 5.0])
def test_gaussian_is_the_filter_built_from_scipy(sigma):
    t, q, _ = captured()
    r = int(4 * sigma + 0.5)

    def odd_extended_gaussian(x):  # extended by reflection through the end samples, as rotblend does
        e = np.r_[2 * x[0] - x[r:0:-1], x, 2 * x[-1] - x[-2:-r - 2:-1]]
        return gaussian_filter1d(e, sigma, truncate=4.0)[r:-r]

    out = rotblend.smooth(t, q, sigma=sigma)
    assert angles_deg(out, oracle(q, odd_extended_gaussian)).max() < 1e-8


def test_a_step_of_half_a_frame_is_a_sample_rate_twice_the_frames():
    t, q, _ = captured()
    a = rotblend.smooth(t, q, cutoff_hz=5.0, fps=60.0)
    b = rotblend.smooth(t / 2, q, cutoff_hz=5.0, fps=30.0)
    assert np.array_equal(a, b)
    assert np.array_equal(rotblend.smooth(t, q, sigma=3.0), rotblend.smooth(t / 2, q, sigma=1.5))


def channels_filtered(q, b, a):
    """The quaternion's four channels filtered one by one (their signs made continuous first), and
    normalized: what a channel-by-channel filter does at best."""
    q = q.copy()
    for i in range(1, len(q)):
        q[i] *= np.sign(q[i] @ q[i - 1]) or 1.0
    f = np.column_stack([filtfilt(b, a, q[:, c]) for c in range(4)])
    return f / np.linalg.norm(f, axis=1)[:, None]


def rms(x):
    return np.sqrt(np.mean(x ** 2))


def test_it_takes_out_the_jitter_and_not_the_motion():
    b, a = butter(4, 6.0 / 60.0)
    t, q, clean = captured(noise_deg=2.0)
    out = rotblend.smooth(t, q, cutoff_hz=6.0, fps=120.0)
    after, before = angles_deg(out, wxyz(clean)), angles_deg(q, wxyz(clean))
    assert rms(after) < 0.4 * rms(before)
    assert rms(after) < 1.1 * rms(angles_deg(channels_filtered(q, b, a), wxyz(clean)))  # the benchmark has the bar
    t, q, clean = captured(noise_deg=0.0)  # a clean clip: moved less than its channels filtered move it
    moved = angles_deg(rotblend.smooth(t, q, cutoff_hz=6.0, fps=120.0), wxyz(clean))
    assert rms(moved) < 0.6 * rms(angles_deg(channels_filtered(q, b, a), wxyz(clean)))
    assert moved[60:-60].max() < 0.05


def test_kept_samples_stay_bit_for_bit_and_part_the_runs_smoothed():
    t, q, _ = captured()
    q = q / np.linalg.norm(q, axis=1)[:, None]
    q[150:153] = q[150]  # a hold of three frames,
    q[153:] = wxyz(rotations(q[153:]) * Rotation.from_rotvec([0.0, 1.0, 0.0]))  # and a step after it
    keep = np.zeros(len(t), bool)
    keep[[0, 150, 151, 152, len(t) - 1]] = True  # the ends and the hold
    out = rotblend.smooth(t, q, cutoff_hz=6.0, fps=120.0, keep=keep)
    assert np.array_equal(out[keep], q[keep])
    runs = [slice(1, 150), slice(153, len(t) - 1)]  # each filtered on its own: the step rings into neither
    alone = [rotblend.smooth(t[r], q[r], cutoff_hz=6.0, fps=120.0) for r in runs]
    reach = 10  # half a period of 6 Hz at 120 samples a second
    far = np.ones(len(t), bool)
    for k in np.flatnonzero(keep):
        far[max(0, k - reach + 1):k + reach] = False
    for r, a in zip(runs, alone):
        assert angles_deg(out[r][far[r]], a[far[r]]).max() < 1e-12
        near = [0, -1]  # blended in: nearer the input than the run filtered alone
        assert (angles_deg(out[r][near], q[r][near]) < angles_deg(a[near], q[r][near])).all()
    # no ringing from the step (1 radian): filtered across it, the frames beside it move by 9 and 27 degrees
    across = rotblend.smooth(t, q, cutoff_hz=6.0, fps=120.0)
    for beside in (slice(120, 150), slice(153, 175)):
        assert angles_deg(across[beside], q[beside]).max() > 8.0
        assert angles_deg(out[beside], q[beside]).max() < 4.0  # the jitter's 2 degrees taken out, and no more


def test_points_between_the_samples_take_their_moves_interpolated():
    t, q, _ = captured()
    alone = rotblend.smooth(t, q, sigma=2.0)
    fine = np.arange(0.0, t[-1] + 1e-9, 1.0 / 16)  # the samples, and points every 1/16 frame between them
    between = np.abs(fine - np.round(fine)) > 1e-9
    qf = wxyz(Rotation.from_rotvec(np.random.default_rng(2).normal(size=(len(fine), 3))))
    qf[~between] = q
    out = rotblend.smooth(fine, qf, sigma=2.0, between=between)
    assert angles_deg(out[~between], alone).max() < 1e-12
    moves = (rotations(q).inv() * rotations(alone)).as_rotvec()  # each sample's move, in its own frame
    lerped = np.column_stack([np.interp(fine, t, moves[:, c]) for c in range(3)])
    assert angles_deg(out[between], wxyz(rotations(qf[between]) * Rotation.from_rotvec(lerped[between]))).max() < 1e-9


def test_jitter_is_the_rms_angular_acceleration_and_smoothing_takes_it_out():
    t, q, clean = captured(noise_deg=2.0)
    w = (rotations(q)[:-1].inv() * rotations(q)[1:]).as_rotvec()
    expect = np.sqrt(np.mean(np.sum(np.diff(w, axis=0) ** 2, axis=1)))
    assert abs(rotblend.jitter(t, q) - expect) < 1e-12 * expect
    assert abs(rotblend.jitter(t / 4, q) - 16 * expect) < 1e-11 * expect  # a quarter of a frame apart
    steady = wxyz(Rotation.from_rotvec(np.outer(t, [0.01, -0.02, 0.03])))
    assert rotblend.jitter(t, steady) < 1e-12
    smoothed = rotblend.smooth(t, q, cutoff_hz=6.0, fps=120.0)
    assert rotblend.jitter(t, smoothed) < 0.1 * rotblend.jitter(t, q)
    assert rotblend.jitter(t, smoothed) < 1.5 * rotblend.jitter(t, wxyz(clean))
    with pytest.raises(ValueError, match="three samples or more"):
        rotblend.jitter(t[:2], q[:2])
    with pytest.raises(ValueError, match="not evenly spaced"):
        rotblend.jitter(np.delete(t, 5), np.delete(q, 5, 0))


def test_scipy_rotations_in_give_rotations_out():
    t, q, _ = captured()
    r = rotblend.smooth(t, rotations(q), sigma=2.0)
    assert isinstance(r, Rotation)
    assert angles_deg(wxyz(r), rotblend.smooth(t, q, sigma=2.0)).max() < 1e-12


@pytest.mark.parametrize("call, message", [
    (lambda t, q: rotblend.smooth(t, q, cutoff_hz=60.0, fps=120.0), "at or above the Nyquist frequency, 60 Hz"),
    (lambda t, q: rotblend.smooth(t[::2], q[::2], cutoff_hz=40.0, fps=120.0), "Nyquist frequency, 30 Hz"),
    (lambda t, q: rotblend.smooth(t[:15], q[:15], cutoff_hz=5.0, fps=120.0), "16 samples or more"),
    (lambda t, q: rotblend.smooth(t[:8], q[:8], sigma=2.0), "9 samples or more"),
    (lambda t, q: rotblend.smooth(np.delete(t, 7), np.delete(q, 7, 0), sigma=2.0), "not evenly spaced"),
    (lambda t, q: rotblend.smooth(t, q), "give cutoff_hz"),
    (lambda t, q: rotblend.smooth(t, q, cutoff_hz=5.0, sigma=1.0), "one of them"),
    (lambda t, q: rotblend.smooth(t, q, cutoff_hz=5.0), "needs the frame rate"),
    (lambda t, q: rotblend.smooth(t, q, sigma=1.0, fps=30.0), "takes no fps"),
    (lambda t, q: rotblend.smooth(t, q, cutoff_hz=5.0, fps=120.0, order=5), "order: 1 to 4"),
    (lambda t, q: rotblend.smooth(t, q, cutoff_hz=-1.0, fps=120.0), "cutoff_hz: must be a frequency above 0"),
    (lambda t, q: rotblend.smooth(t, q, cutoff_hz=5.0, fps=0.0), "fps: must be a frame rate above 0"),
    (lambda t, q: rotblend.smooth(t, q, sigma=0.0), "sigma: must be a width"),
    (lambda t, q: rotblend.smooth(t, q, sigma=1.0, keep=np.ones(3, bool)), "keep: expected (400,)"),
    (lambda t, q: rotblend.smooth(t, q[:-1], sigma=1.0), "quats"),
    (lambda t, q: rotblend.smooth(t, q, sigma=1.0, between=np.ones(2, bool)), "between: expected (400,)"),
    (lambda t, q: rotblend.smooth(t, q, sigma=1.0, between=np.arange(400) % 3 == 1), "not evenly spaced"),
    (lambda t, q: rotblend.smooth(t, np.where(np.arange(400)[:, None] == 9, 0.0, q), sigma=1.0), "quats[9]"),
    (lambda t, q: rotblend.smooth(np.where(np.arange(400) == 3, np.nan, t), q, sigma=1.0), "times[3]"),
])
def test_bad_input_is_one_clear_error(call, message):
    t, q, _ = captured()
    with pytest.raises(ValueError) as e:
        call(t, q)
    assert message in str(e.value)
