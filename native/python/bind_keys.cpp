// The binding of the keys a bake writes: fit_keys, hermite_keys, and Blender's F-curve evaluation.
#include "arrays.hpp"
#include "pending.hpp"

#include "rotblend/fcurve.hpp"
#include "rotblend/fit.hpp"
#include "rotblend/hermite.hpp"

namespace rotblend::python {

namespace {

// A dict of keys as fit_keys and hermite_keys give them (fit::Keys, hermite::Keys): the keys' indexes,
// their handles (values and frames, keys x C), which are aligned, the largest angle measured.
template <class Keys>
py::dict keys_dict(const Keys& k, py::ssize_t C) {
    const auto M = static_cast<py::ssize_t>(k.at.size());
    py::array_t<long long> at(M);
    py::array_t<bool> aligned(M);
    for (py::ssize_t m = 0; m < M; ++m)
        at.mutable_data()[m] = static_cast<long long>(k.at[m]), aligned.mutable_data()[m] = k.aligned[m];
    py::array_t<double> left({M, C}), right({M, C}), left_x({M, C}), right_x({M, C});
    std::copy(k.left.begin(), k.left.end(), left.mutable_data());
    std::copy(k.right.begin(), k.right.end(), right.mutable_data());
    std::copy(k.left_x.begin(), k.left_x.end(), left_x.mutable_data());
    std::copy(k.right_x.begin(), k.right_x.end(), right_x.mutable_data());
    py::dict d;
    d["at"] = at;
    d["left"] = left;
    d["right"] = right;
    d["left_x"] = left_x;
    d["right_x"] = right_x;
    d["aligned"] = aligned;
    d["max_angle"] = k.max_angle;
    return d;
}

py::dict fit_keys(const py::handle& times, const py::handle& values, const std::string& mode, const py::object& fixed,
                  double tolerance, bool smooth, const py::object& checks) {
    const rotblend::tracks::Channels ch = channels_of(mode);
    const Array t = as_array(times, "times", {-1});
    const py::ssize_t N = t.shape(0), C = ch.count();
    const Array v = as_array(values, "values", {N, C});
    const std::vector<unsigned char> fx = optional_mask(fixed, "fixed", N), ck = optional_mask(checks, "checks", N);
    rotblend::fit::Keys k;
    {
        py::gil_scoped_release release;
        k = rotblend::fit::fit(t.data(), v.data(), static_cast<std::size_t>(N), ch, fx.empty() ? nullptr : fx.data(),
                               tolerance, smooth, ck.empty() ? nullptr : ck.data());
    }
    return keys_dict(k, C);
}

// fit_keys_many's curves, each a dict of fit_keys' arguments by name, converted before the fits start.
constexpr const char* fit_args[] = {"times", "values", "mode", "tolerance", "fixed", "smooth", "checks"};

struct FitCurve {
    Array times, values;
    std::vector<unsigned char> fixed, checks;
    rotblend::fit::Curve curve;
};
using PendingFits = Pending<FitCurve, rotblend::fit::Keys>;

std::unique_ptr<PendingFits> fit_keys_many(const py::handle& cases) {
    const std::vector<py::dict> dicts = case_dicts(cases, "fit_keys", fit_args, 4);
    std::vector<FitCurve> in(dicts.size());
    for (std::size_t n = 0; n < in.size(); ++n) {
        auto arg = [&](const char* name) { return argument(dicts[n], name); };
        FitCurve& c = in[n];
        try {
            const rotblend::tracks::Channels ch = channels_of(py::cast<std::string>(arg("mode")));
            c.times = as_array(arg("times"), "times", {-1});
            const py::ssize_t N = c.times.shape(0);
            c.values = as_array(arg("values"), "values", {N, ch.count()});
            c.fixed = optional_mask(arg("fixed"), "fixed", N), c.checks = optional_mask(arg("checks"), "checks", N);
            c.curve = {c.times.data(),
                       c.values.data(),
                       static_cast<std::size_t>(N),
                       ch,
                       c.fixed.empty() ? nullptr : c.fixed.data(),
                       py::cast<double>(arg("tolerance")),
                       arg("smooth").is_none() || py::cast<bool>(arg("smooth")),
                       c.checks.empty() ? nullptr : c.checks.data()};
            rotblend::fit::check(c.curve);  // every error here, before the fits start
        } catch (const py::cast_error&) {
            throw InputError("cases[" + std::to_string(n) + "]: mode must be a str, tolerance a number, smooth a bool");
        } catch (const InputError& e) {
            throw InputError("cases[" + std::to_string(n) + "]: " + e.what());
        }
    }
    return std::make_unique<PendingFits>(
        std::move(in), [](const FitCurve& c) { return rotblend::fit::fit(c.curve); },
        [](rotblend::fit::Keys&& k, const FitCurve& c) -> py::object { return keys_dict(k, c.curve.ch.count()); });
}

py::dict hermite_keys(const py::handle& times, const py::handle& values, const std::string& mode,
                      const py::object& keys, const py::object& corners, const py::handle& pieces, double tolerance,
                      double min_gap) {
    const rotblend::tracks::Channels ch = channels_of(mode);
    const Array t = as_array(times, "times", {-1});
    const py::ssize_t P = t.shape(0), C = ch.count();
    const Array v = as_array(values, "values", {P, C});
    std::vector<unsigned char> k = optional_mask(keys, "keys", P), c = optional_mask(corners, "corners", P);
    if (k.empty()) throw InputError("keys: expected (" + std::to_string(P) + ",) booleans");
    if (c.empty()) c.assign(static_cast<std::size_t>(P), 0);
    const auto pc = py::array_t<unsigned char, py::array::c_style | py::array::forcecast>::ensure(pieces);
    if (!pc || pc.ndim() != 1 || pc.shape(0) != std::max<py::ssize_t>(P - 1, 0))
        throw InputError("pieces: expected (" + std::to_string(std::max<py::ssize_t>(P - 1, 0)) + ",) codes");
    rotblend::hermite::Keys h;
    {
        py::gil_scoped_release release;
        h = rotblend::hermite::place(t.data(), v.data(), static_cast<std::size_t>(P), ch, k.data(), c.data(), pc.data(),
                                     tolerance, min_gap);
    }
    py::dict d = keys_dict(h, C);
    d["worst"] = static_cast<long long>(h.worst);
    return d;
}

py::array_t<double> evaluate_fcurve(const py::handle& co, const py::handle& handle_left, const py::handle& handle_right,
                                    const py::handle& interpolation, const py::handle& frames,
                                    const std::string& extrapolation) {
    const Array c = as_array(co, "co", {-1, 2});
    const py::ssize_t K = c.shape(0);
    const Array hl = as_array(handle_left, "handle_left", {K, 2}), hr = as_array(handle_right, "handle_right", {K, 2});
    const auto ip = py::array_t<int, py::array::c_style | py::array::forcecast>::ensure(interpolation);
    if (!ip || ip.ndim() != 1 || ip.shape(0) != K)
        throw InputError("interpolation: expected (" + std::to_string(K) + ",) codes");
    const Array f = as_array(frames, "frames", {-1});
    if (extrapolation != "CONSTANT" && extrapolation != "LINEAR")
        throw InputError("extrapolation: expected 'CONSTANT' or 'LINEAR' (got '" + extrapolation + "')");
    const std::vector<rotblend::fcurve::Key> keys =
        rotblend::fcurve::stored_keys(c.data(), hl.data(), hr.data(), ip.data(), static_cast<std::size_t>(K));
    return to_numpy(
        rotblend::fcurve::evaluate(keys, f.data(), static_cast<std::size_t>(f.shape(0)), extrapolation == "LINEAR"));
}

}  // namespace

void bind_keys(py::module_& m) {
    m.def("fit_keys", &fit_keys, py::arg("times"), py::arg("values"), py::arg("mode"), py::arg("fixed") = py::none(),
          py::arg("tolerance"), py::arg("smooth") = true, py::arg("checks") = py::none(),
          R"(The fewest Bezier keys with which Blender plays a sampled rotation curve within `tolerance` radians.

times (N,) strictly increasing; values (N, channels) the channels of rotation mode `mode`
('QUATERNION', 'AXIS_ANGLE' or an Euler order) at those times, continuous; fixed (N,) samples that
must be keys (the first and last always are; the slope may change there); checks (N,) points between
the samples, checked like them but never keys (the curve between its samples). Keys are shared by
all channels; a quaternion curve never leaves the hemisphere of the samples it passes. Returns a
dict: at (M,) the sample indices of the keys; left, right (M, channels) their handle values and
left_x, right_x (M, channels) the handles' frames, each channel's own (a third of the way to the
neighbouring key, or where the fit moved them to shape a segment's timing; NaN for the first key's
left and the last key's right); aligned (M,) keys whose handles lie on one line (the inserted ones:
write them ALIGNED, the others FREE); max_angle the largest angle (radians) between a sample's
rotation and Blender's playback of the keys, in Blender's own
single-precision evaluation of the keys as it stores them.)");
    PendingFits::bind(m, "PendingFits", "fit_keys_many's fits, made in the background.");
    m.def("fit_keys_many", &fit_keys_many, py::arg("cases"),
          R"(fit_keys of many curves at once, in the background: the core's workers begin at once.

cases: a list of dicts, each of fit_keys' arguments by name (times, values, mode, tolerance required;
fixed, smooth, checks optional). Every case is checked now, as fit_keys checks it (ValueError naming
the case and the argument). Its arrays are read, not copied (float64, C order), until result()
returns: do not change them before. Returns a PendingFits: wait(seconds) fits on the calling thread
too, for up to that long; done counts the curves fitted; result() waits for all and is the list of
fit_keys' dicts.)");
    m.def("hermite_keys", &hermite_keys, py::arg("times"), py::arg("values"), py::arg("mode"), py::arg("keys"),
          py::arg("corners") = py::none(), py::arg("pieces"), py::arg("tolerance"), py::arg("min_gap") = 0.0,
          R"(The keys with which Blender plays a densely given rotation curve within `tolerance` radians at every point.

times (P,) strictly increasing; values (P, channels) the channels of rotation mode `mode` there,
continuous; keys (P,) the points that must be keys (the first and last must); corners (P,) keys where
the slope may change (one-sided slopes); pieces (P-1,) per piece between neighbouring points 0 cubic
(BEZIER keys, handles a third of the way to the neighbouring key, the curve's own slopes), 1 linear
(LINEAR keys), 2 none (not written: no key added there), changing only at keys. A key is added at a
point (nearest the middle, at least min_gap frames from both keys) wherever the playback strays past
the tolerance at a point between two keys. Returns fit_keys' dict (at, left, right, left_x, right_x,
aligned, max_angle: the largest angle at a point, in double precision) and worst, the point where it is.)");
    m.def("evaluate_fcurve", &evaluate_fcurve, py::arg("co"), py::arg("handle_left"), py::arg("handle_right"),
          py::arg("interpolation"), py::arg("frames"), py::arg("extrapolation") = "CONSTANT",
          R"(Blender's playback of F-curve keys at frames (F,), as Blender computes it (single precision).

co, handle_left, handle_right (K, 2) as the keyframe points' properties, sorted by frame;
interpolation (K,) Blender's codes: CONSTANT 0, LINEAR 1, BEZIER 2 (easing is not modelled);
extrapolation 'CONSTANT' or 'LINEAR', the F-curve's. Returns (F,) values.)");
}

}  // namespace rotblend::python
