// The Python module `rotblend`: numpy arrays in, numpy arrays out. Every argument is checked here
// (shape, dtype) or in the core (values); bad input raises ValueError naming the argument.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cstdlib>
#include <exception>
#include <iterator>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

#include "rotblend/errors.hpp"
#include "rotblend/euler.hpp"
#include "rotblend/fcurve.hpp"
#include "rotblend/fit.hpp"
#include "rotblend/hermite.hpp"
#include "rotblend/matrix_functions.hpp"
#include "rotblend/metrics.hpp"
#include "rotblend/playback.hpp"
#include "rotblend/quaternion.hpp"
#include "rotblend/resample.hpp"
#include "rotblend/so3.hpp"
#include "rotblend/tracks.hpp"

namespace py = pybind11;
using rotblend::InputError;
using rotblend::quat::Quat;
using rotblend::so3::Mat3;
using rotblend::so3::Vec3;

namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

std::string shape_of(const py::array& a) {
    std::string s = "(";
    for (py::ssize_t d = 0; d < a.ndim(); ++d) s += (d ? ", " : "") + std::to_string(a.shape(d));
    return s + (a.ndim() == 1 ? ",)" : ")");
}

// obj as a numpy array, or a null one where numpy cannot make one of it.
py::array to_numpy_array(const py::handle& obj) {
    try {
        return py::array::ensure(obj);
    } catch (const py::error_already_set&) {
        return py::array();
    }
}

// obj as a C-contiguous float64 array of the given shape (-1: any length), or a ValueError that says
// what `name` should have been.
Array as_array(const py::handle& obj, const char* name, std::vector<py::ssize_t> shape) {
    const py::array a = to_numpy_array(obj);
    if (!a) throw InputError(std::string(name) + ": expected an array of numbers");
    const char kind = a.dtype().kind();
    if (kind != 'f' && kind != 'i' && kind != 'u')
        throw InputError(std::string(name) + ": expected real numbers, got dtype " + std::string(py::str(a.dtype())));
    std::string want = "(";
    for (std::size_t d = 0; d < shape.size(); ++d)
        want += (d ? ", " : "") + (shape[d] < 0 ? std::string(d == 0 ? "N" : "M") : std::to_string(shape[d]));
    want += shape.size() == 1 ? ",)" : ")";
    bool ok = a.ndim() == static_cast<py::ssize_t>(shape.size());
    for (std::size_t d = 0; ok && d < shape.size(); ++d) ok = shape[d] < 0 || a.shape(d) == shape[d];
    if (!ok) throw InputError(std::string(name) + ": expected shape " + want + ", got " + shape_of(a));
    return Array::ensure(a);
}

void check_finite(const Array& a, const char* name) {
    const double* p = a.data();
    for (py::ssize_t n = 0; n < a.size(); ++n)
        if (!std::isfinite(p[n])) throw InputError(std::string(name) + " has a non-finite value at flat index " + std::to_string(n));
}

template <int N>
Eigen::Matrix<double, N, 1> vec(const py::handle& obj, const char* name) {
    const Array a = as_array(obj, name, {N});
    check_finite(a, name);
    return Eigen::Map<const Eigen::Matrix<double, N, 1>>(a.data());
}

Quat nonzero_quat(const py::handle& obj, const char* name) {
    const Quat q = vec<4>(obj, name);
    if (!(q.squaredNorm() > 0.0)) throw InputError(std::string(name) + " is a zero quaternion");
    return q;
}

Mat3 rotation_or_matrix(const py::handle& obj, const char* name) {
    const Array a = as_array(obj, name, {3, 3});
    check_finite(a, name);
    return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(a.data());
}

Eigen::MatrixXd square(const py::handle& obj, const char* name) {
    const Array a = as_array(obj, name, {-1, -1});
    return Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(a.data(), a.shape(0),
                                                                                                   a.shape(1));
}

template <int N>
py::array_t<double> out_vec(const Eigen::Matrix<double, N, 1>& v) {
    py::array_t<double> a(N);
    std::copy(v.data(), v.data() + N, a.mutable_data());
    return a;
}

py::array_t<double> out_mat(const Eigen::MatrixXd& m) {
    py::array_t<double> a({m.rows(), m.cols()});
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(a.mutable_data(), m.rows(), m.cols()) = m;
    return a;
}

rotblend::Options options(const std::string& method, const std::string& scheme, const std::string& knots,
                          const std::string& order) {
    rotblend::Options o;
    o.method = rotblend::parse_method(method);
    o.scheme = rotblend::parse_scheme(scheme);
    o.knots = rotblend::parse_knots(knots);
    o.order = rotblend::euler::parse_order(order);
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
                throw InputError("cyclic: " + std::to_string(ia.cyclic.size()) + " flags for " + std::to_string(tracks) + " tracks");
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
            ia.kinds = py::array_t<int, py::array::c_style | py::array::forcecast>(static_cast<py::ssize_t>(codes.size()), codes.data());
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

// A (rows, cols) array for a native result. A large one (4 MB or more) starts on a 2 MB boundary and,
// on Linux, asks for huge pages, so that the kernel backs all of it with 2 MB pages: 1,000,000
// resampled rotations fault in 16 pages rather than 8,000 (~10 us each in a VM). numpy asks for huge
// pages too, but its blocks seldom start on a boundary, and the 4 KB pages at their ends cost as
// much as the work (linear resampling 15 -> 9 ms here).
py::array_t<double> rows_array(py::ssize_t rows, py::ssize_t cols) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    constexpr std::size_t huge = std::size_t{2} << 20;
    const std::size_t bytes = static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols) * sizeof(double);
    if (bytes >= 2 * huge) {
        const std::size_t whole = (bytes + huge - 1) / huge * huge;
        void* p = nullptr;
        if (posix_memalign(&p, huge, whole) != 0) throw std::bad_alloc();
        madvise(p, whole, MADV_HUGEPAGE);  // advice: where the kernel has no huge page, 4 KB pages serve
        const py::capsule owner(p, [](void* q) { std::free(q); });
        return py::array_t<double>({rows, cols}, static_cast<double*>(p), owner);
    }
