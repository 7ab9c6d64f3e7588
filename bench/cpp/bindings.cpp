// Timing kernels for bench/ (leading underscore: not public API). Thin: the loops live in
// cpp/src/core_timing.cpp.
#include <pybind11/eigen.h>

#include "arrays.hpp"
#include "bindings.hpp"
#include "rapidadapt/core_timing.hpp"

namespace py = pybind11;

namespace rapidadapt::bindings {
void bind_bench(py::module_& m) {
  m.def("_time_confidence_change_ns",
        [](const py::handle& alpha, const py::handle& j, double u, int repeats) {
          const RowMatrixXd a = float_matrix(alpha, "alpha");
          const Eigen::VectorXi js = int_vector(j, "j");
          py::gil_scoped_release release;
          return time_confidence_change_ns(a, js, u, repeats);
        },
        py::arg("alpha"), py::arg("j"), py::arg("u"), py::arg("repeats"),
        "ns per evaluation (one row of alpha (N, m) -> its full change vector), timed inside C++.");
  m.def("_timing_sink", &timing_sink, "Sum of every kernel's results (keeps the work observable).");
}
}  // namespace rapidadapt::bindings
