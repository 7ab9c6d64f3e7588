#include "bindings.hpp"

namespace rapidadapt::bindings {
void bind_network(pybind11::module_& /*m*/) {}
}
