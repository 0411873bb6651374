// The binding's conversions, shared by its areas (bind_*.cpp): numpy arrays in, checked (shape and
// dtype here; values in the core), and numpy arrays out. Bad input raises InputError (ValueError),
// naming the argument.
#pragma once
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include "rotblend/errors.hpp"
#include "rotblend/euler.hpp"
#include "rotblend/quaternion.hpp"
#include "rotblend/so3.hpp"
#include "rotblend/tracks.hpp"

namespace rotblend::python {

namespace py = pybind11;
using rotblend::InputError;
using rotblend::quat::Quat;
using rotblend::so3::Mat3;
using rotblend::so3::Vec3;

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

inline std::string shape_of(const py::array& a) {
    std::string s = "(";
    for (py::ssize_t d = 0; d < a.ndim(); ++d) s += (d ? ", " : "") + std::to_string(a.shape(d));
    return s + (a.ndim() == 1 ? ",)" : ")");
}

// obj as a numpy array, or a null one where numpy cannot make one of it.
inline py::array to_numpy_array(const py::handle& obj) {
    try {
        return py::array::ensure(obj);
    } catch (const py::error_already_set&) {
        return py::array();
    }
}

// obj as a C-contiguous float64 array of the given shape (-1: any length), or a ValueError that says
// what `name` should have been.
inline Array as_array(const py::handle& obj, const char* name, std::vector<py::ssize_t> shape) {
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

inline void check_finite(const Array& a, const char* name) {
    const double* p = a.data();
    for (py::ssize_t n = 0; n < a.size(); ++n)
        if (!std::isfinite(p[n]))
            throw InputError(std::string(name) + " has a non-finite value at flat index " + std::to_string(n));
}

template <int N>
Eigen::Matrix<double, N, 1> vec(const py::handle& obj, const char* name) {
    const Array a = as_array(obj, name, {N});
    check_finite(a, name);
    return Eigen::Map<const Eigen::Matrix<double, N, 1>>(a.data());
}

inline Quat nonzero_quat(const py::handle& obj, const char* name) {
    const Quat q = vec<4>(obj, name);
    if (!(q.squaredNorm() > 0.0)) throw InputError(std::string(name) + " is a zero quaternion");
    return q;
}

inline Mat3 rotation_or_matrix(const py::handle& obj, const char* name) {
    const Array a = as_array(obj, name, {3, 3});
    check_finite(a, name);
    return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(a.data());
}

inline Eigen::MatrixXd square(const py::handle& obj, const char* name) {
    const Array a = as_array(obj, name, {-1, -1});
    return Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
        a.data(), a.shape(0), a.shape(1));
}

template <int N>
py::array_t<double> out_vec(const Eigen::Matrix<double, N, 1>& v) {
    py::array_t<double> a(N);
    std::copy(v.data(), v.data() + N, a.mutable_data());
    return a;
}

inline py::array_t<double> out_mat(const Eigen::MatrixXd& m) {
    py::array_t<double> a({m.rows(), m.cols()});
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(a.mutable_data(), m.rows(),
                                                                                       m.cols()) = m;
    return a;
}

// A (rows, cols) array for a native result.
inline py::array_t<double> rows_array(py::ssize_t rows, py::ssize_t cols) { return py::array_t<double>({rows, cols}); }

inline const double* optional_row(const py::object& obj, const char* name, int n, Array& keep) {
    if (obj.is_none()) return nullptr;
    keep = as_array(obj, name, {n});
    check_finite(keep, name);
    return keep.data();
}

// a (N,) finite and strictly increasing, or a ValueError naming the first index that is not.
inline void check_increasing(const Array& a, const char* name) {
    check_finite(a, name);
    for (py::ssize_t n = 1; n < a.shape(0); ++n)
        if (!(a.data()[n] > a.data()[n - 1]))
            throw InputError(std::string(name) + "[" + std::to_string(n) + "] is not greater than " + name + "[" +
                             std::to_string(n - 1) + "]");
}

// (N,) booleans, or none (an empty vector) for None.
inline std::vector<unsigned char> optional_mask(const py::object& obj, const char* name, py::ssize_t n) {
    if (obj.is_none()) return {};
    const auto a = py::array_t<bool, py::array::c_style | py::array::forcecast>::ensure(obj);
    if (!a || a.ndim() != 1 || a.shape(0) != n)
        throw InputError(std::string(name) + ": expected (" + std::to_string(n) + ",) booleans");
    return std::vector<unsigned char>(a.data(), a.data() + n);
}

// (N, 4) rows as unit quaternions; a zero row is an error naming it.
inline Array unit_quats(const py::handle& obj, const char* name, py::ssize_t rows) {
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
// and fresh memory costs a page fault per 4 KB).
template <class T>
py::array_t<T> to_numpy(std::vector<T>&& v) {
    auto* held = new std::vector<T>(std::move(v));
    const py::capsule owner(held, [](void* p) { delete static_cast<std::vector<T>*>(p); });
    return py::array_t<T>(static_cast<py::ssize_t>(held->size()), held->data(), owner);
}

// A rotation mode's name ('QUATERNION', 'AXIS_ANGLE' or an Euler order) as its channels.
inline rotblend::tracks::Channels channels_of(const std::string& mode) {
    rotblend::tracks::Channels ch;
    if (mode == "QUATERNION")
        ch.kind = rotblend::tracks::Channels::quaternion;
    else if (mode == "AXIS_ANGLE")
        ch.kind = rotblend::tracks::Channels::axis_angle;
    else
        ch.kind = rotblend::tracks::Channels::euler, ch.order = rotblend::euler::parse_order(mode, "mode");
    return ch;
}

// Registers each area's functions on the module (bind_*.cpp).
void bind_math(py::module_& m);
void bind_tracks(py::module_& m);
void bind_compare(py::module_& m);
void bind_resample(py::module_& m);
void bind_playback(py::module_& m);
void bind_keys(py::module_& m);
void bind_smooth(py::module_& m);

}  // namespace rotblend::python
