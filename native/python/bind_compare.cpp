// The binding of the comparison of two rotation curves: compare, and compare_many in the background.
#include "arrays.hpp"
#include "pending.hpp"

#include <exception>
#include <iterator>
#include <memory>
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
    d["segment_way"] = to_numpy(std::move(sp.segment_way));
    d["worst_segment_ratio"] = sp.worst_segment_ratio;
    d["worst_segment_frame"] = worst_frame;
    return d;
}

// compare's arguments in order, the first four required: its binding and compare_many's cases take
// their names from this one list.
constexpr const char* compare_args[] = {"frames",        "blender_quats",   "rebaked_quats",   "key_frames",
                                        "key_quats",     "blender_at_keys", "rebaked_at_keys", "raw_quats",
                                        "raw_key_quats", "raw_eulers"};
constexpr int compare_required = 4;

// One comparison's arguments, shape-checked (their values are checked by the core), and the arrays
// its input points into, held for as long as it runs.
struct CompareCase {
    std::vector<Array> held;
    rotblend::metrics::CompareInput in;
};

CompareCase compare_case(const py::handle& frames, const py::handle& blender_quats, const py::handle& rebaked_quats,
                         const py::handle& key_frames, const py::object& key_quats, const py::object& blender_at_keys,
                         const py::object& rebaked_at_keys, const py::object& raw_quats,
                         const py::object& raw_key_quats, const py::object& raw_eulers) {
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

// compare_many's comparisons, measured in the background while the caller goes on (a bake takes its
// outputs meanwhile); all_cores: each one's two curves on two cores where long enough.
using PendingComparisons = Pending<CompareCase, rotblend::metrics::Comparison>;

std::unique_ptr<PendingComparisons> compare_many(const py::handle& cases, bool all_cores) {
    std::vector<CompareCase> in;
    const std::vector<py::dict> dicts = case_dicts(cases, "compare", compare_args, compare_required);
    for (std::size_t n = 0; n < dicts.size(); ++n) {
        auto arg = [&](int i) { return argument(dicts[n], compare_args[i]); };
        try {
            in.push_back(compare_case(arg(0), arg(1), arg(2), arg(3), arg(4), arg(5), arg(6), arg(7), arg(8), arg(9)));
            rotblend::metrics::check(in.back().in);  // every error here, before the measuring starts
        } catch (const InputError& e) {
            throw InputError("cases[" + std::to_string(n) + "]: " + e.what());
        }
    }
    return std::make_unique<PendingComparisons>(
        std::move(in), [all_cores](const CompareCase& c) { return rotblend::metrics::compare(c.in, all_cores); },
        [](rotblend::metrics::Comparison&& r, const CompareCase& c) -> py::object {
            return comparison_dict(std::move(r), c.in);
        });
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
segment_way (the angle in degrees each key segment turns through),
worst_segment_ratio, worst_segment_frame}; and where given: key_fidelity_blender / _rebaked (angle at
each key to key_quats), min_norm of raw_quats (S, 4), long_way_segments (key frames k whose raw keys
k, k+1 have a negative dot product), euler_jumps (frames where raw_eulers (S, 3) move > 180 degrees);
corners_blender / _rebaked (K,) the change of angular velocity at each key (degrees per frame, as
vectors: 0 at the end keys, NaN where a key is not one of the frames); turns_blender / _rebaked
(K-1,) each segment's turn along the curve in degrees (where every key is one of the frames);
hold_drift_blender / _rebaked (K-1,) with key_quats: the largest angle from the held key inside each
segment between two equal keys, NaN elsewhere.)");
    PendingComparisons::bind(m, "PendingComparisons", "compare_many's comparisons, measured in the background.");
    m.def(
        "compare_many", &compare_many, py::arg("cases"), py::arg("all_cores") = false,
        R"(Many comparisons at once, in the background: the core's workers begin at once, the caller goes on meanwhile.

cases: a list of dicts, each of compare's arguments by name (frames, blender_quats, rebaked_quats,
key_frames required). The workers (one per core but the caller's) each take the next comparison;
all_cores: each comparison also measures its two curves side by side on two cores (for a caller
that waits at once).
Every case is checked now, as compare checks it (ValueError naming the case and the argument). Its
arrays are read, not copied (float64, C order), until result() returns: do not change them before.
Returns a PendingComparisons: wait(seconds) measures on the calling thread too, for up to that long;
done counts the comparisons made; result() waits for all and is the list of compare's dicts.)");
}

}  // namespace rotblend::python
