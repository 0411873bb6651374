// The binding of smoothing on the rotations themselves: smooth.
#include "arrays.hpp"

#include "rotblend/smooth.hpp"

namespace rotblend::python {

namespace {

namespace sm = rotblend::smooth;

py::array_t<double> smooth(const py::handle& times, const py::handle& quats, const py::object& cutoff_hz,
                           const py::object& fps, int order, const py::object& sigma, const py::object& keep,
                           const py::object& between) {
    const Array t = as_array(times, "times", {-1});
    const py::ssize_t N = t.shape(0);
    const Array q = as_array(quats, "quats", {N, 4});
    if (cutoff_hz.is_none() == sigma.is_none())
        throw InputError("smooth: give cutoff_hz (a Butterworth low-pass) or sigma (a Gaussian), one of them");
    if (!sigma.is_none() && !fps.is_none()) throw InputError("fps: a Gaussian's sigma is in frames and takes no fps");
    if (!cutoff_hz.is_none() && fps.is_none()) throw InputError("fps: cutoff_hz needs the frame rate, fps");
    const std::vector<unsigned char> kept = optional_mask(keep, "keep", N), off = optional_mask(between, "between", N);
    std::vector<double> samples;
    for (py::ssize_t i = 0; i < N; ++i)
        if (off.empty() || !off[i]) samples.push_back(t.data()[i]);
    const double step = sm::even_step(samples.data(), samples.size());
    const sm::Filter f = sigma.is_none() ? sm::low_pass(cutoff_hz.cast<double>(), fps.cast<double>(), step, order)
                                         : sm::gaussian_filter(sigma.cast<double>(), step);
    std::vector<double> out;
    {
        py::gil_scoped_release release;
        out = sm::rotations(t.data(), q.data(), static_cast<std::size_t>(N), f, kept.empty() ? nullptr : kept.data(),
                            off.empty() ? nullptr : off.data());
    }
    auto r = rows_array(N, 4);
    std::copy(out.begin(), out.end(), r.mutable_data());
    return r;
}

double jitter(const py::handle& times, const py::handle& quats, const py::object& keep) {
    const Array t = as_array(times, "times", {-1});
    const Array q = as_array(quats, "quats", {t.shape(0), 4});
    const auto n = static_cast<std::size_t>(t.shape(0));
    const std::vector<unsigned char> kept = optional_mask(keep, "keep", t.shape(0));
    return sm::jitter(q.data(), n, sm::even_step(t.data(), n), kept.empty() ? nullptr : kept.data());
}

}  // namespace

void bind_smooth(py::module_& m) {
    m.def("smooth", &smooth, py::arg("times"), py::arg("quats"), py::kw_only(), py::arg("cutoff_hz") = py::none(),
          py::arg("fps") = py::none(), py::arg("order") = 4, py::arg("sigma") = py::none(),
          py::arg("keep") = py::none(), py::arg("between") = py::none(),
          "Captured motion smoothed on the rotations themselves (Lee and Shin 2002), zero-phase: each sample's "
          "rotation moved by the low-pass of the angular displacements around it, never its numbers one by one.\n\n"
          "times (N,) frames, evenly spaced (every frame, or every step, sampled); quats (N, 4) w x y z.\n"
          "cutoff_hz and fps: a Butterworth low-pass of `order` (1 to 4) run forward and back, as "
          "scipy.signal.filtfilt runs it; or sigma: a Gaussian that wide in frames, cut at 4 sigma. The ends are "
          "extended by reflection through the end sample.\n"
          "keep (N,) booleans: samples that stay as they are (the ends of a range, a hold); the smoothing is "
          "blended in away from each, over one period of the cutoff or 3 sigma.\n"
          "between (N,) booleans: points between the samples (where a curve is checked, a key off the step), "
          "which take the moves of the samples around them, interpolated in time; the rest must be evenly spaced.\n"
          "Returns (N, 4) unit quaternions, each on its input's side.");
    m.def("jitter", &jitter, py::arg("times"), py::arg("quats"), py::arg("keep") = py::none(),
          "How much rotations sampled at evenly spaced times (N >= 3 frames) jitter: the RMS of their angular "
          "acceleration, radians per frame^2, from the changes of the displacements log(q_i^-1 q_(i+1)). keep (N,) "
          "booleans: samples left out, with the accelerations next to them (a step's jump, a hold).");
}

}  // namespace rotblend::python
