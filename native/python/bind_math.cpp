// The binding of the lecture's primitives: cross, hat and vee, quaternions, SO(3) exp and log, matrix functions, Euler angles.
#include "arrays.hpp"

#include "rotblend/matrix_functions.hpp"

namespace rotblend::python {

void bind_math(py::module_& m) {
    namespace so3 = rotblend::so3;
    namespace q = rotblend::quat;
    namespace eu = rotblend::euler;

    m.def(
        "cross", [](py::handle a, py::handle b) { return out_vec<3>(so3::cross(vec<3>(a, "a"), vec<3>(b, "b"))); },
        py::arg("a"), py::arg("b"), "a x b");
    m.def(
        "hat", [](py::handle w) { return out_mat(so3::hat(vec<3>(w, "w"))); }, py::arg("w"),
        "The skew-symmetric matrix of w: hat(w) @ v == cross(w, v).");
    m.def(
        "vee", [](py::handle mat) { return out_vec<3>(so3::vee(rotation_or_matrix(mat, "m"))); }, py::arg("m"),
        "Inverse of hat (reads the skew-symmetric part of m).");
    m.def(
        "is_symmetric", [](py::handle mat, double tol) { return so3::is_symmetric(square(mat, "m"), tol); },
        py::arg("m"), py::arg("tol") = 1e-12);
    m.def(
        "is_skew_symmetric", [](py::handle mat, double tol) { return so3::is_skew_symmetric(square(mat, "m"), tol); },
        py::arg("m"), py::arg("tol") = 1e-12);

    m.def(
        "quat_mul", [](py::handle a, py::handle b) { return out_vec<4>(q::mul(vec<4>(a, "p"), vec<4>(b, "q"))); },
        py::arg("p"), py::arg("q"), "Hamilton product p q of (w, x, y, z) quaternions, in components.");
    m.def(
        "quat_mul_scalar_vector",
        [](py::handle a, py::handle b) { return out_vec<4>(q::mul_scalar_vector(vec<4>(a, "p"), vec<4>(b, "q"))); },
        py::arg("p"), py::arg("q"),
        "The same product in scalar/vector form: (a1 a2 - v1.v2, a1 v2 + a2 v1 + v1 x v2).");
    m.def("quat_conjugate", [](py::handle a) { return out_vec<4>(q::conjugate(vec<4>(a, "q"))); }, py::arg("q"));
    m.def("quat_norm", [](py::handle a) { return q::norm(vec<4>(a, "q")); }, py::arg("q"));
    m.def(
        "quat_reciprocal", [](py::handle a) { return out_vec<4>(q::reciprocal(nonzero_quat(a, "q"))); }, py::arg("q"),
        "q^-1 = conj(q) / |q|^2.");
    m.def(
        "quat_to_matrix", [](py::handle a) { return out_mat(q::to_matrix(nonzero_quat(a, "q"))); }, py::arg("q"),
        "R(q / |q|).");
    m.def(
        "matrix_to_quat", [](py::handle r) { return out_vec<4>(q::from_matrix(rotation_or_matrix(r, "r"))); },
        py::arg("r"), "Unit quaternion (w >= 0) of a rotation matrix, by the largest-pivot method.");
    m.def(
        "quat_exp", [](py::handle v) { return out_vec<4>(q::exp(vec<3>(v, "v"))); }, py::arg("v"),
        "exp of the pure quaternion (0, v).");
    m.def(
        "quat_log", [](py::handle a) { return out_vec<3>(q::log(nonzero_quat(a, "q").normalized())); }, py::arg("q"),
        "log of q / |q|: v with exp(v) = q / |q|, |v| in [0, pi].");
    m.def(
        "axis_angle_to_quat",
        [](py::handle axis, double angle) { return out_vec<4>(q::from_axis_angle(vec<3>(axis, "axis"), angle)); },
        py::arg("axis"), py::arg("angle"), "A zero axis gives the identity, as in Blender.");
    m.def(
        "quat_to_axis_angle",
        [](py::handle a) {
            const q::AxisAngle aa = q::to_axis_angle(nonzero_quat(a, "q").normalized());
            return py::make_tuple(out_vec<3>(aa.axis), aa.angle);
        },
        py::arg("q"), "(axis, angle) with angle in [0, 2 pi] by q's sign; identity gives axis +Y.");
    m.def(
        "slerp",
        [](py::handle a, py::handle b, double u) {
            return out_vec<4>(q::slerp(nonzero_quat(a, "a").normalized(), nonzero_quat(b, "b").normalized(), u));
        },
        py::arg("a"), py::arg("b"), py::arg("u"), "Great-arc interpolation, the short way.");

    m.def(
        "so3_exp", [](py::handle w) { return out_mat(so3::exp(vec<3>(w, "omega"))); }, py::arg("omega"),
        "Rotation matrix exp(hat(omega)) (Rodrigues).");
    m.def(
        "so3_log", [](py::handle r) { return out_vec<3>(so3::log(rotation_or_matrix(r, "r"))); }, py::arg("r"),
        "Rotation vector of a rotation matrix, angle in [0, pi].");
    m.def(
        "expm", [](py::handle a) { return out_mat(rotblend::matrix::expm(square(a, "a"))); }, py::arg("a"),
        "Matrix exponential of any square matrix (Taylor series, scaling and squaring).");
    m.def(
        "logm", [](py::handle a) { return out_mat(rotblend::matrix::logm(square(a, "a"))); }, py::arg("a"),
        "Principal matrix logarithm (inverse scaling and squaring, Taylor series).");
    m.def(
        "nearest_rotation",
        [](py::handle a) { return out_mat(rotblend::matrix::nearest_rotation(rotation_or_matrix(a, "m"))); },
        py::arg("m"), "The rotation closest to m (SVD, determinant +1).");

    m.def(
        "euler_to_matrix",
        [](py::handle e, const std::string& order) {
            return out_mat(eu::to_matrix(vec<3>(e, "euler"), eu::parse_order(order)));
        },
        py::arg("euler"), py::arg("order") = "XYZ", "Blender's meaning: 'XYZ' applies X first.");
    m.def(
        "euler_to_quat",
        [](py::handle e, const std::string& order) {
            return out_vec<4>(eu::to_quat(vec<3>(e, "euler"), eu::parse_order(order)));
        },
        py::arg("euler"), py::arg("order") = "XYZ");
    m.def(
        "matrix_to_euler",
        [](py::handle r, const std::string& order, const py::object& compatible) {
            const Mat3 mat = rotation_or_matrix(r, "r");
            const eu::Order o = eu::parse_order(order);
            if (compatible.is_none()) return out_vec<3>(eu::from_matrix(mat, o));
            return out_vec<3>(eu::from_matrix(mat, o, vec<3>(compatible, "compatible")));
        },
        py::arg("r"), py::arg("order") = "XYZ", py::arg("compatible") = py::none(),
        "Euler angles of a rotation matrix; with `compatible`, the equivalent angles closest to it.");
    m.def(
        "quat_to_euler",
        [](py::handle a, const std::string& order, const py::object& compatible) {
            const Quat x = nonzero_quat(a, "q");
            const eu::Order o = eu::parse_order(order);
            if (compatible.is_none()) return out_vec<3>(eu::from_quat(x, o));
            return out_vec<3>(eu::from_quat(x, o, vec<3>(compatible, "compatible")));
        },
        py::arg("q"), py::arg("order") = "XYZ", py::arg("compatible") = py::none());
}

}  // namespace rotblend::python
