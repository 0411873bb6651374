// The binding of whole tracks: rotations as channel values and back, angles between two tracks.
#include "arrays.hpp"

#include "rotblend/metrics.hpp"

namespace rotblend::python {

namespace {

py::array_t<double> rotation_angles(const py::handle& a, const py::handle& b) {
    const Array x = unit_quats(a, "a", -1), y = unit_quats(b, "b", x.shape(0));
    py::array_t<double> out(x.shape(0));
    rotblend::metrics::rotation_angles(x.data(), y.data(), static_cast<std::size_t>(x.shape(0)), out.mutable_data());
    return out;
}

}  // namespace

void bind_tracks(py::module_& m) {
    namespace eu = rotblend::euler;

    m.def(
        "quats_to_eulers",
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
    m.def(
        "eulers_to_quats",
        [](py::handle es, const std::string& order) {
            const eu::Order o = eu::parse_order(order);
            const Array a = as_array(es, "eulers", {-1, 3});
            check_finite(a, "eulers");
            py::array_t<double> out = rows_array(a.shape(0), 4);
            rotblend::tracks::eulers_to_quats(a.data(), static_cast<std::size_t>(a.shape(0)), o, out.mutable_data());
            return out;
        },
        py::arg("eulers"), py::arg("order") = "XYZ", "(N, 3) Euler angles to (N, 4) sign-continuous unit quaternions.");
    m.def(
        "axis_angles_to_quats",
        [](py::handle aa) {
            const Array a = as_array(aa, "axis_angles", {-1, 4});
            check_finite(a, "axis_angles");
            py::array_t<double> out = rows_array(a.shape(0), 4);
            rotblend::tracks::axis_angles_to_quats(a.data(), static_cast<std::size_t>(a.shape(0)), out.mutable_data());
            return out;
        },
        py::arg("axis_angles"), "(N, 4) (angle, x, y, z) to (N, 4) sign-continuous unit quaternions.");
    m.def(
        "played_quats",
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
    m.def(
        "quats_to_axis_angles",
        [](py::handle qs, const py::object& compatible) {
            const Array a = unit_quats(qs, "quats", -1);
            Array keep;
            const double* c = optional_row(compatible, "compatible", 4, keep);
            py::array_t<double> out = rows_array(a.shape(0), 4);
            rotblend::tracks::quats_to_axis_angles(a.data(), static_cast<std::size_t>(a.shape(0)), c,
                                                   out.mutable_data());
            return out;
        },
        py::arg("quats"), py::arg("compatible") = py::none(),
        "(N, 4) quaternions to (N, 4) continuous (angle, x, y, z).");

    m.def(
        "to_channels",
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
            const Array ref =
                reference.is_none() ? Array() : as_array(reference, "reference", {static_cast<py::ssize_t>(S), C});
            const std::vector<std::size_t> at = rotblend::tracks::check_to_channels(
                S, ch, compatible.is_none() ? nullptr : c.data(), J ? idx.data() : nullptr, J ? kv.data() : nullptr,
                static_cast<std::size_t>(J), reference.is_none() ? nullptr : ref.data());
            py::array_t<double> out = rows_array(static_cast<py::ssize_t>(S), C);
            py::array_t<double> signs(static_cast<py::ssize_t>(at.size()));
            py::array_t<double> continued = rows_array(static_cast<py::ssize_t>(S), C);
            rotblend::tracks::to_channels(a.data(), S, ch, compatible.is_none() ? nullptr : c.data(), at.data(),
                                          at.empty() ? nullptr : kv.data(), at.size(), out.mutable_data(),
                                          signs.mutable_data(), reference.is_none() ? nullptr : ref.data(),
                                          continued.mutable_data());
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
    m.def("rotation_angles", &rotation_angles, py::arg("a"), py::arg("b"),
          "(N,) angles in radians between the rotations of (N, 4) quaternions a and b (any non-zero norm; q ~ -q).");
}

}  // namespace rotblend::python
