// The binding of resampling: resample, resample_many, and the schemes' speeds at the keys.
#include "arrays.hpp"

#include "rotblend/resample.hpp"

namespace rotblend::python {

namespace {

rotblend::Options options(const std::string& method, const std::string& scheme, const std::string& knots,
                          const std::string& order, const std::string& tangents) {
    rotblend::Options o;
    o.method = rotblend::parse_method(method);
    o.scheme = rotblend::parse_scheme(scheme);
    o.knots = rotblend::parse_knots(knots);
    o.order = rotblend::euler::parse_order(order);
    o.tangents = rotblend::parse_tangents(tangents);
    rotblend::check_options(o);
    return o;
}

// key_times (K,) and key_quats (K, 4), checked against each other.
std::pair<Array, Array> key_arrays(const py::handle& key_times, const py::handle& key_quats) {
    Array kt = as_array(key_times, "key_times", {-1});
    Array kq = as_array(key_quats, "key_quats", {-1, 4});
    if (kq.shape(0) != kt.shape(0))
        throw InputError("key_quats: " + std::to_string(kq.shape(0)) + " quaternions for " +
                         std::to_string(kt.shape(0)) + " key_times");
    return {kt, kq};
}

// The optional intent arrays of a track or of many end to end: turns (segments, 3), kinds
// (segments,) of kind codes or names, progress (samples,). `keep` holds the converted arrays.
struct IntentArrays {
    Array turns, progress, velocities;
    py::array_t<int, py::array::c_style | py::array::forcecast> kinds;
    std::vector<unsigned char> cyclic;
    rotblend::Intent intent;
};

void read_intent(IntentArrays& ia, const py::object& turns, const py::object& kinds, const py::object& progress,
                 const py::object& cyclic, py::ssize_t segments, py::ssize_t samples, py::ssize_t tracks,
                 const py::object& velocities = py::none()) {
    if (!velocities.is_none()) {
        ia.velocities = as_array(velocities, "velocities", {segments + tracks, 3});
        ia.intent.velocities = ia.velocities.data();
    }
    if (!cyclic.is_none()) {
        if (py::isinstance<py::bool_>(cyclic)) {
            ia.cyclic.assign(static_cast<std::size_t>(tracks), cyclic.cast<bool>());
        } else {
            try {
                for (const bool c : cyclic.cast<std::vector<bool>>()) ia.cyclic.push_back(c);
            } catch (const py::cast_error&) {
                throw InputError("cyclic: expected True, False or one of them per track");
            }
            if (static_cast<py::ssize_t>(ia.cyclic.size()) != tracks)
                throw InputError("cyclic: " + std::to_string(ia.cyclic.size()) + " flags for " +
                                 std::to_string(tracks) + " tracks");
        }
        ia.intent.cyclic = ia.cyclic.data();
    }
    if (!turns.is_none()) {
        ia.turns = as_array(turns, "turns", {segments, 3});
        ia.intent.turns = ia.turns.data();
    }
    if (!kinds.is_none()) {
        const py::array a = to_numpy_array(kinds);
        if (a && (a.dtype().kind() == 'U' || a.dtype().kind() == 'O')) {  // names
            std::vector<int> codes;
            for (const py::handle& name : kinds) {
                const std::string n = py::str(name);
                const auto it = std::find(rotblend::kind_names.begin(), rotblend::kind_names.end(), n);
                if (it == rotblend::kind_names.end())
                    throw InputError("kinds: unknown kind '" + n + "' (expected one of curve, linear, constant)");
                codes.push_back(static_cast<int>(it - rotblend::kind_names.begin()));
            }
            ia.kinds = py::array_t<int, py::array::c_style | py::array::forcecast>(
                static_cast<py::ssize_t>(codes.size()), codes.data());
        } else {
            if (!a || (a.dtype().kind() != 'i' && a.dtype().kind() != 'u'))
                throw InputError("kinds: expected segment kinds, as names or integer codes");
            ia.kinds = py::array_t<int, py::array::c_style | py::array::forcecast>::ensure(a);
        }
        if (ia.kinds.ndim() != 1 || ia.kinds.shape(0) != segments)
            throw InputError("kinds: expected shape (" + std::to_string(segments) + ",), got " + shape_of(ia.kinds));
        ia.intent.kinds = ia.kinds.data();
    }
    if (!progress.is_none()) {
        ia.progress = as_array(progress, "progress", {samples});
        ia.intent.progress = ia.progress.data();
    }
}

py::array_t<double> resample(const py::handle& key_times, const py::handle& key_quats, const py::handle& sample_times,
                             const std::string& method, const std::string& scheme, const std::string& knots,
                             const std::string& order, const py::object& turns, const py::object& kinds,
                             const py::object& progress, const py::object& cyclic, const py::object& velocities,
                             const std::string& tangents) {
    const rotblend::Options o = options(method, scheme, knots, order, tangents);
    const auto [kt, kq] = key_arrays(key_times, key_quats);
    const Array st = as_array(sample_times, "sample_times", {-1});
    const auto K = static_cast<std::size_t>(kt.shape(0)), S = static_cast<std::size_t>(st.shape(0));
    IntentArrays ia;
    read_intent(ia, turns, kinds, progress, cyclic, std::max<py::ssize_t>(kt.shape(0) - 1, 0), st.shape(0), 1,
                velocities);
    py::array_t<double> out = rows_array(static_cast<py::ssize_t>(S), 4);
    double* o_ptr = out.mutable_data();
    {
        py::gil_scoped_release release;
        rotblend::resample(kt.data(), kq.data(), K, st.data(), S, o, o_ptr, ia.intent);  // validates its input
    }
    return out;
}

std::vector<std::size_t> offsets(const py::handle& obj, const char* name, py::ssize_t total) {
    const py::array a = to_numpy_array(obj);
    if (!a || (a.dtype().kind() != 'i' && a.dtype().kind() != 'u'))
        throw InputError(std::string(name) + ": expected an array of integers");
    if (a.ndim() != 1 || a.shape(0) < 1)
        throw InputError(std::string(name) + ": expected shape (T + 1,), got " + shape_of(a));
    const auto i = py::array_t<long long, py::array::c_style | py::array::forcecast>::ensure(a);
    std::vector<std::size_t> r(static_cast<std::size_t>(i.shape(0)));
    for (py::ssize_t n = 0; n < i.shape(0); ++n) {
        const long long v = i.data()[n];
        if (v < 0 || v > total || (n == 0 && v != 0) || (n > 0 && v < i.data()[n - 1]))
            throw InputError(std::string(name) + "[" + std::to_string(n) + "] = " + std::to_string(v) +
                             ": offsets must start at 0, never decrease and end at " + std::to_string(total));
        r[static_cast<std::size_t>(n)] = static_cast<std::size_t>(v);
    }
    if (r.back() != static_cast<std::size_t>(total))
        throw InputError(std::string(name) + ": the last offset is " + std::to_string(r.back()) + ", expected " +
                         std::to_string(total));
    return r;
}

py::array_t<double> resample_many(const py::handle& key_offsets, const py::handle& key_times,
                                  const py::handle& key_quats, const py::handle& sample_offsets,
                                  const py::handle& sample_times, const std::string& method, const std::string& scheme,
                                  const std::string& knots, const py::object& order, unsigned threads,
                                  const py::object& turns, const py::object& kinds, const py::object& progress,
                                  const py::object& cyclic, const py::object& velocities, const std::string& tangents) {
    const auto [kt, kq] = key_arrays(key_times, key_quats);
    const Array st = as_array(sample_times, "sample_times", {-1});
    const std::vector<std::size_t> ko = offsets(key_offsets, "key_offsets", kt.shape(0));
    const std::vector<std::size_t> so = offsets(sample_offsets, "sample_offsets", st.shape(0));
    if (ko.size() != so.size())
        throw InputError("sample_offsets: " + std::to_string(so.size() - 1) + " tracks, but key_offsets has " +
                         std::to_string(ko.size() - 1));
    const std::size_t tracks = ko.size() - 1;
    std::vector<rotblend::euler::Order> orders;
    rotblend::Options o;
    if (py::isinstance<py::str>(order)) {
        o = options(method, scheme, knots, order.cast<std::string>(), tangents);
    } else {
        o = options(method, scheme, knots, "XYZ", tangents);
        std::vector<std::string> names;
        try {
            names = order.cast<std::vector<std::string>>();
        } catch (const py::cast_error&) {
            throw InputError("order: expected an Euler order or a list of one per track");
        }
        if (names.size() != tracks)
            throw InputError("order: " + std::to_string(names.size()) + " orders for " + std::to_string(tracks) +
                             " tracks");
        for (std::size_t n = 0; n < tracks; ++n)
            orders.push_back(rotblend::euler::parse_order(names[n], "order[" + std::to_string(n) + "]"));
    }
    IntentArrays ia;
    read_intent(ia, turns, kinds, progress, cyclic, kt.shape(0) - static_cast<py::ssize_t>(tracks), st.shape(0),
                static_cast<py::ssize_t>(tracks), velocities);
    py::array_t<double> out = rows_array(st.shape(0), 4);
    double* o_ptr = out.mutable_data();
    {
        py::gil_scoped_release release;
        rotblend::resample_many(tracks, ko.data(), kt.data(), kq.data(), so.data(), st.data(), o,
                                orders.empty() ? nullptr : orders.data(), o_ptr, threads, ia.intent);
    }
    return out;
}

// scheme_speeds and way_speeds: (K, 2) speeds into and out of each key, from the keys and the shape
// of the intent (no progress).
template <void (*Speeds)(const double*, const double*, std::size_t, const rotblend::Options&, const rotblend::Intent&,
                         double*)>
py::array_t<double> key_speeds(const py::handle& key_times, const py::handle& key_quats, const std::string& method,
                               const std::string& scheme, const std::string& knots, const std::string& order,
                               const py::object& turns, const py::object& kinds, const py::object& cyclic,
                               const py::object& velocities, const std::string& tangents) {
    const rotblend::Options o = options(method, scheme, knots, order, tangents);
    const auto [kt, kq] = key_arrays(key_times, key_quats);
    IntentArrays ia;
    read_intent(ia, turns, kinds, py::none(), cyclic, std::max<py::ssize_t>(kt.shape(0) - 1, 0), 0, 1, velocities);
    py::array_t<double> out({kt.shape(0), py::ssize_t{2}});
    Speeds(kt.data(), kq.data(), static_cast<std::size_t>(kt.shape(0)), o, ia.intent, out.mutable_data());
    return out;
}

}  // namespace

void bind_resample(py::module_& m) {
    m.def("resample", &resample, py::arg("key_times"), py::arg("key_quats"), py::arg("sample_times"),
          py::arg("method") = "geodesic", py::arg("scheme") = "catmull_rom", py::arg("knots") = "time",
          py::arg("order") = "XYZ", py::arg("turns") = py::none(), py::arg("kinds") = py::none(),
          py::arg("progress") = py::none(), py::arg("cyclic") = py::none(), py::arg("velocities") = py::none(),
          py::arg("tangents") = "scheme",
          R"(Rotations between keys, blended properly.

key_times (K,) strictly increasing frames; key_quats (K, 4) (w, x, y, z), any non-zero norm and sign;
sample_times (S,) any frames (outside the keys the end rotation is held).
method: what is blended (quaternion, expmap, euler, matrix, geodesic); scheme: how (linear,
catmull_rom, bspline, squad - geodesic only); knots: uniform (each segment on [0, 1]) or time (the key
times); order: the Euler order for method euler; tangents: scheme (the scheme's own) or clamped
(geodesic catmull_rom and squad take at each key the tangent nearest their own whose Bezier handles
reach neither past the neighbouring keys nor far off their segments, as Blender's Auto Clamped
handles keep to their neighbours: a slow segment beside a fast one does not loop; still C1).
What the animator meant, each optional: turns (K-1, 3) rotation vectors, key k to key k+1, of any
angle (default: the short way); kinds (K-1,) 'curve', 'linear' or 'constant' (or codes 0, 1, 2;
default curve; equal keys with no turn hold); progress (S,) the fraction of its segment each sample
has travelled, NaN for the time fraction (Blender's own timing, from rotblend.read_playback): in a
curve segment the fraction of the curve's way (the angle it turns through) done, but where the curve
turns back on itself inside the segment, which keeps its parameter;
cyclic: the keys loop (the last key is the first again): tangents wrap around the seam;
velocities (K, 3) the angular velocity (radians per frame, the key's own frame) a run of curve
segments starts or ends with at a key where it meets another kind (C1 with a segment kept as Blender
plays it), NaN rows where free (catmull_rom, squad and c2 take it; bspline does not).
The cubic schemes run over curve segments only, split into runs at the others.
Returns (S, 4) unit quaternions, each sample's sign agreeing with the previous one's.)");
    m.def("scheme_speeds", &key_speeds<rotblend::scheme_speeds>, py::arg("key_times"), py::arg("key_quats"),
          py::arg("method") = "geodesic", py::arg("scheme") = "catmull_rom", py::arg("knots") = "time",
          py::arg("order") = "XYZ", py::arg("turns") = py::none(), py::arg("kinds") = py::none(),
          py::arg("cyclic") = py::none(), py::arg("velocities") = py::none(), py::arg("tangents") = "scheme",
          R"(The angular speed of the scheme's curve through these keys (as resample, timed by the scheme), on
each side of each key: (K, 2) radians per frame into and out of key k, NaN where there is no curve
segment on that side.)");
    m.def("way_speeds", &key_speeds<rotblend::way_speeds>, py::arg("key_times"), py::arg("key_quats"),
          py::arg("method") = "geodesic", py::arg("scheme") = "catmull_rom", py::arg("knots") = "time",
          py::arg("order") = "XYZ", py::arg("turns") = py::none(), py::arg("kinds") = py::none(),
          py::arg("cyclic") = py::none(), py::arg("velocities") = py::none(), py::arg("tangents") = "scheme",
          R"(The mean angular speed of the scheme's curve along each curve segment (the angle its way turns
through over the segment's time), on each side of each key as scheme_speeds: (K, 2) radians per frame,
NaN where there is no curve segment on that side. resample travels a curve segment timed by progress by
its way, at this speed times the progress's rate.)");
    m.def("resample_many", &resample_many, py::arg("key_offsets"), py::arg("key_times"), py::arg("key_quats"),
          py::arg("sample_offsets"), py::arg("sample_times"), py::arg("method") = "geodesic",
          py::arg("scheme") = "catmull_rom", py::arg("knots") = "time", py::arg("order") = "XYZ",
          py::arg("threads") = 0, py::arg("turns") = py::none(), py::arg("kinds") = py::none(),
          py::arg("progress") = py::none(), py::arg("cyclic") = py::none(), py::arg("velocities") = py::none(),
          py::arg("tangents") = "scheme",
          R"(resample for many tracks in one call, the GIL released and the tracks spread over every core
(threads=1: on the calling thread alone). Track n has keys key_offsets[n]:key_offsets[n+1] and samples
sample_offsets[n]:sample_offsets[n+1]; order is one Euler order or a list of one per track; turns
and kinds have K_n - 1 rows per track, velocities K_n, progress one per sample, end to end; cyclic
one flag for all or one per track.
Returns (len(sample_times), 4).)");
}

}  // namespace rotblend::python
