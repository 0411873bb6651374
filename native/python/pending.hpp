// The binding's calls over many cases at once (compare_many, fit_keys_many): each case a dict of the
// single call's arguments by name, and the results coming in the background (rotblend::BackgroundLoop,
// the core's workers) as a Pending object: wait(seconds), done, result().
#pragma once
#include "arrays.hpp"

#include <functional>
#include <iterator>
#include <limits>
#include <memory>

#include "rotblend/background_loop.hpp"

namespace rotblend::python {

// The cases' dicts, their names checked against the single call's arguments (`names`, the first
// `required` of them needed): "cases[n]: ..." where one is not.
template <std::size_t N>
std::vector<py::dict> case_dicts(const py::handle& cases, const char* call, const char* const (&names)[N],
                                 std::size_t required) {
    if (!py::isinstance<py::sequence>(cases) || py::isinstance<py::str>(cases))
        throw InputError(std::string("cases: expected a list of dicts of ") + call + "'s arguments");
    const py::sequence seq = py::reinterpret_borrow<py::sequence>(cases);
    std::vector<py::dict> out;
    for (std::size_t n = 0; n < seq.size(); ++n) {
        const std::string where = "cases[" + std::to_string(n) + "]";
        const py::object item = seq[n];
        if (!py::isinstance<py::dict>(item)) throw InputError(where + ": expected a dict of " + call + "'s arguments");
        const py::dict d = py::reinterpret_borrow<py::dict>(item);
        for (const auto& kv : d) {
            const std::string key = py::str(kv.first);
            if (std::find_if(std::begin(names), std::end(names), [&](const char* m) { return key == m; }) ==
                std::end(names))
                throw InputError(where + ": " + call + " has no argument '" + key + "'");
        }
        for (std::size_t i = 0; i < required; ++i)
            if (!d.contains(names[i])) throw InputError(where + ": needs '" + names[i] + "'");
        out.push_back(d);
    }
    return out;
}

// d[name], or None where the dict has no such key.
inline py::object argument(const py::dict& d, const char* name) {
    return d.contains(name) ? py::object(d[name]) : py::object(py::none());
}

// Cases run in the background, item by item (run(case)), their results made into Python objects by
// to_python(result, case) once all have run. Its arrays are the caller's, read until then.
template <class Case, class Result>
class Pending {
public:
    using Run = std::function<Result(const Case&)>;
    using ToPython = std::function<py::object(Result&&, const Case&)>;
    Pending(std::vector<Case> cases, Run run, ToPython to_python)
        : cases_(std::move(cases)),
          results_(cases_.size()),
          run_(std::move(run)),
          to_python_(std::move(to_python)),
          loop_(std::make_unique<rotblend::BackgroundLoop>(cases_.size(),
                                                           [this](std::size_t n) { results_[n] = run_(cases_[n]); })) {}
    ~Pending() {  // dropped unread (a bake that failed meanwhile): other Python threads run while it stops
        if (PyGILState_Check()) {
            py::gil_scoped_release unlocked;
            loop_.reset();
        } else {
            loop_.reset();
        }
    }

    // Takes cases on this thread too (other Python threads run meanwhile) until all have run (True)
    // or `seconds` have passed (False).
    bool wait(double seconds) {
        py::gil_scoped_release unlocked;
        return loop_->wait(seconds);
    }
    std::size_t done() const { return loop_->done(); }
    py::array_t<bool> ended() const {
        const std::vector<char> e = loop_->ended();
        py::array_t<bool> out(static_cast<py::ssize_t>(e.size()));
        std::copy(e.begin(), e.end(), out.mutable_data());
        return out;
    }

    // Waits for all; the list of their results (the first call makes it, any other returns it).
    py::list result() {
        if (!collected_) {
            wait(std::numeric_limits<double>::infinity());  // a case's error, at every call
            py::list out;
            for (std::size_t n = 0; n < cases_.size(); ++n) out.append(to_python_(std::move(results_[n]), cases_[n]));
            collected_ = std::move(out);
        }
        return py::reinterpret_borrow<py::list>(collected_);
    }

    // The Python class, named `name`, described by `doc`.
    static void bind(py::module_& m, const char* name, const char* doc) {
        py::class_<Pending>(m, name, doc)
            .def("wait", &Pending::wait, py::arg("seconds"),
                 "Takes cases on this thread too until all have run (True) or `seconds` have passed (False).")
            .def_property_readonly("done", &Pending::done, "How many cases have run.")
            .def("ended", &Pending::ended, "(N,) booleans: which cases have run.")
            .def("__len__", [](const Pending& p) { return p.cases_.size(); })
            .def("result", &Pending::result,
                 "Waits for all (letting other Python threads run); the list of results, one per case.");
    }

private:
    std::vector<Case> cases_;
    std::vector<Result> results_;
    Run run_;
    ToPython to_python_;
    py::object collected_;
    std::unique_ptr<rotblend::BackgroundLoop> loop_;  // last: it starts once the members it uses are made
};

}  // namespace rotblend::python
