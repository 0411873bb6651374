// rotblend::tracks::to_channels (quaternions as a rotation mode's channel values, continuous, keys on
// their branch): an InputError, or finite channels that are the same rotations (to 1e-8 radians).
#include "input.hpp"
#include "rotblend/errors.hpp"
#include "rotblend/tracks.hpp"

using namespace rotblend;

namespace {
quat::Quat rotation_of(const double* v, const tracks::Channels& ch) {
    if (ch.kind == tracks::Channels::quaternion) return Eigen::Map<const quat::Quat>(v).normalized();
    if (ch.kind == tracks::Channels::axis_angle) return quat::from_axis_angle(so3::Vec3(v[1], v[2], v[3]), v[0]);
    return euler::to_quat(so3::Vec3(v[0], v[1], v[2]), ch.order);
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    fuzz::Input in(data, size);
    tracks::Channels ch;
    const std::uint8_t mode = in.byte() % 8, parts = in.byte();
    ch.kind = mode == 0   ? tracks::Channels::quaternion
              : mode == 1 ? tracks::Channels::axis_angle
                          : tracks::Channels::euler;
    if (mode > 1) ch.order = static_cast<euler::Order>(mode - 2);
    const auto C = static_cast<std::size_t>(ch.count());
    const std::size_t S = in.count(24), J = parts & 1 ? in.count(6) : 0;
    const std::vector<double> q = in.numbers(4 * S), compatible = in.numbers(C), key_values = in.numbers(C * J),
                              reference = in.numbers(C * S);
    std::vector<long long> key_at(J);
    for (std::size_t j = 0; j < J; ++j)
        key_at[j] = (j ? key_at[j - 1] : -1) + 1 + in.byte() % 4 - (in.byte() % 16 == 0);
    fuzz::show("quats", q), fuzz::show("compatible", compatible), fuzz::show("key_values", key_values);
    fuzz::show("key_at", std::vector<double>(key_at.begin(), key_at.end())),
        fuzz::show("mode parts", {double(mode), double(parts)});
    const double* c = parts & 2 ? compatible.data() : nullptr;
    const double* ref = parts & 4 ? reference.data() : nullptr;
    std::vector<double> unit, out(C * S), signs(J), continued(C * S);
    std::vector<std::size_t> at;
    try {
        unit = tracks::unit_quats(q.data(), S, "quats");
        at = tracks::check_to_channels(S, ch, c, key_at.data(), key_values.data(), J, ref);
    } catch (const InputError&) {
        return 0;
    }
    tracks::to_channels(unit.data(), S, ch, c, at.data(), key_values.data(), J, out.data(), signs.data(), ref,
                        continued.data());
    fuzz::expect_finite(out.data(), out.size(), "a channel value is not finite");
    fuzz::expect_finite(continued.data(), continued.size(), "a continued value is not finite");
    for (std::size_t s = 0; s < S; ++s) {
        const quat::Quat want = Eigen::Map<const quat::Quat>(unit.data() + 4 * s),
                         got = rotation_of(out.data() + C * s, ch);
        const double angle =
            2.0 * std::atan2((want - quat::aligned(got, want)).norm(), (want + quat::aligned(got, want)).norm());
        if (!(angle <= 1e-8)) fuzz::fail("the channels are not the sample's rotation", s, angle);
        const quat::Quat held = rotation_of(continued.data() + C * s, ch);
        const double off =
            2.0 * std::atan2((want - quat::aligned(held, want)).norm(), (want + quat::aligned(held, want)).norm());
        if (!(off <= 1e-8)) fuzz::fail("a continued value is not the sample's rotation", s, off);
    }
    for (std::size_t j = 0; j < J; ++j)
        if (signs[j] != 1.0 && signs[j] != -1.0) fuzz::fail("a key sign is not +-1", j, signs[j]);
    return 0;
}
