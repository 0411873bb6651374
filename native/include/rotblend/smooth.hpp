// Smoothing captured motion on the rotations themselves, after Lee and Shin, "General construction of
// time-domain filters for orientation data" (2002). A linear filter whose mask a_k sums to 1 moves a
// value x_i by sum_k a_k (x_{i+k} - x_i): a sum of the displacements between neighbouring samples.
// On SO(3) the displacements are the rotation vectors log(q_j^-1 q_{j+1}) and the move is
// q_i exp(...), so the result is a unit quaternion and no coordinate (no Euler order, no quaternion
// sign) enters: a channel-by-channel filter's renormalizing, gimbal and wrap faults cannot arise.
// The filters are zero-phase, so the motion does not lag: a Butterworth low-pass run forward and back
// (forward-backward filtering, started and padded as scipy.signal.filtfilt does), or a Gaussian.
#pragma once

#include <cstddef>
#include <vector>

namespace rotblend::smooth {

// A Butterworth low-pass as a transfer function b / a (a[0] = 1), as scipy.signal.butter(order, wn)
// makes it: the analog prototype's poles, prewarped, through the bilinear transform.
struct Butterworth {
    std::vector<double> b, a;
};
// order 1 to 4; wn the cutoff as a fraction of the Nyquist frequency, in (0, 1).
Butterworth butterworth(int order, double wn);

// scipy.signal.filtfilt's padding at each end by default: 3 (order + 1) samples.
std::size_t padding(const Butterworth& f);
// y = x (n samples, pad < n) filtered forward and then backward by f, zero-phase: extended at each end
// by `pad` samples reflected through the end sample (odd extension), each pass started in the steady
// state of its first sample, as scipy.signal.filtfilt(b, a, x, padlen=pad). y may not alias x.
void filtfilt(const Butterworth& f, const double* x, std::size_t n, double* y, std::size_t pad);

// The Gaussian's radius in samples: sigma cut off at 4 sigma, as scipy.ndimage does.
std::size_t radius(double sigma);
// y = x (n samples, n > radius(sigma)) convolved with a Gaussian of sigma samples, normalized to sum
// 1, extended at each end by odd reflection as filtfilt is. y may not alias x.
void gaussian(double sigma, const double* x, std::size_t n, double* y);

// A zero-phase low-pass over samples evenly spaced in time.
struct Filter {
    enum class Kind : unsigned char { butterworth, gaussian };
    Kind kind = Kind::butterworth;
    int order = 4;        // butterworth: 1 to 4, run forward and back (the response's order doubles)
    double cutoff = 0.0;  // butterworth: the -6 dB frequency of both passes, in cycles a sample (0, 0.5)
    double sigma = 0.0;   // gaussian: its standard deviation in samples, > 0
};

// A Butterworth low-pass at cutoff_hz over samples `step` frames apart at fps frames a second, or a
// Gaussian of sigma frames over samples `step` frames apart. Throws InputError, naming the argument,
// for a cutoff at or above the Nyquist frequency, an order out of 1 to 4, or a width not above 0.
Filter low_pass(double cutoff_hz, double fps, double step, int order);
Filter gaussian_filter(double sigma, double step);

// The fewest samples the filter runs on: one more than scipy's padding, or than the radius.
std::size_t least_samples(const Filter& f);
// The Butterworth's padding over n samples: three periods of the cutoff, over which its passes settle
// (the steady state they start in is a constant's, and a moving joint is no constant), at least
// scipy's padding and at most n - 1.
std::size_t padding(const Filter& f, std::size_t n);
// How far the smoothing is blended in from a sample that is kept, in samples: half a period of the
// cutoff, or 1.5 sigma (about where the filter's response to a jump there has settled to a tenth).
std::size_t reach(const Filter& f);

// The step between times t (n >= 2, finite), which must be evenly spaced, each within 5% of a step of
// its place (a key a hundredth of a frame off its frame stands in for it): every frame, or every step,
// sampled. Throws InputError naming the first time off its place.
double even_step(const double* t, std::size_t n);

// t: n frames, increasing; q: n rotations there (w, x, y, z; any sign, any nonzero length). The points
// not flagged in `between` (n flags, or null for none) are the filter's samples: evenly spaced
// (even_step), least_samples(f) or more. A point flagged in `between` lies between the samples (where
// a played curve is checked, a key off the step) and takes their moves around it, interpolated in
// time (before the first sample, the first's; after the last, the last's), so that it stays on the
// curve through them. keep (n flags, or null): points that stay as they are (the ends of a range, a
// hold, a step), bit for bit where given as unit quaternions. Each run of samples between kept ones
// is filtered on its own, so that no jump of a step nor a hold's stillness enters it; a run shorter
// than least_samples(f) is left as it is. Away from a kept point the smoothing is blended in over
// reach(f) samples (a smoothstep in the distance). Returns n x 4 unit quaternions, each on its
// input's side (q_out . q_in >= 0). Throws InputError for samples unevenly spaced, a value that is no
// rotation, or, where no point is kept, fewer samples than least_samples(f).
std::vector<double> rotations(const double* t, const double* q, std::size_t n, const Filter& f,
                              const unsigned char* keep, const unsigned char* between);

// How much rotations q (n >= 3, w x y z, any sign and nonzero length) sampled every `step` frames
// jitter: the RMS of their angular acceleration |w_i - w_(i-1)| / step^2 (radians per frame^2), w_i
// the displacement log(q_i^-1 q_(i+1)), the same vector in the frames of both its ends. Smoothing
// takes out what is high in it; a curve at constant angular velocity has none. keep (n flags, or
// null): samples left out, with the accelerations next to them (a step's jump, a hold); 0 where none
// is left.
double jitter(const double* q, std::size_t n, double step, const unsigned char* keep = nullptr);

}  // namespace rotblend::smooth
