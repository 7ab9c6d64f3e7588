// rapidadapt._core: BeliefNetwork and BeliefQuery. Conversions and dtype checks only; every rule
// lives in the C++ library.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <optional>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "rapidadapt/network/belief_network.hpp"

namespace py = pybind11;

namespace rapidadapt::bindings {
namespace {

using Net = BeliefNetwork;
using Doubles = py::array_t<double, py::array::c_style | py::array::forcecast>;
using States = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>;

// Numbers only: a string, object or complex array is a TypeError, not a silent cast.
// Anything numpy can read (arrays, lists, scalars) becomes an array first.
py::array to_array(const py::object& obj, const char* what) {
  py::array a = py::array::ensure(obj);
  if (!a) throw py::type_error(std::string(what) + " must be array-like (a numpy array or a list of numbers)");
  return a;
}

Doubles as_doubles(const py::object& obj, const char* what) {
  const py::array a = to_array(obj, what);
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u') {
    throw py::type_error(std::string(what) + " must be an array of real numbers, got dtype " +
                         py::str(a.dtype()).cast<std::string>());
  }
  return Doubles::ensure(a);
}

States as_states(const py::object& obj) {
  const py::array a = to_array(obj, "states");
  const char kind = a.dtype().kind();
  if (kind != 'i' && kind != 'u') {
    throw py::type_error("states must be an integer array (state indices, -1 for unobserved), got dtype " +
                         py::str(a.dtype()).cast<std::string>());
  }
  return States::ensure(a);
}

// One row (ndim 1) -> (card,), many rows (ndim 2) -> (N, card).
py::array run_query(Net& net, const BeliefQuery& q, const py::object& states_in) {
  const States states = as_states(states_in);
  const py::ssize_t k = static_cast<py::ssize_t>(q.observed.size());
  const int card = net.cardinality(q.target);
  if (states.ndim() == 1 && states.shape(0) == k) {
    py::array_t<double> out(card);
    net.belief_batch(q, states.data(), 1, out.mutable_data());
    return std::move(out);
  }
  if (states.ndim() != 2 || states.shape(1) != k) {
    throw py::value_error("states must have shape (N, " + std::to_string(k) + ") (one column per observed variable) or (" +
                          std::to_string(k) + ",), got ndim " + std::to_string(states.ndim()) +
                          (states.ndim() >= 1 ? " with last axis " + std::to_string(states.shape(states.ndim() - 1)) : ""));
  }
  py::array_t<double> out({states.shape(0), static_cast<py::ssize_t>(card)});
  net.belief_batch(q, states.data(), states.shape(0), out.mutable_data());
  return std::move(out);
}

py::array cpt_array(const Net& net, const std::string& name) {
  const int v = net.index(name);
  const CptMatrix& t = net.cpt(v);
  std::vector<py::ssize_t> shape;
  for (int s : net.cpt_shape(v)) shape.push_back(s);
  py::array_t<double> out(shape);
  std::copy(t.data(), t.data() + t.size(), out.mutable_data());
  return std::move(out);
}

std::vector<std::string> names_of(const Net& net, const std::vector<int>& ids) {
  std::vector<std::string> names;
  for (int v : ids) names.push_back(net.name(v));
  return names;
}

// A query keeps its network alive and holds the resolved indices, so a call does no name lookups.
struct PyQuery {
  py::object owner;  // the Python BeliefNetwork
  Net* net;
  BeliefQuery query;
};

}  // namespace

