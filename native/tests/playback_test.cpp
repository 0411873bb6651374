// The animator's meaning read off Blender's playback (playback::read: turns, arcs, progress) and
// written back as channels (tracks::to_channels), and what they refuse.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "rotblend/errors.hpp"
#include "rotblend/euler.hpp"
#include "rotblend/playback.hpp"
#include "rotblend/tracks.hpp"
#include "test_util.hpp"

using namespace rotblend;
using quat::Quat;
using so3::Vec3;

namespace {

constexpr double pi = so3::pi;

}  // namespace

TEST(Playback, ReadsTurnsArcsAndProgressOffAPath) {
    // one axis (Euler Z alone, with X standing at 0.5) with smoothstep timing, 2.3 turns
    const double turn = 2.3 * 2.0 * pi;
    std::vector<double> pt, pq, pc;
    for (int p = 0; p <= 400; ++p) {
        const double t = p * 0.05, u = t / 20.0, e = u * u * (3.0 - 2.0 * u);
        pt.push_back(t);
        const Vec3 eul(0.5, 0.0, turn * e);
        const Quat q = euler::to_quat(eul, euler::Order::XYZ);
        pq.insert(pq.end(), q.data(), q.data() + 4);
        pc.insert(pc.end(), eul.data(), eul.data() + 3);
    }
    const double kt[] = {0.0, 20.0};
    const playback::Reading r = playback::read(kt, 2, pt.data(), pq.data(), pc.data(), 3, pt.size(), false);
    EXPECT_NEAR(Eigen::Map<const Vec3>(r.turns.data()).norm(), turn, 1e-9);
    EXPECT_TRUE(r.on_arc[0] && r.tracked[0] && !r.coarse[0]);
    for (std::size_t p = 0; p + 1 < pt.size(); ++p) {
        const double u = pt[p] / 20.0, e = u * u * (3.0 - 2.0 * u);
        EXPECT_NEAR(r.arc_progress[p], e, 1e-9);
        EXPECT_NEAR(r.chord_progress[p], e, 1e-12);
    }
    EXPECT_TRUE(std::isnan(r.arc_progress.back()));  // the last key starts no segment
    // the same path read as a quaternion target: the short way, 0.3 turns the other way round
    const playback::Reading s = playback::read(kt, 2, pt.data(), pq.data(), pc.data(), 3, pt.size(), true);
    EXPECT_NEAR(Eigen::Map<const Vec3>(s.turns.data()).norm(), 0.3 * 2.0 * pi, 1e-9);
    EXPECT_FALSE(s.on_arc[0]);  // Blender's path is not that short arc
    // read every 40th frame only: 83 degrees a step, more than 45: coarse
    std::vector<double> ct, cq, cc;
    for (std::size_t p = 0; p < pt.size(); p += 40) {
        ct.push_back(pt[p]);
        cq.insert(cq.end(), pq.begin() + 4 * p, pq.begin() + 4 * p + 4);
        cc.insert(cc.end(), pc.begin() + 3 * p, pc.begin() + 3 * p + 3);
    }
    EXPECT_TRUE(playback::read(kt, 2, ct.data(), cq.data(), cc.data(), 3, ct.size(), false).coarse[0]);
}