#endif
    return py::array_t<double>({rows, cols});
}

py::array_t<double> resample(const py::handle& key_times, const py::handle& key_quats, const py::handle& sample_times,
                             const std::string& method, const std::string& scheme, const std::string& knots,
                             const std::string& order, const py::object& turns, const py::object& kinds,
                             const py::object& progress, const py::object& cyclic, const py::object& velocities) {
    const rotblend::Options o = options(method, scheme, knots, order);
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
    if (a.ndim() != 1 || a.shape(0) < 1) throw InputError(std::string(name) + ": expected shape (T + 1,), got " + shape_of(a));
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
                                  const py::object& cyclic, const py::object& velocities) {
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
        o = options(method, scheme, knots, order.cast<std::string>());
    } else {
        o = options(method, scheme, knots, "XYZ");
        std::vector<std::string> names;
        try {
            names = order.cast<std::vector<std::string>>();
        } catch (const py::cast_error&) {
            throw InputError("order: expected an Euler order or a list of one per track");
        }
        if (names.size() != tracks)
            throw InputError("order: " + std::to_string(names.size()) + " orders for " + std::to_string(tracks) + " tracks");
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

const double* optional_row(const py::object& obj, const char* name, int n, Array& keep) {
    if (obj.is_none()) return nullptr;
    keep = as_array(obj, name, {n});
    check_finite(keep, name);
    return keep.data();
}

template <class Names>
py::tuple names_tuple(const Names& names) {
    py::list l;
    for (const auto& n : names) l.append(py::str(std::string(n)));
    return py::tuple(l);
}


// a (N,) finite and strictly increasing, or a ValueError naming the first index that is not.
void check_increasing(const Array& a, const char* name) {
    check_finite(a, name);
    for (py::ssize_t n = 1; n < a.shape(0); ++n)
        if (!(a.data()[n] > a.data()[n - 1]))
            throw InputError(std::string(name) + "[" + std::to_string(n) + "] is not greater than " + name + "[" +
                             std::to_string(n - 1) + "]");
}

// (N, 4) rows as unit quaternions; a zero row is an error naming it.
Array unit_quats(const py::handle& obj, const char* name, py::ssize_t rows) {
    const Array a = as_array(obj, name, {rows, 4});
    const std::vector<double> q = rotblend::tracks::unit_quats(a.data(), static_cast<std::size_t>(a.shape(0)), name);
    Array out({a.shape(0), py::ssize_t{4}});
    std::copy(q.begin(), q.end(), out.mutable_data());
    return out;
}

template <class T>
py::array_t<T> to_numpy(const std::vector<T>& v) {
    py::array_t<T> a(static_cast<py::ssize_t>(v.size()));
    std::copy(v.begin(), v.end(), a.mutable_data());
    return a;
}

// The vector's own memory, handed to numpy: no copy (a bake holds every target's comparison at once,
// and fresh memory costs a page fault per 4 KB, ~10 us in a VM).
template <class T>
py::array_t<T> to_numpy(std::vector<T>&& v) {
    auto* held = new std::vector<T>(std::move(v));
    const py::capsule owner(held, [](void* p) { delete static_cast<std::vector<T>*>(p); });
    return py::array_t<T>(static_cast<py::ssize_t>(held->size()), held->data(), owner);
}

py::dict speed_dict(rotblend::metrics::Speed&& sp, const double* key_frames) {
    const py::object worst_frame =  // read before segment_ratio moves
        sp.segment_ratio.empty() ? py::object(py::none()) : py::object(py::float_(key_frames[sp.worst_segment]));
    py::dict d;
    d["per_interval"] = to_numpy(std::move(sp.per_interval));
    d["max_acceleration"] = sp.max_acceleration;
    d["segment_ratio"] = to_numpy(std::move(sp.segment_ratio));
    d["segment_acceleration"] = to_numpy(std::move(sp.segment_acceleration));
    d["worst_segment_ratio"] = sp.worst_segment_ratio;
    d["worst_segment_frame"] = worst_frame;
    return d;
}

// compare's arguments in order, the first four required: its binding and compare_many's cases take
// their names from this one list.
constexpr const char* compare_args[] = {"frames",          "blender_quats",   "rebaked_quats", "key_frames",
                                        "key_quats",       "blender_at_keys", "rebaked_at_keys", "raw_quats",
                                        "raw_key_quats",   "raw_eulers"};
constexpr int compare_required = 4;

// One comparison's arguments, shape-checked (their values are checked by the core), and the arrays
// its input points into, held for as long as it runs.
struct CompareCase {
    std::vector<Array> held;
    rotblend::metrics::CompareInput in;
};

CompareCase compare_case(const py::handle& frames, const py::handle& blender_quats, const py::handle& rebaked_quats,
                         const py::handle& key_frames, const py::object& key_quats, const py::object& blender_at_keys,
                         const py::object& rebaked_at_keys, const py::object& raw_quats, const py::object& raw_key_quats,
                         const py::object& raw_eulers) {
    CompareCase c;
    c.held.reserve(10);  // the input points into these: no reallocation
    auto held = [&](Array a) { return c.held.emplace_back(std::move(a)).data(); };
    rotblend::metrics::CompareInput& in = c.in;
    in.frames = held(as_array(frames, "frames", {-1}));
    in.key_frames = held(as_array(key_frames, "key_frames", {-1}));
    const py::ssize_t S = c.held[0].shape(0), K = c.held[1].shape(0);
    in.S = static_cast<std::size_t>(S), in.K = static_cast<std::size_t>(K);
    in.blender = held(as_array(blender_quats, "blender_quats", {S, 4}));
    in.rebaked = held(as_array(rebaked_quats, "rebaked_quats", {S, 4}));
    auto optional = [&](const py::object& obj, const char* name, py::ssize_t rows, py::ssize_t cols) -> const double* {
        return obj.is_none() ? nullptr : held(as_array(obj, name, {rows, cols}));
    };
    in.key_quats = optional(key_quats, "key_quats", K, 4);
    in.blender_at_keys = optional(blender_at_keys, "blender_at_keys", K, 4);
    in.rebaked_at_keys = optional(rebaked_at_keys, "rebaked_at_keys", K, 4);
    in.raw_quats = optional(raw_quats, "raw_quats", S, 4);
    in.raw_key_quats = optional(raw_key_quats, "raw_key_quats", K, 4);
    in.raw_eulers = optional(raw_eulers, "raw_eulers", S, 3);
    return c;
}

// Each series' memory goes to numpy as it is (to_numpy of an rvalue): c is left empty.
py::dict comparison_dict(rotblend::metrics::Comparison&& c, const rotblend::metrics::CompareInput& in) {
    py::dict out, d;
    d["per_frame"] = to_numpy(std::move(c.deviation.degrees));
    d["max"] = c.deviation.max;
    d["mean"] = c.deviation.mean;
    d["frame_of_max"] = in.frames[c.deviation.argmax];
    out["deviation"] = d;
    out["speed_blender"] = speed_dict(std::move(c.speed_blender), in.key_frames);
    out["speed_rebaked"] = speed_dict(std::move(c.speed_rebaked), in.key_frames);
    out["corners_blender"] = to_numpy(std::move(c.corners_blender));
    out["corners_rebaked"] = to_numpy(std::move(c.corners_rebaked));
    if (c.keys_on_frames) {
        out["turns_blender"] = to_numpy(std::move(c.turns_blender));
        out["turns_rebaked"] = to_numpy(std::move(c.turns_rebaked));
    }
    auto frames_of = [&](const std::vector<std::size_t>& idx, const double* at) {
        std::vector<double> v;
        for (std::size_t i : idx) v.push_back(at[i]);
        return to_numpy(std::move(v));
    };
    if (in.key_quats) {
        if (in.blender_at_keys) out["key_fidelity_blender"] = to_numpy(std::move(c.key_fidelity_blender));
        if (in.rebaked_at_keys) out["key_fidelity_rebaked"] = to_numpy(std::move(c.key_fidelity_rebaked));
        out["hold_drift_blender"] = to_numpy(std::move(c.hold_drift_blender));
        out["hold_drift_rebaked"] = to_numpy(std::move(c.hold_drift_rebaked));
    }
    if (c.min_norm) out["min_norm"] = *c.min_norm;
    if (in.raw_key_quats) out["long_way_segments"] = frames_of(c.long_way_segments, in.key_frames);
    if (in.raw_eulers) out["euler_jumps"] = frames_of(c.euler_jumps, in.frames);
    return out;
}

py::dict compare(const py::handle& frames, const py::handle& blender_quats, const py::handle& rebaked_quats,
                 const py::handle& key_frames, const py::object& key_quats, const py::object& blender_at_keys,
                 const py::object& rebaked_at_keys, const py::object& raw_quats, const py::object& raw_key_quats,
                 const py::object& raw_eulers) {
    const CompareCase c = compare_case(frames, blender_quats, rebaked_quats, key_frames, key_quats, blender_at_keys,
                                       rebaked_at_keys, raw_quats, raw_key_quats, raw_eulers);
    return comparison_dict(rotblend::metrics::compare(c.in), c.in);
}

// compare_many's comparisons, run on a thread of their own that never takes the GIL (all_cores: each
// on two cores where long enough; else one core's worth, the caller going on with the others, as a
// bake writes its keys meanwhile); result() collects them.
class PendingComparisons {
public:
    PendingComparisons(std::vector<CompareCase> cases, bool all_cores)
        : cases_(std::move(cases)), results_(cases_.size()), worker_([this, all_cores] {
              try {
                  for (std::size_t n = 0; n < cases_.size(); ++n)
                      results_[n] = rotblend::metrics::compare(cases_[n].in, all_cores);
              } catch (...) {  // checked before the thread started: only running out of memory is left
                  error_ = std::current_exception();
              }
          }) {}
    PendingComparisons(const PendingComparisons&) = delete;
    PendingComparisons& operator=(const PendingComparisons&) = delete;
    ~PendingComparisons() {  // dropped unread (a bake that failed meanwhile): other Python threads run while it ends
        if (!worker_.joinable()) return;
        if (PyGILState_Check()) {
            py::gil_scoped_release unlocked;
            wait();
        } else {
            wait();
        }
    }

    py::list result() {
        {
            py::gil_scoped_release unlocked;  // other Python threads run while this one waits
            wait();
        }
        if (error_) std::rethrow_exception(error_);
        if (!collected_) {  // the results' memory moves into the dicts: the first call makes them, any other returns them
            py::list out;
            for (std::size_t n = 0; n < cases_.size(); ++n)
                out.append(comparison_dict(std::move(results_[n]), cases_[n].in));
            collected_ = std::move(out);
        }
        return py::reinterpret_borrow<py::list>(collected_);
    }

private:
    void wait() {
        if (worker_.joinable()) worker_.join();
    }
    std::vector<CompareCase> cases_;
    std::vector<rotblend::metrics::Comparison> results_;
    py::object collected_;  // result()'s list, once made
    std::exception_ptr error_;
    std::thread worker_;  // last: it starts once the members it uses are made
};

std::unique_ptr<PendingComparisons> compare_many(const py::handle& cases, bool all_cores) {
    if (!py::isinstance<py::sequence>(cases) || py::isinstance<py::str>(cases))
        throw InputError("cases: expected a list of dicts of compare's arguments");
    std::vector<CompareCase> out;
    const py::sequence seq = py::reinterpret_borrow<py::sequence>(cases);
    out.reserve(seq.size());
    for (std::size_t n = 0; n < seq.size(); ++n) {
        const std::string where = "cases[" + std::to_string(n) + "]";
        const py::object item = seq[n];
        if (!py::isinstance<py::dict>(item)) throw InputError(where + ": expected a dict of compare's arguments");
        const py::dict d = py::reinterpret_borrow<py::dict>(item);
        for (const auto& kv : d) {
            const std::string key = py::str(kv.first);
            if (std::find_if(std::begin(compare_args), std::end(compare_args), [&](const char* m) { return key == m; }) ==
                std::end(compare_args))
                throw InputError(where + ": compare has no argument '" + key + "'");
        }
        auto arg = [&](int i) -> py::object {
            if (d.contains(compare_args[i])) return d[compare_args[i]];
            if (i < compare_required) throw InputError(std::string("needs '") + compare_args[i] + "'");
            return py::none();
        };
        try {
            out.push_back(compare_case(arg(0), arg(1), arg(2), arg(3), arg(4), arg(5), arg(6), arg(7), arg(8), arg(9)));
            rotblend::metrics::check(out.back().in);  // every error here, before the thread starts
        } catch (const InputError& e) {
            throw InputError(where + ": " + e.what());
        }
    }
    return std::make_unique<PendingComparisons>(std::move(out), all_cores);
}

// scheme_speeds and way_speeds: (K, 2) speeds into and out of each key, from the keys and the shape
// of the intent (no progress).
template <void (*Speeds)(const double*, const double*, std::size_t, const rotblend::Options&, const rotblend::Intent&,
                         double*)>
py::array_t<double> key_speeds(const py::handle& key_times, const py::handle& key_quats, const std::string& method,
                               const std::string& scheme, const std::string& knots, const std::string& order,
                               const py::object& turns, const py::object& kinds, const py::object& cyclic,
                               const py::object& velocities) {
    const rotblend::Options o = options(method, scheme, knots, order);
    const auto [kt, kq] = key_arrays(key_times, key_quats);
    IntentArrays ia;
    read_intent(ia, turns, kinds, py::none(), cyclic, std::max<py::ssize_t>(kt.shape(0) - 1, 0), 0, 1, velocities);
    py::array_t<double> out({kt.shape(0), py::ssize_t{2}});
    Speeds(kt.data(), kq.data(), static_cast<std::size_t>(kt.shape(0)), o, ia.intent, out.mutable_data());
    return out;
}

// The key times, path times and path quaternions of read_playback and coarse_segments, checked alike.
struct PathArrays {
    Array kt, pt, pq;
    std::size_t K, P;
};

PathArrays path_arrays(const py::handle& key_times, const py::handle& path_times, const py::handle& path_quats) {
    Array kt = as_array(key_times, "key_times", {-1});
    Array pt = as_array(path_times, "path_times", {-1});
    Array pq = as_array(path_quats, "path_quats", {pt.shape(0), 4});
    check_increasing(kt, "key_times");
    const auto K = static_cast<std::size_t>(kt.shape(0)), P = static_cast<std::size_t>(pt.shape(0));
    return {kt, pt, pq, K, P};
}

py::array_t<bool> coarse_segments(const py::handle& key_times, const py::handle& path_times, const py::handle& path_quats) {
    const PathArrays a = path_arrays(key_times, path_times, path_quats);
    std::vector<char> c;
    {
        py::gil_scoped_release release;
        c = rotblend::playback::coarse_segments(a.kt.data(), a.K, a.pt.data(), a.pq.data(), a.P);
    }
    py::array_t<bool> out(static_cast<py::ssize_t>(c.size()));
    std::copy(c.begin(), c.end(), out.mutable_data());
    return out;
}

py::dict read_playback(const py::handle& key_times, const py::handle& path_times, const py::handle& path_quats,
                       const py::handle& path_channels, bool short_turns) {
    const PathArrays a = path_arrays(key_times, path_times, path_quats);
    const Array pc = as_array(path_channels, "path_channels", {a.pt.shape(0), -1});
    const std::size_t K = a.K;
    rotblend::playback::Reading r;
    {
        py::gil_scoped_release release;
        r = rotblend::playback::read(a.kt.data(), K, a.pt.data(), a.pq.data(), pc.data(),
                                     static_cast<std::size_t>(pc.shape(1)), a.P, short_turns);
    }
    const py::ssize_t segs = static_cast<py::ssize_t>(K ? K - 1 : 0);
    py::array_t<double> turns({segs, py::ssize_t{3}});
    std::copy(r.turns.begin(), r.turns.end(), turns.mutable_data());
    py::array_t<bool> on_arc(segs), coarse(segs), tracked(segs);
    for (py::ssize_t k = 0; k < segs; ++k)
        on_arc.mutable_data()[k] = r.on_arc[k], coarse.mutable_data()[k] = r.coarse[k], tracked.mutable_data()[k] = r.tracked[k];
    py::dict d;
    d["turns"] = turns;
    d["on_arc"] = on_arc;
    d["coarse"] = coarse;
    d["tracked"] = tracked;
    d["arc_progress"] = to_numpy(std::move(r.arc_progress));
    d["chord_progress"] = to_numpy(std::move(r.chord_progress));
    d["path_progress"] = to_numpy(std::move(r.path_progress));
    d["key_speed"] = to_numpy(std::move(r.key_speed));
    for (auto [name, v] : {std::pair<const char*, std::vector<double>*>{"velocity_into", &r.velocity_into},
                           {"velocity_out", &r.velocity_out}}) {
        py::array_t<double> a({static_cast<py::ssize_t>(K), py::ssize_t{3}});
        std::copy(v->begin(), v->end(), a.mutable_data());
        d[name] = a;
    }
    return d;
}

// A rotation mode's name ('QUATERNION', 'AXIS_ANGLE' or an Euler order) as its channels.
rotblend::tracks::Channels channels_of(const std::string& mode) {
    rotblend::tracks::Channels ch;
    if (mode == "QUATERNION") ch.kind = rotblend::tracks::Channels::quaternion;
    else if (mode == "AXIS_ANGLE") ch.kind = rotblend::tracks::Channels::axis_angle;
    else ch.kind = rotblend::tracks::Channels::euler, ch.order = rotblend::euler::parse_order(mode, "mode");
    return ch;
}

// (N,) booleans, or null for None.
std::vector<unsigned char> optional_mask(const py::object& obj, const char* name, py::ssize_t n) {
    if (obj.is_none()) return {};
    const auto a = py::array_t<bool, py::array::c_style | py::array::forcecast>::ensure(obj);
    if (!a || a.ndim() != 1 || a.shape(0) != n)
        throw InputError(std::string(name) + ": expected (" + std::to_string(n) + ",) booleans");
    return std::vector<unsigned char>(a.data(), a.data() + n);
}

// A dict of keys as fit_keys and hermite_keys give them (fit::Keys, hermite::Keys): the keys' indexes,
// their handles (values and frames, keys x C), which are aligned, the largest angle measured.
template <class Keys>
py::dict keys_dict(const Keys& k, py::ssize_t C) {
    const auto M = static_cast<py::ssize_t>(k.at.size());
    py::array_t<long long> at(M);
    py::array_t<bool> aligned(M);
    for (py::ssize_t m = 0; m < M; ++m) at.mutable_data()[m] = static_cast<long long>(k.at[m]), aligned.mutable_data()[m] = k.aligned[m];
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

py::dict hermite_keys(const py::handle& times, const py::handle& values, const std::string& mode, const py::object& keys,
                      const py::object& corners, const py::handle& pieces, double tolerance, double min_gap) {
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
    if (!ip || ip.ndim() != 1 || ip.shape(0) != K) throw InputError("interpolation: expected (" + std::to_string(K) + ",) codes");
    const Array f = as_array(frames, "frames", {-1});
    if (extrapolation != "CONSTANT" && extrapolation != "LINEAR")
        throw InputError("extrapolation: expected 'CONSTANT' or 'LINEAR' (got '" + extrapolation + "')");
    const std::vector<rotblend::fcurve::Key> keys =
        rotblend::fcurve::stored_keys(c.data(), hl.data(), hr.data(), ip.data(), static_cast<std::size_t>(K));
    return to_numpy(rotblend::fcurve::evaluate(keys, f.data(), static_cast<std::size_t>(f.shape(0)), extrapolation == "LINEAR"));
}

py::array_t<double> rotation_angles(const py::handle& a, const py::handle& b) {
    const Array x = unit_quats(a, "a", -1), y = unit_quats(b, "b", x.shape(0));
    py::array_t<double> out(x.shape(0));
    rotblend::metrics::rotation_angles(x.data(), y.data(), static_cast<std::size_t>(x.shape(0)), out.mutable_data());
    return out;
}

}  // namespace

PYBIND11_MODULE(rotblend, m) {
    m.doc() = "Rotation blending for animation: quaternions, SO(3) exp/log, Euler angles, and resampling of key "
              "rotations by quaternion, expmap, euler, matrix or geodesic blends.";
    py::register_exception<InputError>(m, "InputError", PyExc_ValueError);
    m.attr("__version__") = ROTBLEND_VERSION;
    m.attr("METHODS") = names_tuple(rotblend::method_names);
    m.attr("SCHEMES") = names_tuple(rotblend::scheme_names);
    m.attr("KNOTS") = names_tuple(rotblend::knots_names);
    m.attr("ORDERS") = names_tuple(rotblend::euler::order_names);

    namespace so3 = rotblend::so3;
    namespace q = rotblend::quat;
    namespace eu = rotblend::euler;

    m.def("cross", [](py::handle a, py::handle b) { return out_vec<3>(so3::cross(vec<3>(a, "a"), vec<3>(b, "b"))); },
          py::arg("a"), py::arg("b"), "a x b");
    m.def("hat", [](py::handle w) { return out_mat(so3::hat(vec<3>(w, "w"))); }, py::arg("w"),
          "The skew-symmetric matrix of w: hat(w) @ v == cross(w, v).");
    m.def("vee", [](py::handle mat) { return out_vec<3>(so3::vee(rotation_or_matrix(mat, "m"))); }, py::arg("m"),
          "Inverse of hat (reads the skew-symmetric part of m).");
    m.def("is_symmetric", [](py::handle mat, double tol) { return so3::is_symmetric(square(mat, "m"), tol); },
          py::arg("m"), py::arg("tol") = 1e-12);
    m.def("is_skew_symmetric", [](py::handle mat, double tol) { return so3::is_skew_symmetric(square(mat, "m"), tol); },
          py::arg("m"), py::arg("tol") = 1e-12);

    m.def("quat_mul", [](py::handle a, py::handle b) { return out_vec<4>(q::mul(vec<4>(a, "p"), vec<4>(b, "q"))); },
          py::arg("p"), py::arg("q"), "Hamilton product p q of (w, x, y, z) quaternions, in components.");
    m.def("quat_mul_scalar_vector",
          [](py::handle a, py::handle b) { return out_vec<4>(q::mul_scalar_vector(vec<4>(a, "p"), vec<4>(b, "q"))); },
          py::arg("p"), py::arg("q"), "The same product in scalar/vector form: (a1 a2 - v1.v2, a1 v2 + a2 v1 + v1 x v2).");
    m.def("quat_conjugate", [](py::handle a) { return out_vec<4>(q::conjugate(vec<4>(a, "q"))); }, py::arg("q"));
    m.def("quat_norm", [](py::handle a) { return q::norm(vec<4>(a, "q")); }, py::arg("q"));
    m.def("quat_reciprocal", [](py::handle a) { return out_vec<4>(q::reciprocal(nonzero_quat(a, "q"))); }, py::arg("q"),
          "q^-1 = conj(q) / |q|^2.");
    m.def("quat_to_matrix", [](py::handle a) { return out_mat(q::to_matrix(nonzero_quat(a, "q"))); }, py::arg("q"),
          "R(q / |q|).");
    m.def("matrix_to_quat", [](py::handle r) { return out_vec<4>(q::from_matrix(rotation_or_matrix(r, "r"))); },
          py::arg("r"), "Unit quaternion (w >= 0) of a rotation matrix, by the largest-pivot method.");
    m.def("quat_exp", [](py::handle v) { return out_vec<4>(q::exp(vec<3>(v, "v"))); }, py::arg("v"),
          "exp of the pure quaternion (0, v).");
    m.def("quat_log", [](py::handle a) { return out_vec<3>(q::log(nonzero_quat(a, "q").normalized())); }, py::arg("q"),
          "log of q / |q|: v with exp(v) = q / |q|, |v| in [0, pi].");
    m.def("axis_angle_to_quat",
          [](py::handle axis, double angle) { return out_vec<4>(q::from_axis_angle(vec<3>(axis, "axis"), angle)); },
          py::arg("axis"), py::arg("angle"), "A zero axis gives the identity, as in Blender.");
    m.def("quat_to_axis_angle",
          [](py::handle a) {
              const q::AxisAngle aa = q::to_axis_angle(nonzero_quat(a, "q").normalized());
              return py::make_tuple(out_vec<3>(aa.axis), aa.angle);
          },
          py::arg("q"), "(axis, angle) with angle in [0, 2 pi] by q's sign; identity gives axis +Y.");
    m.def("slerp",
          [](py::handle a, py::handle b, double u) {
              return out_vec<4>(q::slerp(nonzero_quat(a, "a").normalized(), nonzero_quat(b, "b").normalized(), u));
          },
          py::arg("a"), py::arg("b"), py::arg("u"), "Great-arc interpolation, the short way.");

    m.def("so3_exp", [](py::handle w) { return out_mat(so3::exp(vec<3>(w, "omega"))); }, py::arg("omega"),
          "Rotation matrix exp(hat(omega)) (Rodrigues).");
    m.def("so3_log", [](py::handle r) { return out_vec<3>(so3::log(rotation_or_matrix(r, "r"))); }, py::arg("r"),
          "Rotation vector of a rotation matrix, angle in [0, pi].");
    m.def("expm", [](py::handle a) { return out_mat(rotblend::matrix::expm(square(a, "a"))); }, py::arg("a"),
          "Matrix exponential of any square matrix (Taylor series, scaling and squaring).");
    m.def("logm", [](py::handle a) { return out_mat(rotblend::matrix::logm(square(a, "a"))); }, py::arg("a"),
          "Principal matrix logarithm (inverse scaling and squaring, Taylor series).");
    m.def("nearest_rotation", [](py::handle a) { return out_mat(rotblend::matrix::nearest_rotation(rotation_or_matrix(a, "m"))); },
          py::arg("m"), "The rotation closest to m (SVD, determinant +1).");

    m.def("euler_to_matrix",
          [](py::handle e, const std::string& order) { return out_mat(eu::to_matrix(vec<3>(e, "euler"), eu::parse_order(order))); },
          py::arg("euler"), py::arg("order") = "XYZ", "Blender's meaning: 'XYZ' applies X first.");
    m.def("euler_to_quat",
          [](py::handle e, const std::string& order) { return out_vec<4>(eu::to_quat(vec<3>(e, "euler"), eu::parse_order(order))); },
          py::arg("euler"), py::arg("order") = "XYZ");
    m.def("matrix_to_euler",
          [](py::handle r, const std::string& order, const py::object& compatible) {
              const Mat3 mat = rotation_or_matrix(r, "r");
              const eu::Order o = eu::parse_order(order);
              if (compatible.is_none()) return out_vec<3>(eu::from_matrix(mat, o));
              return out_vec<3>(eu::from_matrix(mat, o, vec<3>(compatible, "compatible")));
          },
          py::arg("r"), py::arg("order") = "XYZ", py::arg("compatible") = py::none(),
          "Euler angles of a rotation matrix; with `compatible`, the equivalent angles closest to it.");
    m.def("quat_to_euler",
          [](py::handle a, const std::string& order, const py::object& compatible) {
              const Quat x = nonzero_quat(a, "q");
              const eu::Order o = eu::parse_order(order);
              if (compatible.is_none()) return out_vec<3>(eu::from_quat(x, o));
              return out_vec<3>(eu::from_quat(x, o, vec<3>(compatible, "compatible")));
          },
          py::arg("q"), py::arg("order") = "XYZ", py::arg("compatible") = py::none());

    m.def("quats_to_eulers",
          [](py::handle qs, const std::string& order, const py::object& compatible) {
              const eu::Order o = eu::parse_order(order);
              const Array a = as_array(qs, "quats", {-1, 4});
              check_finite(a, "quats");
              Array keep;
              const double* c = optional_row(compatible, "compatible", 3, keep);
              py::array_t<double> out = rows_array(a.shape(0), 3);
              rotblend::tracks::quats_to_eulers(a.data(), static_cast<std::size_t>(a.shape(0)), o, c, out.mutable_data());
              return out;
          },
          py::arg("quats"), py::arg("order") = "XYZ", py::arg("compatible") = py::none(),
          "(N, 4) quaternions to (N, 3) continuous Euler angles: each closest to the previous, the first to "
          "`compatible` where given.");
    m.def("eulers_to_quats",
          [](py::handle es, const std::string& order) {
              const eu::Order o = eu::parse_order(order);
              const Array a = as_array(es, "eulers", {-1, 3});
              check_finite(a, "eulers");
              py::array_t<double> out = rows_array(a.shape(0), 4);
              rotblend::tracks::eulers_to_quats(a.data(), static_cast<std::size_t>(a.shape(0)), o, out.mutable_data());
              return out;
          },
          py::arg("eulers"), py::arg("order") = "XYZ", "(N, 3) Euler angles to (N, 4) sign-continuous unit quaternions.");
    m.def("axis_angles_to_quats",
          [](py::handle aa) {
              const Array a = as_array(aa, "axis_angles", {-1, 4});
              check_finite(a, "axis_angles");
              py::array_t<double> out = rows_array(a.shape(0), 4);
              rotblend::tracks::axis_angles_to_quats(a.data(), static_cast<std::size_t>(a.shape(0)), out.mutable_data());
              return out;
          },
          py::arg("axis_angles"), "(N, 4) (angle, x, y, z) to (N, 4) sign-continuous unit quaternions.");
    m.def("played_quats",
          [](py::handle qs) {
              const Array a = as_array(qs, "values", {-1, 4});
              rotblend::tracks::check_channel_values(a.data(), static_cast<std::size_t>(a.shape(0)), 4, "values");
              py::array_t<double> out = rows_array(a.shape(0), 4);
              rotblend::tracks::played_quats(a.data(), static_cast<std::size_t>(a.shape(0)), out.mutable_data());
              return out;
          },
          py::arg("values"),
          "(N, 4) quaternion channel values as the rotations Blender plays: each row as it is, except where "
          "Blender finds no length in single precision and plays 180 degrees about X, (0, 1, 0, 0).");
    m.def("quats_to_axis_angles",
          [](py::handle qs, const py::object& compatible) {
              const Array a = unit_quats(qs, "quats", -1);
              Array keep;
              const double* c = optional_row(compatible, "compatible", 4, keep);
              py::array_t<double> out = rows_array(a.shape(0), 4);
              rotblend::tracks::quats_to_axis_angles(a.data(), static_cast<std::size_t>(a.shape(0)), c, out.mutable_data());
              return out;
          },
          py::arg("quats"), py::arg("compatible") = py::none(),
          "(N, 4) quaternions to (N, 4) continuous (angle, x, y, z).");

    m.def("to_channels",
          [](py::handle qs, const std::string& mode, const py::object& compatible, const py::object& key_at,
             const py::object& key_values, const py::object& reference) {
              const rotblend::tracks::Channels ch = channels_of(mode);
              const py::ssize_t C = ch.count();
              const Array a = unit_quats(qs, "quats", -1);
              const auto S = static_cast<std::size_t>(a.shape(0));
              // shapes here; values in the core (check_to_channels)
              const Array c = compatible.is_none() ? Array() : as_array(compatible, "compatible", {C});
              py::array_t<long long, py::array::c_style | py::array::forcecast> idx;
              if (!key_at.is_none()) {
                  idx = py::array_t<long long, py::array::c_style | py::array::forcecast>::ensure(key_at);
                  if (!idx || idx.ndim() != 1) throw InputError("key_at: expected a (J,) array of sample indices");
              }
              const auto J = key_at.is_none() ? py::ssize_t{0} : idx.shape(0);
              const Array kv = key_at.is_none() ? Array() : as_array(key_values, "key_values", {J, C});
              const Array ref = reference.is_none() ? Array() : as_array(reference, "reference", {static_cast<py::ssize_t>(S), C});
              const std::vector<std::size_t> at = rotblend::tracks::check_to_channels(
                  S, ch, compatible.is_none() ? nullptr : c.data(), J ? idx.data() : nullptr, J ? kv.data() : nullptr,
                  static_cast<std::size_t>(J), reference.is_none() ? nullptr : ref.data());
              py::array_t<double> out = rows_array(static_cast<py::ssize_t>(S), C);
              py::array_t<double> signs(static_cast<py::ssize_t>(at.size()));
              py::array_t<double> continued = rows_array(static_cast<py::ssize_t>(S), C);
              rotblend::tracks::to_channels(a.data(), S, ch, compatible.is_none() ? nullptr : c.data(), at.data(),
                                            at.empty() ? nullptr : kv.data(), at.size(),
                                            out.mutable_data(), signs.mutable_data(),
                                            reference.is_none() ? nullptr : ref.data(), continued.mutable_data());
              return py::make_tuple(out, signs, continued);
          },
          py::arg("quats"), py::arg("mode"), py::arg("compatible") = py::none(), py::arg("key_at") = py::none(),
          py::arg("key_values") = py::none(), py::arg("reference") = py::none(),
          R"((S, 4) quaternions as the values of a rotation mode's channels ('QUATERNION', 'AXIS_ANGLE' or an
Euler order), each sample continuous with the one before, the first with `compatible`. At the sample
indices key_at (J,) the values are instead the equivalent closest to key_values (J, channels): the
branch each key was keyed on (720 degrees stays 720), and what follows continues from there. Returns
(values (S, channels), key_signs (J,): -1 where a quaternion key's sign is flipped to continue the
samples before it, else +1, continued (S, channels): where the values jump between two samples of the
path (to a key's branch or the reference's solution), the sample's rotation continued from the sample
before it; elsewhere the sample's value, bit for bit). reference (S, 3), Euler modes only: each sample
is instead the equivalent closest to its row (the curves being replaced), so that the bake stays on
their Euler solution.)");
    static_assert(std::size(compare_args) == 10 && compare_required == 4, "compare's binding below lists them all");
    m.def("compare", &compare, py::arg(compare_args[0]), py::arg(compare_args[1]), py::arg(compare_args[2]),
          py::arg(compare_args[3]), py::arg(compare_args[4]) = py::none(), py::arg(compare_args[5]) = py::none(),
          py::arg(compare_args[6]) = py::none(), py::arg(compare_args[7]) = py::none(),
          py::arg(compare_args[8]) = py::none(), py::arg(compare_args[9]) = py::none(),
          R"(How two rotation curves sampled at the same frames differ, in degrees.

frames (S,) increasing; blender_quats, rebaked_quats (S, 4), any non-zero norm (normalized here, as
Blender normalizes when it builds the matrix); key_frames (K,) increasing. Returns a dict:
deviation {per_frame, max, mean, frame_of_max}; speed_blender and speed_rebaked {per_interval (degrees
per frame), max_acceleration, segment_ratio (max/min speed per key segment, 1 = constant),
segment_acceleration (the largest acceleration inside each key segment, its keys' corners apart),
worst_segment_ratio, worst_segment_frame}; and where given: key_fidelity_blender / _rebaked (angle at
each key to key_quats), min_norm of raw_quats (S, 4), long_way_segments (key frames k whose raw keys
k, k+1 have a negative dot product), euler_jumps (frames where raw_eulers (S, 3) move > 180 degrees);
corners_blender / _rebaked (K,) the change of angular velocity at each key (degrees per frame, as
vectors: 0 at the end keys, NaN where a key is not one of the frames); turns_blender / _rebaked
(K-1,) each segment's turn along the curve in degrees (where every key is one of the frames);
hold_drift_blender / _rebaked (K-1,) with key_quats: the largest angle from the held key inside each
segment between two equal keys, NaN elsewhere.)");
    py::class_<PendingComparisons>(m, "PendingComparisons",
                                   "compare_many's comparisons, running on a thread of their own.")
        .def("result", &PendingComparisons::result,
             "Waits for them (letting other Python threads run) and returns a list of compare's dicts, one per case.");
    m.def("compare_many", &compare_many, py::arg("cases"), py::arg("all_cores") = false,
          R"(Many comparisons at once, on a thread of their own: the caller goes on meanwhile.

cases: a list of dicts, each of compare's arguments by name (frames, blender_quats, rebaked_quats,
key_frames required). all_cores: each comparison measures its two curves side by side on two cores
(for a caller that waits at once); by default one core's worth, leaving the others to the caller.
Every case is checked now, as compare checks it (ValueError naming the case and the argument). Its
arrays are read, not copied (float64, C order), until result() returns: do not change them before.
Returns a PendingComparisons: its result() is the list of compare's dicts.)");
    m.def("resample", &resample, py::arg("key_times"), py::arg("key_quats"), py::arg("sample_times"),
          py::arg("method") = "geodesic", py::arg("scheme") = "catmull_rom", py::arg("knots") = "time",
          py::arg("order") = "XYZ", py::arg("turns") = py::none(), py::arg("kinds") = py::none(),
          py::arg("progress") = py::none(), py::arg("cyclic") = py::none(), py::arg("velocities") = py::none(),
          R"(Rotations between keys, blended properly.

key_times (K,) strictly increasing frames; key_quats (K, 4) (w, x, y, z), any non-zero norm and sign;
sample_times (S,) any frames (outside the keys the end rotation is held).
method: what is blended (quaternion, expmap, euler, matrix, geodesic); scheme: how (linear,
catmull_rom, bspline, squad - geodesic only); knots: uniform (each segment on [0, 1]) or time (the key
times); order: the Euler order for method euler.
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
    m.def("rotation_angles", &rotation_angles, py::arg("a"), py::arg("b"),
          "(N,) angles in radians between the rotations of (N, 4) quaternions a and b (any non-zero norm; q ~ -q).");
    m.def("coarse_segments", &coarse_segments, py::arg("key_times"), py::arg("path_times"), py::arg("path_quats"),
          "read_playback's coarse alone, for the same inputs: (K-1,) the path moves more than 45 degrees between two of "
          "its frames in the segment (read it more finely before reading it).");
    m.def("read_playback", &read_playback, py::arg("key_times"), py::arg("path_times"), py::arg("path_quats"),
          py::arg("path_channels"), py::arg("short_turns") = false,
          R"(Blender's own playback of a rotation track, read along a path of frames.

key_times (K,) strictly increasing, each also in path_times (P,) strictly increasing; path_quats
(P, 4) Blender's rotation at the path frames; path_channels (P, C) its raw channel values there.
short_turns: each segment's turn is the short way (quaternion targets); otherwise the path's own,
however many times it goes round. Returns a dict: turns (K-1, 3) rotation vectors; on_arc (K-1,)
Blender plays the segment on the great arc of its turn (or holds still); coarse (K-1,) the path
moves more than 45 degrees between two of its frames there (sample it more finely: a turn may have
been missed); tracked (K-1,) the turn is a rotation vector that the path follows (not so where it
turns a full turn or more while its axis drifts); arc_progress (P,) the fraction of the turn done
along the arc; chord_progress (P,) the channels' motion projected on the segment's chord, the
fraction of it done; path_progress (P,) the angle the path has travelled, as a fraction of the
segment's, counted back where the channels move back along their chord beyond a key (an overshoot
returning): Blender's timing. All NaN
outside the keys, at the last key and where undefined; at a key a path frame starts the next segment (0);
key_speed (K,) Blender's angular speed at each key, radians per frame, from the path frames next to
it (add frames close to the keys for a close reading); velocity_into, velocity_out (K, 3) its angular
velocity at each key on each side (radians per frame, the key's own frame), from the two path frames
next to it there, NaN where there is none.)");
    m.def("scheme_speeds", &key_speeds<rotblend::scheme_speeds>, py::arg("key_times"), py::arg("key_quats"), py::arg("method") = "geodesic",
          py::arg("scheme") = "catmull_rom", py::arg("knots") = "time", py::arg("order") = "XYZ",
          py::arg("turns") = py::none(), py::arg("kinds") = py::none(), py::arg("cyclic") = py::none(),
          py::arg("velocities") = py::none(),
          R"(The angular speed of the scheme's curve through these keys (as resample, timed by the scheme), on
each side of each key: (K, 2) radians per frame into and out of key k, NaN where there is no curve
segment on that side.)");
    m.def("way_speeds", &key_speeds<rotblend::way_speeds>, py::arg("key_times"), py::arg("key_quats"), py::arg("method") = "geodesic",
          py::arg("scheme") = "catmull_rom", py::arg("knots") = "time", py::arg("order") = "XYZ",
          py::arg("turns") = py::none(), py::arg("kinds") = py::none(), py::arg("cyclic") = py::none(),
          py::arg("velocities") = py::none(),
          R"(The mean angular speed of the scheme's curve along each curve segment (the angle its way turns
through over the segment's time), on each side of each key as scheme_speeds: (K, 2) radians per frame,
NaN where there is no curve segment on that side. resample travels a curve segment timed by progress by
its way, at this speed times the progress's rate.)");
    m.def("resample_many", &resample_many, py::arg("key_offsets"), py::arg("key_times"), py::arg("key_quats"),
          py::arg("sample_offsets"), py::arg("sample_times"), py::arg("method") = "geodesic",
          py::arg("scheme") = "catmull_rom", py::arg("knots") = "time", py::arg("order") = "XYZ",
          py::arg("threads") = 0, py::arg("turns") = py::none(), py::arg("kinds") = py::none(),
          py::arg("progress") = py::none(), py::arg("cyclic") = py::none(), py::arg("velocities") = py::none(),
          R"(resample for many tracks in one call, the GIL released and the tracks spread over `threads`
threads (0: all cores). Track n has keys key_offsets[n]:key_offsets[n+1] and samples
sample_offsets[n]:sample_offsets[n+1]; order is one Euler order or a list of one per track; turns
and kinds have K_n - 1 rows per track, velocities K_n, progress one per sample, end to end; cyclic
one flag for all or one per track.
Returns (len(sample_times), 4).)");
}