void bind_network(py::module_& m) {
  py::class_<PyQuery>(m, "BeliefQuery",
                      "A prepared query: Bel(target) for evidence rows on fixed observed variables.")
      .def_property_readonly("target", [](const PyQuery& q) { return q.net->name(q.query.target); })
      .def_property_readonly("observed", [](const PyQuery& q) { return names_of(*q.net, q.query.observed); })
      .def("__call__", [](PyQuery& q, const py::object& states) { return run_query(*q.net, q.query, states); },
           py::arg("states"),
           "Bel(target) for one row (shape (k,)) -> (card,), or rows (N, k) -> (N, card); -1 = unobserved.");

  py::class_<Net>(m, "BeliefNetwork",
                  "Discrete Bayesian network on a polytree; Pearl's lambda/pi message passing.")
      .def(py::init<>())
      .def("add_variable", &Net::add_variable, py::arg("name"), py::arg("card"))
      .def("add_edge", &Net::add_edge, py::arg("parent"), py::arg("child"))
      .def("set_cpt",
           [](Net& net, const std::string& name, const py::object& table) {
             const Doubles t = as_doubles(table, "CPT");
             std::vector<int> shape(t.shape(), t.shape() + t.ndim());
             net.set_cpt(name, shape, t.data());
           },
           py::arg("name"), py::arg("table"))
      .def("cpt", &cpt_array, py::arg("name"))
      .def("cpt_shape", [](const Net& net, const std::string& name) {
             const std::vector<int> s = net.cpt_shape(net.index(name));
             py::tuple t(s.size());
             for (size_t i = 0; i < s.size(); ++i) t[i] = s[i];
             return t;
           }, py::arg("name"))
      .def_property_readonly("variables", [](const Net& net) {
             std::vector<std::string> names;
             for (int v = 0; v < net.size(); ++v) names.push_back(net.name(v));
             return names;
           })
      .def("__len__", &Net::size)
      .def("__contains__", &Net::has_variable, py::arg("name"))
      .def("index", &Net::index, py::arg("name"))
      .def("cardinality", [](const Net& net, const std::string& name) { return net.cardinality(net.index(name)); },
           py::arg("name"))
      .def("parents", [](const Net& net, const std::string& name) { return names_of(net, net.parents(net.index(name))); },
           py::arg("name"))
      .def("children", [](const Net& net, const std::string& name) { return names_of(net, net.children(net.index(name))); },
           py::arg("name"))
      .def("compile", &Net::compile)
      .def_property_readonly("is_naive_bayes", &Net::is_naive_bayes)
      .def_property("fast_path", &Net::fast_path, &Net::set_fast_path)
      .def("set_evidence", py::overload_cast<const std::string&, int>(&Net::set_evidence),
           py::arg("name"), py::arg("state"))
      .def("set_likelihood",
           [](Net& net, const std::string& name, const py::object& vector) {
             const Doubles v = as_doubles(vector, "likelihood");
             if (v.ndim() != 1) throw py::value_error("likelihood must be a 1-D array (one entry per state), got ndim " + std::to_string(v.ndim()));
             net.set_likelihood(name, Eigen::Map<const Eigen::VectorXd>(v.data(), v.shape(0)));
           },
           py::arg("name"), py::arg("likelihood"))
      .def("clear_evidence",
           [](Net& net, const std::optional<std::string>& name) {
             if (name) net.clear_evidence(*name); else net.clear_evidence();
           },
           py::arg("name") = py::none())
      .def("evidence", [](const Net& net) {
             py::dict out;
             for (int v = 0; v < net.size(); ++v) {
               if (net.evidence_state(v) >= 0) out[py::str(net.name(v))] = net.evidence_state(v);
               else if (net.has_likelihood(v)) out[py::str(net.name(v))] = Eigen::VectorXd(net.likelihood(v));
             }
             return out;
           }, "Current evidence: name -> state (hard) or likelihood array (soft).")
      .def("belief", [](Net& net, const std::string& name) { return Eigen::VectorXd(net.belief(name)); },
           py::arg("name"))
      .def("beliefs", [](Net& net) {
             py::dict out;
             for (int v = 0; v < net.size(); ++v) out[py::str(net.name(v))] = Eigen::VectorXd(net.belief(v));
             return out;
           })
      .def("query",
           [](py::object self, const std::string& target, const std::vector<std::string>& observed) {
             Net& net = self.cast<Net&>();
             return PyQuery{self, &net, net.make_query(target, observed)};
           },
           py::arg("target"), py::arg("observed"))
      .def("belief_batch",
           [](Net& net, const std::string& target, const std::vector<std::string>& observed, const py::object& states) {
             return run_query(net, net.make_query(target, observed), states);
           },
           py::arg("target"), py::arg("observed"), py::arg("states"))
      .def("to_json", &Net::to_json)
      .def_static("from_json", &Net::from_json, py::arg("text"))
      .def("save",
           [](const Net& net, const py::object& path) {
             py::module_::import("pathlib").attr("Path")(path).attr("write_text")(net.to_json());
           },
           py::arg("path"))
      .def_static("load",
                  [](const py::object& path) {
                    return Net::from_json(py::module_::import("pathlib").attr("Path")(path).attr("read_text")().cast<std::string>());
                  },
                  py::arg("path"))
      .def_static("naive_bayes",
                  [](const py::object& prior, const std::vector<py::object>& cpts,
                     const std::optional<std::vector<std::string>>& names) {
                    const Doubles p = as_doubles(prior, "prior");
                    if (p.ndim() != 1) throw py::value_error("prior must be a 1-D array (one entry per behavior)");
                    std::vector<CptMatrix> tables;
                    for (const py::object& c : cpts) {
                      const Doubles t = as_doubles(c, "CPT");
                      if (t.ndim() != 2) throw py::value_error("every CPT must be a 2-D array (behaviors x sensor states), got ndim " + std::to_string(t.ndim()));
                      tables.push_back(Eigen::Map<const CptMatrix>(t.data(), t.shape(0), t.shape(1)));
                    }
                    return Net::naive_bayes(Eigen::Map<const Eigen::VectorXd>(p.data(), p.shape(0)), tables,
                                            names.value_or(std::vector<std::string>{}));
                  },
                  py::arg("prior"), py::arg("cpts"), py::arg("names") = py::none(),
                  "B -> S1..Sn from a prior (m,) and CPTs (m, card_i); names: B's then the sensors'.")
      .def("__repr__", [](const Net& net) {
        return "<BeliefNetwork with " + std::to_string(net.size()) + " variables>";
      });
}

}  // namespace rapidadapt::bindings
