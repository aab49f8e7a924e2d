// One bind_x(m) per concept file; main.cpp only calls them.
#pragma once
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

namespace py = pybind11;

void bind_errors(py::module_& m);
void bind_control(py::module_& m);
void bind_safety(py::module_& m);
void bind_perception(py::module_& m);
void bind_simulation(py::module_& m);
