#include "bindings.hpp"

namespace rapidadapt::bindings {
void bind_world(pybind11::module_& /*m*/) {}
}
