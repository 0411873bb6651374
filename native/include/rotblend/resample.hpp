// Resampling key rotations: `method` is what gets blended, `scheme` how, `knots` on which scale.
//
// End keys: the cubic schemes need a key before the first and after the last. rotblend adds phantom
// keys that continue the first and last segment backwards and forwards (P[-1] = P[0] moved away from
// P[1] by lambda times the step P[0] -> P[1], on the sphere for geodesic), with knots one end
// interval further out. lambda is 1 (a reflection) except for bspline, where it is chosen so that
// the curve starts at P[0] and ends at P[K-1]. Outside [t_0, t_{K-1}] the end rotation is held.
//
// What the animator meant (Intent): each key segment has a kind, a turn and, optionally, Blender's
// timing. The cubic schemes run only over `curve` segments: the keys are split into runs at every
// other segment. A run next to a `constant` segment (a step, or a hold: two equal keys) starts or
// ends with zero angular velocity for catmull_rom and squad (its phantom mirrors the next key); next
// to a `linear` segment the key across it is the neighbour. bspline runs always start and end on their
// end keys (lambda as above). A segment's turn is its rotation vector (angle * axis, any angle: 720
// degrees is two turns); a turn beyond 180 degrees is split into equal sub-segments of at most 120
// degrees, so that every method and scheme follows it.
#pragma once

#include <array>
#include <cstddef>
#include <string_view>

#include "rotblend/euler.hpp"

