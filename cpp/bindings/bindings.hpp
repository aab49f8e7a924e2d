// One bind_x(m) per concept file; main.cpp only calls them.
#pragma once
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <string>

#include "wheelchair_vs/error.hpp"

namespace py = pybind11;

// T(**fields): a default T with the given bound attributes set. An unknown or private field is a wvs::Error
// naming it, e.g. "unknown ControlParams field 'gain'".
template <class T>
std::unique_ptr<T> with_kwargs(const py::kwargs& kw, const char* type_name) {
    auto p = std::make_unique<T>();
    py::object self = py::cast(p.get(), py::return_value_policy::reference);
    for (auto item : kw) {
        const std::string key = py::str(item.first);
        if (!py::hasattr(self, key.c_str()) || key.rfind("_", 0) == 0)
            throw wvs::Error(std::string("unknown ") + type_name + " field '" + key + "'");
        py::setattr(self, key.c_str(), item.second);
    }
    return p;
}

// The same, then T::validate().
template <class T>
std::unique_ptr<T> from_kwargs(const py::kwargs& kw, const char* type_name) {
    auto p = with_kwargs<T>(kw, type_name);
    p->validate();
    return p;
}

void bind_errors(py::module_& m);
void bind_features(py::module_& m);
void bind_control(py::module_& m);
void bind_safety(py::module_& m);
void bind_perception(py::module_& m);
void bind_overlay(py::module_& m);  // after bind_perception: adds Pipeline.overlay
void bind_simulation(py::module_& m);