TEST(Playback, PathProgressIsTheAngleTravelledAndComesBackFromAnOvershoot) {
    // about one axis, out to 1.25 of the turn and back (BACK easing): path progress is the angle's
    // fraction, overshoot and all; with a bulge sideways (Z out and back while X turns) the chord
    // progress of the X channel stands still where only Z moves, the path progress does not
    std::vector<double> pt, pq, pc, bq, bc;
    for (int p = 0; p <= 200; ++p) {
        const double t = p * 0.05, u = t / 10.0, f = u < 0.8 ? 1.25 * u / 0.8 : 1.25 - 1.25 * (u - 0.8);
        pt.push_back(t);
        const Quat q = quat::from_axis_angle(Vec3(0, 0, 1), 1.2 * f);
        pq.insert(pq.end(), q.data(), q.data() + 4);
        pc.push_back(1.2 * f);
        // X turns in the first half; in the second Z bulges out and back: the chord (X alone) is done
        const Vec3 e(std::min(u, 0.5) * 2.0, 0.0, 0.4 * std::sin(2.0 * pi * std::max(0.0, u - 0.5)));
        const Quat b = euler::to_quat(e, euler::Order::XYZ);
        bq.insert(bq.end(), b.data(), b.data() + 4);
        bc.insert(bc.end(), e.data(), e.data() + 3);
    }
    const double kt[] = {0.0, 10.0};
    const playback::Reading r = playback::read(kt, 2, pt.data(), pq.data(), pc.data(), 1, pt.size(), false);
    for (std::size_t p = 0; p + 1 < pt.size(); ++p) EXPECT_NEAR(r.path_progress[p], r.arc_progress[p], 1e-9);
    EXPECT_NEAR(*std::max_element(r.path_progress.begin(), r.path_progress.end() - 1), 1.25, 1e-9);
    const playback::Reading b = playback::read(kt, 2, pt.data(), bq.data(), bc.data(), 3, pt.size(), false);
    for (std::size_t p = 101; p + 1 < pt.size(); ++p) {  // the second half
        EXPECT_NEAR(b.chord_progress[p], 1.0, 1e-12);  // the chord says done
        EXPECT_GT(b.path_progress[p], b.path_progress[p - 1]);  // Blender still moves
    }
    EXPECT_LT(b.path_progress[150], 0.95);
}

TEST(Playback, ALongPathReadsAsEachOfItsSegmentsAlone) {
    // long enough to be split over the cores: 60 segments of a wandering two-axis path, one with a hold
    std::vector<double> pt, pq, pc, kt;
    for (int p = 0; p <= 12000; ++p) {
        const double t = p * 0.01;
        if (p % 200 == 0) kt.push_back(t);
        const double hold = t >= 40.0 && t <= 42.0 ? 40.0 : t;
        const Vec3 e(0.9 * std::sin(hold / 3.0), 0.3 * hold, 0.7 * std::cos(hold / 5.0));
        const Quat q = euler::to_quat(e, euler::Order::XYZ);
        pt.push_back(t);
        pq.insert(pq.end(), q.data(), q.data() + 4);
        pc.insert(pc.end(), e.data(), e.data() + 3);
    }
    const std::size_t P = pt.size(), K = kt.size();
    for (bool short_turns : {false, true}) {
        const playback::Reading all = playback::read(kt.data(), K, pt.data(), pq.data(), pc.data(), 3, P, short_turns);
        for (std::size_t k = 0; k + 1 < K; ++k) {
            const std::size_t a = 200 * k, n = 201;
            const playback::Reading one = playback::read(kt.data() + k, 2, pt.data() + a, pq.data() + 4 * a,
                                                         pc.data() + 3 * a, 3, n, short_turns);
            EXPECT_EQ(all.on_arc[k], one.on_arc[0]) << k;
            EXPECT_EQ(all.coarse[k], one.coarse[0]) << k;
            EXPECT_EQ(all.tracked[k], one.tracked[0]) << k;
            for (int c = 0; c < 3; ++c) EXPECT_EQ(all.turns[3 * k + c], one.turns[c]) << k;
            for (std::size_t p = 0; p + 1 < n; ++p) {  // the step angles come in bulk: 1e-15 apart
                const auto near = [](double x, double y) {
                    return std::isnan(x) ? std::isnan(y) : std::abs(x - y) < 1e-12;
                };
                EXPECT_TRUE(near(all.arc_progress[a + p], one.arc_progress[p])) << k << " " << p;
                EXPECT_TRUE(near(all.chord_progress[a + p], one.chord_progress[p])) << k << " " << p;
                EXPECT_TRUE(near(all.path_progress[a + p], one.path_progress[p])) << k << " " << p;
            }
        }
        EXPECT_TRUE(std::isnan(all.path_progress[200 * 20 + 50]));  // the hold: no angle travelled
    }
}

