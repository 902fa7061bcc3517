// Declarations of the per-topic binding functions that make up rl2._core.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

namespace py = pybind11;

void bindMap(py::module_& m);
void bindRayCaster(py::module_& m);
void bindWorld(py::module_& m);
