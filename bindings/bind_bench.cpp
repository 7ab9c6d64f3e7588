#include "bindings.hpp"

namespace rapidadapt::bindings {
void bind_bench(pybind11::module_& /*m*/) {}
}
