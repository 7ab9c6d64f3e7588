// rapidadapt._bench: the timing kernels bench/ uses (not part of the library a user links, nor of
// rapidadapt._core). Thin: the timed loops live in C++ beside this file, so a figure holds no
// binding or interpreter overhead.
#include <cstdint>
#include <string>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "arrays.hpp"
#include "core_timing.hpp"
#include "network_timing.hpp"
#include "pacing_timing.hpp"
#include "world_timing.hpp"

namespace py = pybind11;
using namespace pybind11::literals;

PYBIND11_MODULE(_bench, m) {
  using namespace rapidadapt;
  m.doc() = "Timing kernels for bench/ (loops run inside C++; not public API).";
  // Importing _core registers World and BeliefNetwork, which these functions take.
  py::module_::import("rapidadapt._core");

  m.def("time_confidence_change_ns",
        [](const py::handle& alpha, const py::handle& j, double u, int repeats, const std::string& path) {
          const bindings::RowMatrixXd a = bindings::float_matrix(alpha, "alpha");
          const Eigen::VectorXi js = bindings::int_vector(j, "j");
          py::gil_scoped_release release;
          return time_confidence_change_ns(a, js, u, repeats, path);
        },
        "alpha"_a, "j"_a, "u"_a, "repeats"_a, "path"_a = "automatic",
        "ns per evaluation (one row of alpha (N, m) -> its full change vector), timed inside C++; "
        "path forces one evaluation path: automatic, log, baseline or avx2.");
  m.def("confidence_paths", &confidence_paths,
        "The evaluation paths time_confidence_change_ns accepts on this CPU and build.");
  m.def("timing_sink", &timing_sink, "Sum of every kernel's results (keeps the work observable).");
  m.def("time_idle_pacing",
        [](double rate_hz, double seconds, double spin_us, int priority) {
          IdlePacingLateness r;
          {
            py::gil_scoped_release release;
            r = time_idle_pacing(rate_hz, seconds, spin_us, priority);
          }
          return py::dict("p50"_a = r.p50_us, "p99"_a = r.p99_us, "max"_a = r.max_us, "ticks"_a = r.ticks,
                          "realtime"_a = r.realtime, "locked"_a = r.locked);
        },
        "rate_hz"_a, "seconds"_a, "spin_us"_a = 200.0, "priority"_a = 0,
        "Lateness (us: p50, p99, max) of a loop that paces as ControlLoop's realtime pacing and does "
        "nothing else; priority 1..99 runs it SCHED_FIFO with memory locked where permitted (realtime, "
        "locked say whether it was).");

  m.def("time_world_ticks", &time_world_ticks, "world"_a, "ticks"_a, "dt"_a = 0.05, "behavior"_a = -1,
        "Nanoseconds per world tick (apply + advance(dt)), timed in a C++ loop; behavior < 0: the "
        "40 forward / 20 left pattern, otherwise that behavior every tick.");

  m.def("time_single_queries",
        [](BeliefNetwork& net, const std::string& target, const std::vector<std::string>& observed,
           const py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>& states, int repeats) {
          const BeliefQuery q = net.make_query(target, observed);
          if (states.ndim() != 2 || states.shape(1) != static_cast<py::ssize_t>(q.observed.size())) {
            throw py::value_error("states must have shape (N, len(observed))");
          }
          return time_single_queries(net, q, states.data(), states.shape(0), repeats);
        },
        "net"_a, "target"_a, "observed"_a, "states"_a, "repeats"_a,
        "Mean ns per query of the C++ per-query API (no Python in the loop).");
  m.def("time_batch_rows",
        [](BeliefNetwork& net, const std::string& target, const std::vector<std::string>& observed,
           const py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>& states, int repeats) {
          const BeliefQuery q = net.make_query(target, observed);
          if (states.ndim() != 2 || states.shape(1) != static_cast<py::ssize_t>(q.observed.size())) {
            throw py::value_error("states must have shape (N, len(observed))");
          }
          return time_batch_rows(net, q, states.data(), states.shape(0), repeats);
        },
        "net"_a, "target"_a, "observed"_a, "states"_a, "repeats"_a,
        "Mean ns per row of belief_batch over all rows (no Python in the loop).");
  m.def("time_network_build",
        [](const std::vector<int>& cards, const std::vector<std::vector<int>>& parents,
           const std::vector<std::vector<double>>& cpts, int repeats) {
          py::gil_scoped_release release;
          return time_network_build(cards, parents, cpts, repeats);
        },
        "cards"_a, "parents"_a, "cpts"_a, "repeats"_a,
        "(build, compile): mean ns per variable of building the network from plain data (add_variable, "
        "add_edge, set_cpt with C-order values) and of compile(), timed inside C++.");
  m.def("time_full_passes",
        [](BeliefNetwork& net, const std::string& target, int repeats) {
          return time_full_passes(net, net.index(target), repeats);
        },
        "net"_a, "target"_a, "repeats"_a,
        "Mean ns per belief(target) after every variable's evidence changed (every message recomputed).");
}
