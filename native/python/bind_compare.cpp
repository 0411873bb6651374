// The binding of the comparison of two rotation curves: compare, and compare_many on a thread of its own.
#include "arrays.hpp"

#include <exception>
#include <iterator>
#include <memory>
#include <thread>
#include "rotblend/metrics.hpp"

namespace rotblend::python {

namespace {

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

}  // namespace

void bind_compare(py::module_& m) {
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
}

}  // namespace rotblend::python
