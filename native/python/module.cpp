// The compiled module `rotblend._core`, whose names the package rotblend (python/rotblend) gives:
// numpy arrays in, numpy arrays out. Every argument is checked in the binding (shape, dtype:
// arrays.hpp) or in the core (values); bad input raises ValueError naming the argument. One file per area registers its functions (bind_*.cpp).
#include "arrays.hpp"

#include "rotblend/resample.hpp"

namespace py = pybind11;
using rotblend::InputError;

namespace {

template <class Names>
py::tuple names_tuple(const Names& names) {
    py::list l;
    for (const auto& n : names) l.append(py::str(std::string(n)));
    return py::tuple(l);
}

// pybind11 before 2.12 knows NumPy 1's array layout only, and under NumPy 2 misreads arrays without
// an error (Debian 12's pybind11-dev is 2.10): such a build refuses to load there, saying so.
void refuse_a_numpy_it_cannot_read() {
#if PYBIND11_VERSION_MAJOR == 2 && PYBIND11_VERSION_MINOR < 12
    const auto version = py::module_::import("numpy").attr("__version__").cast<std::string>();
    if (std::stoi(version) >= 2)
        throw py::import_error("rotblend: this module was built with pybind11 " PYBIND11_TOSTRING(PYBIND11_VERSION_MAJOR)
                               "." PYBIND11_TOSTRING(PYBIND11_VERSION_MINOR) ", which cannot read NumPy 2 arrays, "
                               "and this Python has NumPy " + version +
                               ": build it with pybind11 2.12 or later (`pip install .` does)");
#endif
}

}  // namespace

PYBIND11_MODULE(_core, m) {
    refuse_a_numpy_it_cannot_read();
    m.doc() =
        "Rotation blending for animation: quaternions, SO(3) exp/log, Euler angles, and resampling of key "
        "rotations by quaternion, expmap, euler, matrix or geodesic blends.";
    py::register_exception<InputError>(m, "InputError", PyExc_ValueError);
    m.attr("__version__") = ROTBLEND_VERSION;
    m.attr("METHODS") = names_tuple(rotblend::method_names);
    m.attr("SCHEMES") = names_tuple(rotblend::scheme_names);
    m.attr("KNOTS") = names_tuple(rotblend::knots_names);
    m.attr("TANGENTS") = names_tuple(rotblend::tangents_names);
    m.attr("ORDERS") = names_tuple(rotblend::euler::order_names);

    namespace rp = rotblend::python;
    rp::bind_math(m);
    rp::bind_tracks(m);
    rp::bind_compare(m);
    rp::bind_resample(m);
    rp::bind_keys(m);
    rp::bind_playback(m);
    rp::bind_smooth(m);
}
