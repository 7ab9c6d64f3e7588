#pragma once
// Each subsystem (learning, network, world, loop: the folders of cpp/) registers its part of
// rapidadapt._core in bindings/<subsystem>.cpp; the module file only calls them.
#include <pybind11/pybind11.h>

namespace rapidadapt::bindings {
void bind_learning(pybind11::module_& m);  // confidence, keeping rules, evidence stores, learners, measures
void bind_network(pybind11::module_& m);   // BeliefNetwork
void bind_world(pybind11::module_& m);     // World, sensors, arenas, rendering
void bind_loop(pybind11::module_& m);      // teachers, ControlLoop and its log, Scenario, Run
void bind_ask(pybind11::module_& m);       // AskConfig, AskRule, AskingTeacher (design.md §4.12)
}