namespace rotblend {

enum class Method { quaternion, expmap, euler, matrix, geodesic };
enum class Scheme { linear, catmull_rom, bspline, squad, c2 };
enum class Knots { uniform, time };
// A key's tangent in geodesic catmull_rom and squad: the scheme's own, or clamped (see Options).
enum class Tangents { scheme, clamped };

inline constexpr std::array<std::string_view, 5> method_names = {"quaternion", "expmap", "euler", "matrix", "geodesic"};
inline constexpr std::array<std::string_view, 5> scheme_names = {"linear", "catmull_rom", "bspline", "squad", "c2"};
inline constexpr std::array<std::string_view, 2> knots_names = {"uniform", "time"};
inline constexpr std::array<std::string_view, 2> tangents_names = {"scheme", "clamped"};

// How a key segment is travelled: by the scheme; at constant speed on the great arc of its turn; or
// not at all (the first key held until the next).
enum class Kind : int { curve = 0, linear = 1, constant = 2 };
inline constexpr std::array<std::string_view, 3> kind_names = {"curve", "linear", "constant"};

// Per track, each part optional (null: the default). turns: (K-1) x 3 rotation vectors with
// R(key k+1) = R(key k) exp(turns[k]) (default: the short way). kinds: (K-1) Kind codes (default:
// curve; a curve segment between equal keys with no turn is a hold, constant). progress: per sample,
// the fraction of its segment travelled (0 at its first key, 1 at the next, and beyond where the
// timing overshoots): where finite it replaces the fraction of the segment's time, which is how a
// path can be travelled with Blender's own timing. In a curve segment it is the fraction of the
// curve's way (the angle it turns through) done, not of its parameter (detail::ArcLength), but where
// the curve turns back on its way inside the segment (a cusp), which keeps its parameter; an
// overshoot goes on along the segment's own turn, past the key it leaves or arrives at, as fast as
// along the way (way_speeds).
// cyclic: the keys loop (a walk cycle; the last key is the first again): the runs' tangents wrap
// around the seam, so the loop is seamless. Where Intents run over many tracks end to end, cyclic has
// one flag per track.
// velocities: K x 3, per key the angular velocity (radians per frame, in the key's own frame: a
// rotation vector's rate) a run of curve segments starts or ends with there, where it meets a segment
// that is not a curve (a segment kept as Blender plays it, whose motion it continues: C1 across the
// key); NaN rows leave it to the scheme. catmull_rom and squad reach it through the phantom key past
// the run's end, c2 through its end rate; bspline, approximating, does not take it.
struct Intent {
    const double* turns = nullptr;
    const int* kinds = nullptr;
    const double* progress = nullptr;
    const unsigned char* cyclic = nullptr;
    const double* velocities = nullptr;
};

Method parse_method(std::string_view name);
Scheme parse_scheme(std::string_view name);
Knots parse_knots(std::string_view name);
Tangents parse_tangents(std::string_view name);

// A clamped tangent's Bezier handles (a third of the segment's knot interval along the tangent,
// forward for the next segment, back for the one before) lie in the balls whose diameters run from
// the key along each segment's chord, this share of the way to the neighbouring key: 1, so no handle
// reaches past its neighbour, nor far sideways. Blender's Auto Clamped handles keep a channel's handle
// within its neighbours' values the same way; along the chord it is Fritsch and Carlson's bound for a
// monotone cubic (a tangent at most 3 times the secant).
inline constexpr double clamped_handle = 1.0;

struct Options {
    Method method = Method::geodesic;
    Scheme scheme = Scheme::catmull_rom;
    Knots knots = Knots::time;
    euler::Order order = euler::Order::XYZ;  // for method euler
    // clamped: geodesic catmull_rom and squad take at each key the tangent nearest the scheme's own
    // whose handles lie in their balls (clamped_handle), so that a slow segment next to a fast one
    // does not loop out and back (at a reversal, the chords on both sides the same way, it vanishes);
    // the key keeps one tangent, so the curve stays C1, and a velocity a run is asked to start or end
    // with (Intent) is kept as asked. The other schemes and methods have no tangents to clamp.
    Tangents tangents = Tangents::scheme;
    bool simd = true;  // vector kernels where the processor has them (off: the scalar path, for tests)
};

// Whether this build and processor run the vector kernel (AVX2 and FMA; geodesic catmull_rom).
bool simd_available();

// Throws InputError where the pair cannot go together (squad is geodesic only).
void check_options(const Options& options);

// One track. key_times (K) strictly increasing, key_quats (K x 4, w x y z, any non-zero norm and
// sign), sample_times (S) finite; see validate_track. out: S x 4 unit quaternions, each sample's sign
// agreeing with the previous sample's.
void resample(const double* key_times, const double* key_quats, std::size_t K, const double* sample_times,
              std::size_t S, const Options& options, double* out, const Intent& intent = {});

// Throws InputError naming the argument and first offending index. `base` is added to the indexes
// reported (the track's offset in a batch), `where` prefixes the message ("track 3: ").
void validate_track(const double* key_times, const double* key_quats, std::size_t K, const double* sample_times,
                    std::size_t S, std::size_t key_base = 0, std::size_t sample_base = 0, std::string_view where = "");
// The same for an Intent: finite turns, known kinds, progress finite or NaN, velocities finite or NaN
// rows.
void validate_intent(const Intent& intent, const double* key_quats, std::size_t K, std::size_t S,
                     std::size_t key_base = 0, std::size_t sample_base = 0, std::string_view where = "");

// The angular speed of the scheme's curve, timed by the scheme (the intent's progress is not used),
// on each side of each key: out (K x 2) radians per frame into and out of key k, NaN where key k has
// no curve segment on that side. A timing scaled by Blender's speed over these travels the curve at
// Blender's own speed at the keys.
void scheme_speeds(const double* key_times, const double* key_quats, std::size_t K, const Options& options,
                   const Intent& intent, double* out);

// The scheme's curve's mean angular speed along each curve segment: the angle its way turns through
// over the segment's time, on each side of each key like scheme_speeds (K x 2, NaN where key k has no
// curve segment on that side). A timing by progress travels a curve segment by its way (Intent), at
// this speed times the progress's rate: scaled over these it meets a speed asked for at the keys.
void way_speeds(const double* key_times, const double* key_quats, std::size_t K, const Options& options,
                const Intent& intent, double* out);

// Many tracks in one call: track n has keys key_offsets[n] .. key_offsets[n+1] and samples
// sample_offsets[n] .. sample_offsets[n+1], and Euler order orders[n] (orders may be null: every
// track uses options.order). threads 1: on the caller's thread alone; any other count: spread over the
// shared workers, one per core (in_chunks.hpp), as every parallel loop of the core is. Validates
// every track before any work. intent: its arrays for all tracks end to end (turns and kinds: K_n - 1
// rows for track n, progress: one per sample, cyclic: one per track), each optional.
void resample_many(std::size_t tracks, const std::size_t* key_offsets, const double* key_times, const double* key_quats,
                   const std::size_t* sample_offsets, const double* sample_times, const Options& options,
                   const euler::Order* orders, double* out, unsigned threads = 0, const Intent& intent = {});

}  // namespace rotblend