TEST(Playback, ATwoAxisPathIsOffTheArcAndAFullTurnWithADriftingAxisIsNotTracked) {
    std::vector<double> pt, pq, pc;
    for (int p = 0; p <= 400; ++p) {
        const double t = p * 0.05;
        pt.push_back(t);
        const Vec3 eul(0.0, 4.0 * pi * t / 20.0, 0.2 * t / 20.0);  // 720 degrees about Y while Z moves
        const Quat q = euler::to_quat(eul, euler::Order::YXZ);
        pq.insert(pq.end(), q.data(), q.data() + 4);
        pc.insert(pc.end(), eul.data(), eul.data() + 3);
    }
    const double kt[] = {0.0, 20.0};
    const playback::Reading r = playback::read(kt, 2, pt.data(), pq.data(), pc.data(), 3, pt.size(), false);
    EXPECT_FALSE(r.on_arc[0]);
    EXPECT_FALSE(r.tracked[0]);
    const double missing[] = {0.0, 20.01};
    EXPECT_THROW(playback::read(missing, 2, pt.data(), pq.data(), pc.data(), 3, pt.size(), false), InputError);
}

TEST(Tracks, ToChannelsKeepsEachKeysBranchAndContinuesFromIt) {
    // a Z spin of 3 turns sampled every 30 degrees; the key at sample 12 is keyed at 360 + 720 degrees
    std::vector<double> q;
    for (int s = 0; s <= 36; ++s) {
        const Quat x = quat::from_axis_angle(Vec3(0, 0, 1), s * pi / 6.0);
        q.insert(q.end(), x.data(), x.data() + 4);
    }
    const std::size_t keys[] = {12};
    const double key_values[] = {0.0, 0.0, 6.0 * pi};
    std::vector<double> out(3 * 37);
    double signs[1];
    tracks::Channels ch;
    ch.kind = tracks::Channels::euler;
    tracks::to_channels(q.data(), 37, ch, nullptr, keys, key_values, 1, out.data(), signs);
    EXPECT_NEAR(out[3 * 11 + 2], 11 * pi / 6.0, 1e-12);  // continuous from 0
    EXPECT_NEAR(out[3 * 12 + 2], 6.0 * pi, 1e-12);  // the key's own branch
    EXPECT_NEAR(out[3 * 36 + 2], 6.0 * pi + 4.0 * pi, 1e-9);  // and on from there
    EXPECT_EQ(signs[0], 1.0);
    // the jump onto the key's branch is where the continued value differs, and only there
    std::vector<double> continued(3 * 37);
    tracks::to_channels(q.data(), 37, ch, nullptr, keys, key_values, 1, out.data(), signs, nullptr, continued.data());
    for (int s = 0; s <= 36; ++s) {
        if (s == 12) continue;
        for (int c = 0; c < 3; ++c) EXPECT_EQ(continued[3 * s + c], out[3 * s + c]) << s;
    }
    EXPECT_NEAR(continued[3 * 12 + 2], 2.0 * pi, 1e-12);  // 330 degrees continued by 30
    // quaternions: a key stored with the other sign takes the sign that continues the samples
    ch.kind = tracks::Channels::quaternion;
    const double qkey[] = {-q[48], -q[49], -q[50], -q[51]};
    std::vector<double> qo(4 * 37);
    tracks::to_channels(q.data(), 37, ch, nullptr, keys, qkey, 1, qo.data(), signs);
    EXPECT_EQ(signs[0], -1.0);
    for (int s = 1; s <= 36; ++s)
        EXPECT_GT(Eigen::Map<const Quat>(&qo[4 * s]).dot(Eigen::Map<const Quat>(&qo[4 * (s - 1)])), 0.9);
}

