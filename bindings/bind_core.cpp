#include "bindings.hpp"

namespace rapidadapt::bindings {
void bind_core(pybind11::module_& /*m*/) {}
}
