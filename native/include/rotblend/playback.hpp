// Reading Blender's own playback of a rotation track, sampled along a path of frames: the turn of
// each key segment (however many times it goes round, in its direction), whether Blender already
// plays the segment on the great arc of that turn, and how far along its segment each path frame is.
// This is what lets a bake keep the animator's spins and timing: it reads them from Blender's path
// between the keys, not from the end rotations.
#pragma once

#include <cstddef>
#include <vector>

namespace rotblend::playback {

struct Reading {
    std::vector<double> turns;           // (K-1) x 3 rotation vectors: R(key k+1) = R(key k) exp(turn)
    std::vector<char> on_arc;            // K-1: Blender's path stays on the great arc of the turn (or holds)
    std::vector<char> coarse;            // K-1: the path moves more than 45 degrees between two frames
    std::vector<char> tracked;           // K-1: the turn is a rotation vector the path follows (see read)
    std::vector<double> arc_progress;    // P: the turned fraction along the arc, NaN outside the keys
    std::vector<double> chord_progress;  // P: channel values projected on their segment's chord
    std::vector<double> path_progress;   // P: the angle Blender's path has travelled, a fraction of its segment's
    std::vector<double> key_speed;       // K: Blender's angular speed at each key (radians per frame), from
                                         // the path frames next to it (the mean of the sides it has)
    std::vector<double> velocity_into, velocity_out;  // K x 3: Blender's angular velocity at each key
                                         // (radians per frame, the key's own frame) on each side, from the
                                         // two path frames next to it there (second order; one: the chord's);
                                         // NaN where there is none
};

// key_times (K) strictly increasing, each also one of path_times (P, strictly increasing);
// path_quats (P x 4) Blender's rotation at the path frames (any non-zero norm); path_channels
// (P x C) the raw channel values there. short_turns: each turn is the short way between its keys
// (quaternion targets, where Blender's long way is an artifact); otherwise the path's own. Where a
// segment is coarse, its turn may have been missed: sample it more finely. A turn is a rotation
// vector, followed continuously along the path; a path that turns a full turn or more while its axis
// drifts (720 degrees about Y while Z moves too) comes back near the identity off that axis, where no
// rotation vector near the last one exists: such a segment is not tracked (its turn is not one
// rotation vector), and a bake leaves it as Blender plays it.
//
// Blender's timing of a segment is path_progress: the angle its path has travelled since the key, as
// a fraction of the whole segment's, each step counted backwards where the channels move back along
// their chord beyond a key (so an overshoot, BACK or ELASTIC, comes back). Unlike the chord progress
// alone it does not stall where a large multi-axis segment's path bulges away from its chord.
Reading read(const double* key_times, std::size_t K, const double* path_times, const double* path_quats,
             const double* path_channels, std::size_t C, std::size_t P, bool short_turns);

// The coarse of read alone (K-1), for its inputs: the check that says whether a path must be read
// more finely before it is read.
std::vector<char> coarse_segments(const double* key_times, std::size_t K, const double* path_times,
                                  const double* path_quats, std::size_t P);

// The turns of read (short_turns false) alone: (K-1) x 3, each segment's path followed from its key.
std::vector<double> path_turns(const double* key_times, std::size_t K, const double* path_times,
                               const double* path_quats, std::size_t P);

}  // namespace rotblend::playback