TEST(Tracks, ToChannelsContinuesAcrossAJumpBetweenAngleSets) {
    // a path through Y = 90 degrees (XYZ) whose reference passes onto the other solution (x + 180,
    // 180 - y, z + 180) there, as Blender's own curve may; the values follow the reference and jump
    const euler::Order xyz = euler::Order::XYZ;
    std::vector<double> q, ref;
    for (int s = 0; s <= 20; ++s) {
        const Vec3 e(0.3, (80.0 + s) * pi / 180.0, -0.2);
        const Quat x = euler::to_quat(e, xyz);
        q.insert(q.end(), x.data(), x.data() + 4);
        const Vec3 r = s <= 10 ? e : Vec3(e[0] + pi, pi - e[1], e[2] + pi);
        ref.insert(ref.end(), r.data(), r.data() + 3);
    }
    tracks::Channels ch;
    ch.kind = tracks::Channels::euler;
    std::vector<double> out(3 * 21), continued(3 * 21);
    tracks::to_channels(q.data(), 21, ch, nullptr, nullptr, nullptr, 0, out.data(), nullptr, ref.data(),
                        continued.data());
    EXPECT_NEAR(out[3 * 11], 0.3 + pi, 1e-9);  // on the reference's solution
    for (int s = 0; s <= 20; ++s) {
        const Eigen::Map<const Vec3> v(&out[3 * s]), c(&continued[3 * s]);
        if (s != 11) {
            EXPECT_EQ(c, v) << s;
            continue;
        }
        // the same rotation, a degree on from the sample before: what a bake holds up to the jump
        EXPECT_LT(test::rotation_angle(euler::to_quat(c, xyz), Eigen::Map<const Quat>(&q[4 * s])), 1e-12);
        EXPECT_LT((c - Eigen::Map<const Vec3>(&out[3 * (s - 1)])).cwiseAbs().maxCoeff(), pi / 180.0 + 1e-9);
    }
}

TEST(So3, UnwrapFollowsARotationVectorAcrossPi) {
    const Vec3 axis = Vec3(1, 2, 2) / 3.0;
    Vec3 prev = Vec3::Zero();
    for (int s = 1; s <= 100; ++s) {
        const double angle = s * 0.2;  // 20 rad: over three turns
        const Vec3 principal = quat::to_rotvec(quat::from_axis_angle(axis, angle));
        prev = so3::unwrap(principal, prev);
        EXPECT_LT((prev - angle * axis).norm(), 1e-9) << s;
    }
    EXPECT_LT((so3::unwrap(Vec3::Zero(), 6.2 * axis) - 2.0 * pi * axis).norm(), 1e-12);  // identity: a whole turn
}

TEST(Playback, PathsTooCloseOrChannelsTooLargeAreRefused) {
    const double kt[] = {0.0}, pq[8] = {1, 0, 0, 0, 1, 0, 0, 0}, pc[2] = {0.0, 0.0};
    const double close[] = {0.0, 5e-309};
    EXPECT_THROW(playback::read(kt, 1, close, pq, pc, 1, 2, false), InputError);
    const double pt[] = {0.0, 1.0}, big[2] = {0.0, 2e6};
    EXPECT_THROW(playback::read(kt, 1, pt, pq, big, 1, 2, false), InputError);
    EXPECT_NO_THROW(playback::read(kt, 1, pt, pq, pc, 1, 2, false));
}

TEST(Tracks, UnitQuatsNormalizeAnyFiniteNonZeroRow) {
    const std::vector<double> q = {4, -1e308, 3.25, -1.75e308, 1e-310, 0, 0, -1e-320, 0, 0, 0, 0};
    const std::vector<double> u = tracks::unit_quats(q.data(), 2, "quats");
    EXPECT_NEAR(u[1], -1.0 / std::hypot(1.0, 1.75), 1e-15);  // the other two are 1e-308 of these
    EXPECT_NEAR(u[3], -1.75 / std::hypot(1.0, 1.75), 1e-15);
    EXPECT_NEAR(Eigen::Map<const Quat>(u.data() + 4).norm(), 1.0, 1e-15);
    EXPECT_THROW(tracks::unit_quats(q.data(), 3, "quats"), InputError);
}
