// The binding of the reading of Blender's own playback: read_playback, coarse_segments.
#include "arrays.hpp"

#include "rotblend/playback.hpp"

namespace rotblend::python {

namespace {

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

py::array_t<bool> coarse_segments(const py::handle& key_times, const py::handle& path_times,
                                  const py::handle& path_quats) {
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
        on_arc.mutable_data()[k] = r.on_arc[k], coarse.mutable_data()[k] = r.coarse[k],
        tracked.mutable_data()[k] = r.tracked[k];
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

}  // namespace

void bind_playback(py::module_& m) {
    m.def(
        "coarse_segments", &coarse_segments, py::arg("key_times"), py::arg("path_times"), py::arg("path_quats"),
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
}

}  // namespace rotblend::python
