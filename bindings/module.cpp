#include "bindings.hpp"
#include "rapidadapt/common/version.hpp"

PYBIND11_MODULE(_core, m) {
  m.doc() = "rapidadapt C++ core (thin bindings; all logic lives in the C++ library)";
  m.attr("__version__") = rapidadapt::version();
  // network before learning: PolicyLearner.to_network returns a BeliefNetwork, and a signature names
  // a class only once it is bound (else it shows the C++ type)
  rapidadapt::bindings::bind_network(m);
  rapidadapt::bindings::bind_learning(m);
  rapidadapt::bindings::bind_world(m);
  rapidadapt::bindings::bind_loop(m);
  rapidadapt::bindings::bind_ask(m);  // after learning and loop: it adds members to their classes
}
