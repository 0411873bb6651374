// The Python module `rotblend`: numpy arrays in, numpy arrays out. Every argument is checked in the
// binding (shape, dtype: arrays.hpp) or in the core (values); bad input raises ValueError naming the
// argument. One file per area registers its functions (bind_*.cpp).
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

}  // namespace

PYBIND11_MODULE(rotblend, m) {
    m.doc() = "Rotation blending for animation: quaternions, SO(3) exp/log, Euler angles, and resampling of key "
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
}
