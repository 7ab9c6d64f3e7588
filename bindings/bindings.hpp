#pragma once
// Each concept registers its own part of rapidadapt._core; the module file only calls them.
#include <pybind11/pybind11.h>

namespace rapidadapt::bindings {
void bind_core(pybind11::module_& m);      // confidence, keeping rules, evidence stores, learners, measures
void bind_network(pybind11::module_& m);   // BeliefNetwork
void bind_world(pybind11::module_& m);     // World, sensors, arenas, teachers, rendering
void bind_loop(pybind11::module_& m);      // ControlLoop, tick log
void bind_bench(pybind11::module_& m);     // timing kernels for bench/ (loops run inside C++)
}
