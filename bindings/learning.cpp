// Python bindings of the core: confidence, keeping rules, evidence stores, learners, measures.
// Thin: argument conversion and Python conveniences only; every rule lives in the C++ library.
#include <climits>
#include <cmath>
#include <cstdint>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/stl/filesystem.h>
#include <pybind11/stl.h>

#include "arrays.hpp"
#include "bindings.hpp"
#include "busy.hpp"
#include "rapidadapt/network/belief_network.hpp"
#include "rapidadapt/loop/checkpoint.hpp"
#include "rapidadapt/learning/confidence.hpp"
#include "rapidadapt/learning/evidence_store.hpp"
#include "rapidadapt/learning/measures.hpp"
#include "rapidadapt/learning/policy_learner.hpp"
#include "rapidadapt/learning/preference_learner.hpp"
#include "rapidadapt/learning/state_learner.hpp"

namespace py = pybind11;

namespace rapidadapt::bindings {
namespace {

py::object evicted_or_none(int evicted) { return evicted < 0 ? py::none() : py::cast(evicted); }

std::string verdict_repr(const Verdict& v) {
  return "Verdict(kept=" + std::string(v.kept ? "True" : "False") + ", change=" +
         py::repr(py::float_(v.change)).cast<std::string>() + ", evicted=" +
         py::repr(evicted_or_none(v.evicted)).cast<std::string>() + ", guarded=" + (v.guarded ? "True" : "False") + ")";
}

py::array confidence_py(const py::handle& alpha, double u) {
  auto a = float_array(alpha, "alpha");
  if (a.ndim() == 1) return py::cast(confidence(Eigen::Map<const Eigen::VectorXd>(a.data(), a.shape(0)), u));
  require_ndim(a, 2, "alpha", "(m,) or (N, m)");
  Eigen::Map<const RowMatrixXd> rows(a.data(), a.shape(0), a.shape(1));
  RowMatrixXd out(rows.rows(), rows.cols());
  Eigen::VectorXd row_out(rows.cols());
  for (Eigen::Index r = 0; r < rows.rows(); ++r) {
    confidence(rows.row(r).transpose(), u, row_out);
    out.row(r) = row_out.transpose();
  }
  return py::cast(out);
}

py::array confidence_change_py(const py::handle& alpha, const py::handle& j, double u) {
  auto a = float_array(alpha, "alpha");
  if (a.ndim() == 1) {
    if (!py::isinstance<py::int_>(j)) throw py::type_error("j must be an int when alpha has shape (m,)");
    return py::cast(confidence_change(Eigen::Map<const Eigen::VectorXd>(a.data(), a.shape(0)), j.cast<int>(), u));
  }
  require_ndim(a, 2, "alpha", "(m,) or (N, m)");
  Eigen::Map<const RowMatrixXd> rows(a.data(), a.shape(0), a.shape(1));
  Eigen::VectorXi js = py::isinstance<py::int_>(j) ? Eigen::VectorXi::Constant(rows.rows(), j.cast<int>())
                                                   : int_vector(j, "j");
  if (js.size() != rows.rows()) {
    throw py::value_error("j must be an int or have shape (N,) = (" + std::to_string(rows.rows()) + ",); got (" +
                          std::to_string(js.size()) + ",)");
  }
  RowMatrixXd out(rows.rows(), rows.cols());
  Eigen::VectorXd row_out(rows.cols());
  for (Eigen::Index r = 0; r < rows.rows(); ++r) {
    confidence_change(rows.row(r).transpose(), js[r], u, row_out);
    out.row(r) = row_out.transpose();
  }
  return py::cast(out);
}

// What every keeping rule offers in Python: its estimator, a constructor-like repr, value equality.
template <class Rule>
py::class_<Rule>& rule_members(py::class_<Rule>& c) {
  return c.def_property_readonly("estimator", [](const Rule& r) { return to_string(r.estimator); },
                                 "How counts become P(B): 'mean' (the Dirichlet mean, (n + 1) / (N + m)) or 'ml' (maximum likelihood, n / N; uniform while N = 0).")
      .def("__repr__", [](const Rule& r) { return describe(r); })
      .def("__eq__", [](const Rule& a, const Rule& b) { return describe(a) == describe(b); }, py::is_operator());
}

template <class Rule>
Rule validated(Rule rule) {
  validate(rule);
  return rule;
}

void bind_rules(py::module_& m) {
  py::class_<SignificanceConfig> significance(m, "SignificanceConfig", "The thesis' keeping rule: keep a datum when E >= theta.");
  significance
      .def(py::init([](double theta, double u, const std::string& criterion, bool liveness, const std::string& forget,
                       int capacity, const std::string& estimator) {
             return validated(SignificanceConfig{theta, u, parse_criterion(criterion), liveness, parse_forget(forget),
                                                 capacity, parse_estimator(estimator)});
           }),
           py::kw_only(), py::arg("theta") = 1e-6, py::arg("u") = 0.5, py::arg("criterion") = "decision",
           py::arg("liveness").noconvert() = true, py::arg("forget") = "switch", py::arg("capacity") = 0,
           py::arg("estimator") = "mean")
      .def_readonly("theta", &SignificanceConfig::theta, "Significance threshold, 0 < theta < 1: keep when E >= theta.")
      .def_readonly("u", &SignificanceConfig::u, "Integration limit of the degree of confidence, 0 < u <= 0.5.")
      .def_property_readonly("criterion", [](const SignificanceConfig& c) { return to_string(c.criterion); },
                             "'decision' (E of the behavior decided) or 'observed' (of the datum's own behavior).")
      .def_readonly("liveness", &SignificanceConfig::liveness,
                    "True: the liveness guard keeps a datum that would otherwise freeze the store.")
      .def_property_readonly("forget", [](const SignificanceConfig& c) { return to_string(c.forget); },
                             "'switch' (forget the old behavior's data on a change) or 'none'.")
      .def_readonly("capacity", &SignificanceConfig::capacity, "Data held at most, the oldest deleted first (0: no limit).")
      .def(py::pickle([](const SignificanceConfig& c) {
                        return py::make_tuple(c.theta, c.u, to_string(c.criterion), c.liveness, to_string(c.forget),
                                              c.capacity, to_string(c.estimator));
                      },
                      [](const py::tuple& t) {
                        return validated(SignificanceConfig{t[0].cast<double>(), t[1].cast<double>(),
                                                            parse_criterion(t[2].cast<std::string>()), t[3].cast<bool>(),
                                                            parse_forget(t[4].cast<std::string>()), t[5].cast<int>(),
                                                            parse_estimator(t[6].cast<std::string>())});
                      }));
  rule_members(significance);

  py::class_<KeepAll> keep_all(m, "KeepAll", "Baseline: every datum is counted (Eq. 3.4/3.5).");
  keep_all.def(py::init([](const std::string& estimator) { return KeepAll{parse_estimator(estimator)}; }),
               py::kw_only(), py::arg("estimator") = "mean");
  keep_all.def(py::pickle([](const KeepAll& r) { return py::make_tuple(to_string(r.estimator)); },
                          [](const py::tuple& t) { return KeepAll{parse_estimator(t[0].cast<std::string>())}; }));
  rule_members(keep_all);

  py::class_<Window> window(m, "Window", "Baseline: the last n data are kept.");
  window
      .def(py::init([](int n, const std::string& estimator) { return validated(Window{n, parse_estimator(estimator)}); }),
           py::arg("n"), py::kw_only(), py::arg("estimator") = "mean")
      .def_readonly("n", &Window::n, "How many of the latest data are kept.")
      .def(py::pickle([](const Window& r) { return py::make_tuple(r.n, to_string(r.estimator)); },
                      [](const py::tuple& t) {
                        return validated(Window{t[0].cast<int>(), parse_estimator(t[1].cast<std::string>())});
                      }));
  rule_members(window);

  py::class_<Forgetting> forgetting(m, "Forgetting", "Baseline: counts decay by `decay` before each datum is added.");
  forgetting
      .def(py::init([](double decay, const std::string& estimator) {
             return validated(Forgetting{decay, parse_estimator(estimator)});
           }),
           py::arg("decay"), py::kw_only(), py::arg("estimator") = "mean")
      .def_readonly("decay", &Forgetting::decay, "Factor in (0, 1] the counts are multiplied by before each datum.")
      .def(py::pickle([](const Forgetting& r) { return py::make_tuple(r.decay, to_string(r.estimator)); },
                      [](const py::tuple& t) {
                        return validated(Forgetting{t[0].cast<double>(), parse_estimator(t[1].cast<std::string>())});
                      }));
  rule_members(forgetting);
}

void bind_store(py::module_& m) {
  py::class_<Verdict>(m, "Verdict", "What a store did with one offered datum.")
      .def_readonly("kept", &Verdict::kept, "True when the store kept the datum (its count went up by one).")
      .def_readonly("change", &Verdict::change,
                    "E, the size of the change of confidence the datum makes (the significance rule keeps it when "
                    "E >= theta); NaN for the baselines KeepAll, Window and Forgetting, which do not evaluate it.")
      .def_property_readonly("evicted", [](const Verdict& v) { return evicted_or_none(v.evicted); },
                             "The behavior of the datum deleted to make room (forget='switch', a capacity or a "
                             "Window), or None when nothing was deleted.")
      .def_readonly("guarded", &Verdict::guarded, "True when the liveness guard kept the datum although E < theta.")
      .def("__repr__", &verdict_repr);

  py::class_<EvidenceStore>(m, "EvidenceStore",
                            "One store of kept data over m behaviors (design.md §4.4): each offered datum (a behavior "
                            "index) is kept or discarded by the store's keeping rule, and the kept counts are what the "
                            "learners turn into P(B) or a CPT row. With the default SignificanceConfig (forget='switch') "
                            "a kept datum of behavior j deletes the oldest kept datum of another behavior, so the "
                            "store stays small. offer() allocates nothing.")
      .def(py::init<int, KeepingRule>(), py::arg("m"), py::arg("rule") = KeepingRule{SignificanceConfig{}},
           "A store over m >= 2 behaviors with a keeping rule (default SignificanceConfig()). ValueError for m < 2 or "
           "a bad rule.")
      .def("offer", &EvidenceStore::offer, py::arg("j"),
           "Offers one datum of behavior j (0 <= j < m) and returns the Verdict: kept or not, E, the evicted "
           "behavior, guarded. ValueError for j out of range.")
      .def("offer_batch",
           [](EvidenceStore& s, const py::handle& js) {
             const Eigen::VectorXi j = int_vector(js, "j");
             for (Eigen::Index i = 0; i < j.size(); ++i) check_behavior_index(j[i], s.behaviors());
             Eigen::Array<bool, Eigen::Dynamic, 1> kept(j.size()), guarded(j.size());
             Eigen::VectorXd change(j.size());
             Eigen::VectorXi evicted(j.size());
             for (Eigen::Index i = 0; i < j.size(); ++i) {
               const Verdict v = s.offer(j[i]);
               kept[i] = v.kept;
               guarded[i] = v.guarded;
               change[i] = v.change;
               evicted[i] = v.evicted;
             }
             py::dict d;
             d["kept"] = kept;
             d["change"] = change;
             d["evicted"] = evicted;
             d["guarded"] = guarded;
             return d;
           },
           py::arg("j"), "Offer a sequence; returns arrays kept, change, evicted (-1: none), guarded.")
      .def("counts", [](const EvidenceStore& s) { return Eigen::VectorXd(s.counts()); },
           "The kept count of each behavior, float64 of shape (m,) (fractional under Forgetting).")
      .def_property_readonly("total", &EvidenceStore::total, "The kept count over all behaviors, counts().sum().")
      .def_property_readonly("behaviors", &EvidenceStore::behaviors, "m, the number of behaviors.")
      .def_property_readonly("offers", &EvidenceStore::offers, "Data offered so far, kept or not.")
      .def_property_readonly("rule", &EvidenceStore::rule,
                             "The keeping rule (SignificanceConfig, KeepAll, Window or Forgetting).")
      .def("data",
           [](const EvidenceStore& s) {
             Eigen::Matrix<long long, Eigen::Dynamic, 2, Eigen::RowMajor> out(static_cast<Eigen::Index>(s.data().size()), 2);
             for (std::size_t i = 0; i < s.data().size(); ++i) {
               out(static_cast<Eigen::Index>(i), 0) = s.data()[i].behavior;
               out(static_cast<Eigen::Index>(i), 1) = s.data()[i].offer;
             }
             return out;
           },
           "Kept data in arrival order as an int64 array of shape (n, 2): (behavior, offer index); empty for KeepAll "
           "and Forgetting, which keep counts only.")
      .def("clear", &EvidenceStore::clear, "Forgets every kept datum and the offer count (the rule stays).")
      .def("__len__", [](const EvidenceStore& s) { return static_cast<std::size_t>(std::llround(s.total())); },
           "The kept count, total rounded to an int.")
      .def("__repr__", [](const EvidenceStore& s) {
        return "EvidenceStore(m=" + std::to_string(s.behaviors()) + ", rule=" + describe(s.rule()) +
               ", total=" + py::repr(py::float_(s.total())).cast<std::string>() + ")";
      });
}

py::dict preference_trace(const PreferenceTrace& t) {
  py::dict d;
  d["kept"] = t.kept;
  d["guarded"] = t.guarded;
  d["change"] = t.change;
  d["evicted"] = t.evicted;
  d["choice"] = t.choice;
  d["prior"] = t.prior;
  d["stored"] = t.stored;
  return d;
}

// A learner from the bytes of its pickle (a sealed checkpoint document of the same type).
template <typename Concrete>
Concrete unpickled(const py::bytes& state) {
  std::unique_ptr<Learner> learner = learner_from_checkpoint(state.cast<std::string>(), "pickle");
  if (auto* concrete = dynamic_cast<Concrete*>(learner.get())) return std::move(*concrete);
  throw CheckpointError("pickle: holds a " + learner->type_name() + ", not the learner being unpickled");
}

// The scenario file's name for a learner's type (scenario.hpp's learner.kind).
std::string learner_kind(const Learner& l) {
  const std::string type = l.type_name();
  if (type == "PreferenceLearner") return "preference";
  if (type == "PolicyLearner") return "policy";
  if (type == "StateLearner") return "state";
  return type;
}

void bind_learner_contract(py::module_& m) {
  guarded_class<Learner>(m, "Learner",
                      "The learner contract (design.md §4.10) that ControlLoop, Run and checkpoints use; the base of "
                      "PreferenceLearner and PolicyLearner. Not constructible: a Python learner for ControlLoop needs no "
                      "base class, only behaviors, observe(states, b), posterior(states) and act(states).")
      .def_property_readonly("type_name", &Learner::type_name, "The type as named in checkpoints, e.g. 'PolicyLearner'.")
      .def_property_readonly("sensor_states", &Learner::sensor_states, "States per sensor; empty: no sensor model.")
      .def_property_readonly("kind", [](const Learner& l) { return learner_kind(l); },
                             "The learner's kind as a scenario names it: 'preference', 'policy' or 'state'.")
      .def_property_readonly("stored", &Learner::stored, "Data kept by all of the learner's stores.")
      .def_property_readonly("behaviors", &Learner::behaviors, "m, the number of behaviors.")
      .def_property_readonly("sensors", &Learner::sensors, "Sensors of the sensor model (0: none).")
      .def_property_readonly("rule", &Learner::rule, "The keeping rule of the learner's stores.");
}

void bind_preference(py::module_& m) {
  guarded_class<PreferenceLearner, Learner>(
      m, "PreferenceLearner",
      "Thesis chapter 3 (design.md §4.5): the user's preference, the prior P(B) over m behaviors, from one "
      "EvidenceStore. It has no sensor model: in a ControlLoop it ignores the states, its posterior is the prior "
      "and it acts on argmax P(B). Pickles, and save_model() writes it, with every kept datum.")
      .def(py::init<int, KeepingRule>(), py::arg("m"), py::arg("rule") = KeepingRule{SignificanceConfig{}},
           "A learner over m >= 2 behaviors with a keeping rule (default SignificanceConfig()). ValueError for m < 2 or "
           "a bad rule.")
      .def("observe", py::overload_cast<int>(&PreferenceLearner::observe), py::arg("b"),
           "Offers one demonstration of behavior b (0 <= b < m) to the store and updates prior(); returns the "
           "store's Verdict. ValueError for b out of range.")
      .def("observe_batch",
           [](PreferenceLearner& l, const py::handle& b) { return preference_trace(l.observe_sequence(int_vector(b, "b"))); },
           py::arg("b"),
           "Observe a whole sequence; returns arrays kept, guarded, change, evicted, choice, prior (N, m), stored.")
      .def("prior", [](const PreferenceLearner& l) { return Eigen::VectorXd(l.prior()); },
           "P(B), float64 of shape (m,), summing to 1: the rule's estimator over the kept counts ('mean': "
           "(1 + n_b) / (m + N); 'ml': n_b / N, uniform while N = 0).")
      .def("counts", [](const PreferenceLearner& l) { return Eigen::VectorXd(l.counts()); },
           "The store's kept count per behavior, float64 of shape (m,).")
      .def("choice", &PreferenceLearner::choice, "argmax P(B), the lowest index on ties (what act() returns).")
      .def_property_readonly("store", &PreferenceLearner::store, py::return_value_policy::reference_internal,
                             "The EvidenceStore behind P(B) (a view: it changes as the learner observes).")
      .def(py::pickle([](const PreferenceLearner& l) { return py::bytes(checkpoint_text(l)); }, &unpickled<PreferenceLearner>))
      .def("__repr__", [](const PreferenceLearner& l) {
        return "PreferenceLearner(m=" + std::to_string(l.behaviors()) + ", rule=" + describe(l.store().rule()) + ")";
      });
}

Eigen::VectorXi checked_states(const PolicyLearner& l, const py::handle& states) {
  Eigen::VectorXi s = int_vector(states, "states");
  if (s.size() != l.sensors()) {
    throw py::value_error("states must have shape (" + std::to_string(l.sensors()) + ",), one state per sensor; got (" +
                          std::to_string(s.size()) + ",)");
  }
  return s;
}

// The per-tick calls (posterior, act) take their states without widening or copying when they come
// as a 1-D C-contiguous int32 or int64 numpy array of the right length (the dtypes World.states()
// and the logs give): int32 is read in place, int64 is range-checked into a small buffer. Anything
// else takes checked_states (same answers, same errors).
class FastStates {
 public:
  FastStates(const PolicyLearner& l, const py::handle& states) {
    const auto n = static_cast<py::ssize_t>(l.sensors());
    if (py::isinstance<py::array_t<std::int32_t>>(states)) {
      const auto a = py::reinterpret_borrow<py::array>(states);
      if (a.ndim() == 1 && a.shape(0) == n && (n <= 1 || a.strides(0) == 4)) {
        data_ = static_cast<const int*>(a.data());
        return;
      }
    } else if (py::isinstance<py::array_t<std::int64_t>>(states)) {
      const auto a = py::reinterpret_borrow<py::array>(states);
      if (a.ndim() == 1 && a.shape(0) == n && (n <= 1 || a.strides(0) == 8)) {
        const auto* p = static_cast<const std::int64_t*>(a.data());
        int* out = n <= kSmall ? small_ : (heap_.resize(static_cast<std::size_t>(n)), heap_.data());
        bool fits = true;
        for (py::ssize_t i = 0; i < n; ++i) {
          fits = fits && p[i] >= INT_MIN && p[i] <= INT_MAX;
          out[i] = static_cast<int>(p[i]);
        }
        if (fits) {
          data_ = out;
          return;
        }
      }
    }
    heap_.clear();
    const Eigen::VectorXi s = checked_states(l, states);  // the general path and its errors
    heap_.assign(s.data(), s.data() + s.size());
    data_ = heap_.data();
  }
  const int* data() const { return data_; }

 private:
  static constexpr py::ssize_t kSmall = 64;
  int small_[kSmall];
  std::vector<int> heap_;
  const int* data_ = nullptr;
};

py::dict policy_trace(const PolicyTrace& t) {
  py::dict d;
  d["prior_kept"] = t.prior_kept;
  d["prior_change"] = t.prior_change;
  d["kept"] = t.kept;
  d["change"] = t.change;
  d["evicted"] = t.evicted;
  d["posterior"] = t.posterior;
  d["stored"] = t.stored;
  return d;
}

void bind_state_learner(py::module_& m);

void bind_policy(py::module_& m) {
  py::class_<PolicyVerdict>(m, "PolicyVerdict", "Verdicts of one observation: the prior store's and each sensor's.")
      .def_readonly("prior", &PolicyVerdict::prior, "The Verdict of the behavior store (the prior P(B)).")
      .def_readonly("sensors", &PolicyVerdict::sensors,
                    "One Verdict per sensor i: that of the store (i, s_i) the datum went to (a list of n Verdicts).")
      .def("__repr__", [](const PolicyVerdict& v) {
        return "PolicyVerdict(prior=" + verdict_repr(v.prior) + ", sensors=<" + std::to_string(v.sensors.size()) + ">)";
      });

  guarded_class<PolicyLearner, Learner>(
      m, "PolicyLearner",
      "Thesis chapter 4 (design.md §4.6): the naive-Bayes behavior network B -> S1..Sn learned from demonstrations. "
      "The prior P(B) comes from one behavior store, and CPT_i[b, d] = P(S_i = d | B = b) from one EvidenceStore per "
      "sensor proposition (sensor i, state d), each keeping or discarding on its own. posterior(s) is Bel(B | s) by "
      "Pearl's messages (Eq. 3.2/3.3). States are integer arrays of shape (n,), one state 0..sensor_states[i]-1 per "
      "sensor; float states are a TypeError, never truncated. observe(), posterior() and act() allocate nothing in "
      "C++. Pickles, and save_model() writes it, with every store's contents.")
      .def(py::init<int, std::vector<int>, KeepingRule>(), py::arg("m"), py::arg("sensor_states"),
           py::arg("rule") = KeepingRule{SignificanceConfig{}},
           "A learner over m >= 2 behaviors and n = len(sensor_states) >= 1 sensors, sensor i having "
           "sensor_states[i] >= 2 states; every store uses `rule` (default SignificanceConfig()). ValueError otherwise.")
      .def("observe",
           [](PolicyLearner& l, const py::handle& states, int b) { return l.observe(checked_states(l, states).data(), b); },
           py::arg("states"), py::arg("b"),
           "Offers one demonstration (s, b): b (0 <= b < m) to the behavior store and to the store (i, s_i) of every "
           "sensor; states of shape (n,). Returns the PolicyVerdict (the prior store's Verdict and one per sensor). "
           "TypeError for non-integer states; ValueError for another shape, a state or b out of range.")
      .def("observe_batch",
           [](PolicyLearner& l, const py::handle& states, const py::handle& b) {
             return policy_trace(l.observe_sequence(int_matrix(states, "states"), int_vector(b, "b")));
           },
           py::arg("states"), py::arg("b"),
           "Observes N demonstrations in one call: states (N, n) and b (N,) integer arrays. Returns a dict of arrays, "
           "one row per datum: prior_kept (N,) bool, prior_change (N,), kept (N, n) bool, change (N, n), evicted "
           "(N, n) int (-1: none), posterior (N, m) (Bel(B | s) after the datum), stored (N,) (kept data over all "
           "stores). Errors as observe().")
      .def("prior", [](const PolicyLearner& l) { return Eigen::VectorXd(l.prior()); },
           "P(B) from the behavior store, float64 of shape (m,), summing to 1 (the rule's estimator).")
      .def("cpt", [](const PolicyLearner& l, int i) { return RowMatrixXd(l.cpt(i)); }, py::arg("i"),
           "CPT_i = P(S_i | B) of sensor i (0 <= i < n), float64 of shape (m, sensor_states[i]); row b sums to 1. "
           "ValueError for i out of range.")
      .def("posterior",
           [](const PolicyLearner& l, const py::handle& states) {
             const FastStates s(l, states);
             py::array_t<double> out(l.behaviors());  // written in place: no copy on return
             l.posterior(s.data(), out.mutable_data());
             return out;
           },
           py::arg("states"),
           "Bel(B | s) = beta P(B) prod_i CPT_i[:, s_i] (Eq. 3.2/3.3) for hard evidence s of shape (n,): float64 of "
           "shape (m,), summing to 1. TypeError for non-integer states; ValueError for another shape or a state out "
           "of range.")
      .def("posterior_soft",
           [](const PolicyLearner& l, const std::vector<py::object>& lambdas) {
             std::vector<Eigen::VectorXd> v;
             for (std::size_t i = 0; i < lambdas.size(); ++i) v.push_back(float_vector(lambdas[i], "lambdas[" + std::to_string(i) + "]"));
             return l.posterior_soft(v);
           },
           py::arg("lambdas"),
           "Bel(B | soft evidence): lambdas is a list of n likelihood vectors, lambdas[i] of shape "
           "(sensor_states[i],), finite, non-negative and not all zero; Bel(B) = beta P(B) prod_i CPT_i lambdas[i]. "
           "Returns (m,) float64. ValueError for the wrong count or shape or such values.")
      .def("posterior_batch", [](const PolicyLearner& l, const py::handle& s) { return l.posterior_batch(int_matrix(s, "states")); },
           py::arg("states"),
           "posterior() for N states at once: states (N, n) integer -> (N, m) float64, row r = Bel(B | states[r]). "
           "Errors as posterior().")
      .def("act", [](const PolicyLearner& l, const py::handle& states) { return l.act(FastStates(l, states).data()); },
           py::arg("states"),
           "The behavior the robot drives by in state s (shape (n,)): argmax Bel(B | s), the lowest index on ties. "
           "Errors as posterior().")
      .def("to_network", &PolicyLearner::to_network,
           "The behavior network B -> S1..Sn with the current prior and CPTs, as a BeliefNetwork.")
      .def("store", &PolicyLearner::store, py::arg("i"), py::arg("d"), py::return_value_policy::reference_internal,
           "The EvidenceStore of proposition (sensor i, state d), over the m behaviors (a view). ValueError for i or d "
           "out of range.")
      .def_property_readonly("prior_store", &PolicyLearner::prior_store, py::return_value_policy::reference_internal,
                             "The behavior store behind prior() (a view).")
      .def(py::pickle([](const PolicyLearner& l) { return py::bytes(checkpoint_text(l)); }, &unpickled<PolicyLearner>))
      .def("__repr__", [](const PolicyLearner& l) {
        return "PolicyLearner(m=" + std::to_string(l.behaviors()) + ", sensors=" + std::to_string(l.sensors()) +
               ", rule=" + describe(l.rule()) + ")";
      });
  bind_state_learner(m);
}

void bind_state_learner(py::module_& m) {
  py::class_<StateLearnerConfig>(m, "StateLearnerConfig",
                                 "Sizes of a StateLearner (design.md §4.11): capacity (states held at most), change_states "
                                 "(distinct contradicted states that declare a policy change) within change_window "
                                 "observations, modes (policies remembered at once) and recall_states (distinct states "
                                 "where another mode was right and the answer wrong that switch back to it) and merge_states "
                                 "(states two modes must share, all agreeing, to be taken as one policy). The generalizer's nearest expert: "
                                 "distance ('levels': sum of |s_i - s'_i|; 'vdm': the value difference metric of the mode's own "
                                 "labels, so sensors that do not tell the behaviors apart add nothing), temperature (0: only the "
                                 "nearest states vote; t > 0: every labelled state votes exp(-t (d - d_min))) and mirror (empty: "
                                 "none; else mirror[b] is behavior b seen in a left-right mirror, e.g. [0, 2, 1] for forward, "
                                 "left, right, and every labelled state also votes mirrored: sensors reversed, label mirrored). generalizer "
                                 "'tree' puts a classification tree over the splits s_i <= v in place of the nearest states "
                                 "(CART, Gini, grown to pure leaves; the labelled states of the query's leaf vote), with "
                                 "distance 'levels' and temperature 0. mapped_expert: the second expert (the previous mode's "
                                 "label through the map of labels between the modes) competes with the first; False: the "
                                 "first always answers. recall_by_generalizer: at a change, a mode with no label at a "
                                 "surprise's state is scored there by its generalizer's answer, at half a label's weight.")
      .def(py::init([](int capacity, int change_states, int change_window, int modes, int recall_states, int merge_states,
                       const std::string& distance, double temperature, std::vector<int> mirror, const std::string& generalizer,
                       bool mapped_expert, bool recall_by_generalizer) {
             StateLearnerConfig c{capacity, change_states, change_window, modes, recall_states, merge_states};
             c.distance = distance_from_name(distance);
             c.temperature = temperature;
             c.mirror = std::move(mirror);
             c.generalizer = generalizer_from_name(generalizer);
             c.mapped_expert = mapped_expert;
             c.recall_by_generalizer = recall_by_generalizer;
             c.validate();
             return c;
           }),
           py::arg("capacity") = 1024, py::arg("change_states") = 2, py::arg("change_window") = 200, py::arg("modes") = 4,
           py::arg("recall_states") = 2, py::arg("merge_states") = 8, py::arg("distance") = "levels", py::arg("temperature") = 0.0,
           py::arg("mirror") = std::vector<int>{}, py::arg("generalizer") = "nearest",
           py::arg("mapped_expert") = true, py::arg("recall_by_generalizer") = false)
      .def_readonly("capacity", &StateLearnerConfig::capacity, "States held at most.")
      .def_readonly("change_states", &StateLearnerConfig::change_states,
                    "Distinct contradicted states that declare a policy change.")
      .def_readonly("change_window", &StateLearnerConfig::change_window, "Observations change_states must fall within.")
      .def_readonly("modes", &StateLearnerConfig::modes, "Policies remembered at once.")
      .def_readonly("recall_states", &StateLearnerConfig::recall_states,
                    "Distinct states where another mode was right that switch back to it.")
      .def_readonly("merge_states", &StateLearnerConfig::merge_states,
                    "States two modes must share, all agreeing, to be taken as one policy.")
      .def_property_readonly("distance", [](const StateLearnerConfig& c) { return std::string(distance_name(c.distance)); },
                             "The nearest expert's distance: 'levels' or 'vdm'.")
      .def_readonly("temperature", &StateLearnerConfig::temperature,
                    "Vote weight exp(-temperature (d - d_min)); 0: only the nearest states vote.")
      .def_readonly("mirror", &StateLearnerConfig::mirror, "Behavior b in a left-right mirror is mirror[b]; empty: no mirror.")
      .def_property_readonly("generalizer", [](const StateLearnerConfig& c) { return std::string(generalizer_name(c.generalizer)); },
                             "The generalizer's first expert: 'nearest' (the nearest labelled states) or 'tree' (a classification tree).")
      .def_readonly("mapped_expert", &StateLearnerConfig::mapped_expert,
                    "Whether the mapped expert (the previous mode's label through the label map) competes with the first.")
      .def_readonly("recall_by_generalizer", &StateLearnerConfig::recall_by_generalizer,
                    "Whether, at a change, a mode without a label at a surprise's state is scored by its generalizer "
                    "(half a label's weight).")
      .def(py::pickle([](const StateLearnerConfig& c) {
                        return py::make_tuple(c.capacity, c.change_states, c.change_window, c.modes, c.recall_states,
                                              c.merge_states, std::string(distance_name(c.distance)), c.temperature, c.mirror,
                                              std::string(generalizer_name(c.generalizer)), c.mapped_expert,
                                              c.recall_by_generalizer);
                      },
                      [](const py::tuple& t) {
                        if (t.size() != 6 && t.size() != 9 && t.size() != 11 && t.size() != 12)
                          throw py::value_error("StateLearnerConfig pickle: 6, 9, 11 or 12 fields expected");
                        StateLearnerConfig c{t[0].cast<int>(), t[1].cast<int>(), t[2].cast<int>(), t[3].cast<int>(),
                                             t[4].cast<int>(), t[5].cast<int>()};
                        if (t.size() >= 9) {
                          c.distance = distance_from_name(t[6].cast<std::string>());
                          c.temperature = t[7].cast<double>();
                          c.mirror = t[8].cast<std::vector<int>>();
                        }
                        if (t.size() >= 11) {
                          c.generalizer = generalizer_from_name(t[9].cast<std::string>());
                          c.mapped_expert = t[10].cast<bool>();
                        }
                        if (t.size() == 12) c.recall_by_generalizer = t[11].cast<bool>();
                        c.validate();
                        return c;
                      }))
      .def("__repr__", [](const StateLearnerConfig& c) {
        return "StateLearnerConfig(capacity=" + std::to_string(c.capacity) + ", change_states=" + std::to_string(c.change_states) +
               ", change_window=" + std::to_string(c.change_window) + ", modes=" + std::to_string(c.modes) +
               ", recall_states=" + std::to_string(c.recall_states) + ", merge_states=" + std::to_string(c.merge_states) +
               ", distance='" + distance_name(c.distance) + "', temperature=" + py::repr(py::float_(c.temperature)).cast<std::string>() +
               ", mirror=" + py::repr(py::cast(c.mirror)).cast<std::string>() + ", generalizer='" + generalizer_name(c.generalizer) +
               "', mapped_expert=" + (c.mapped_expert ? "True" : "False") +
               ", recall_by_generalizer=" + (c.recall_by_generalizer ? "True" : "False") + ")";
      });

  auto states_of = [](const StateLearner& l, const py::handle& states) {
    Eigen::VectorXi s = int_vector(states, "states");
    if (s.size() != l.sensors()) {
      throw py::value_error("states must have shape (" + std::to_string(l.sensors()) + ",), one state per sensor; got (" +
                            std::to_string(s.size()) + ",)");
    }
    return s;
  };
  guarded_class<StateLearner, Learner>(
      m, "StateLearner",
      "The state-keyed policy learner (design.md §4.11): per visited discretized state one evidence store per "
      "remembered policy (mode); change detection (contradicted labels in change_states distinct states within "
      "change_window observations, or another mode right where the answer was wrong in recall_states states) that "
      "switches to the mode that explains the recent surprises, else to a new one; and a generalizer for states the "
      "current mode was not taught (nearest taught states, or their vote mapped through the previous policy, "
      "whichever has been right more often lately).")
      .def(py::init<int, std::vector<int>, KeepingRule, StateLearnerConfig>(), py::arg("m"), py::arg("sensor_states"),
           py::arg("rule") = KeepingRule{SignificanceConfig{}}, py::arg("config") = StateLearnerConfig{})
      .def("observe", [states_of](StateLearner& l, const py::handle& states, int b) { return l.observe(states_of(l, states).data(), b); },
           py::arg("states"), py::arg("b"),
           "Offers one demonstration (s, b): states of shape (n,), 0 <= b < m. It may declare a policy change (a "
           "contradiction in change_states distinct states, or a recall) and then switches mode; then b goes to the "
           "current mode's store of s. Returns a PolicyVerdict whose every sensor entry is that store's Verdict. "
           "ValueError for another shape, a state or b out of range.")
      .def("observe_batch",
           [](StateLearner& l, const py::handle& states, const py::handle& b) {
             const RowMatrixXi s = int_matrix(states, "states");
             const Eigen::VectorXi bs = int_vector(b, "b");
             if (s.cols() != l.sensors() || s.rows() != bs.size())
               throw py::value_error("observe_batch needs states (N, " + std::to_string(l.sensors()) + ") and b (N,)");
             for (Eigen::Index r = 0; r < s.rows(); ++r) l.check_states(s.row(r).data());
             RowMatrixXd post(s.rows(), l.behaviors());
             Eigen::VectorXd stored(s.rows());
             Eigen::Array<bool, Eigen::Dynamic, 1> kept(s.rows());
             for (Eigen::Index r = 0; r < s.rows(); ++r) {
               kept[r] = l.observe(s.row(r).data(), bs[r]).sensors.at(0).kept;
               l.posterior(s.row(r).data(), post.row(r).data());
               stored[r] = l.stored();
             }
             py::dict d;
             d["kept"] = kept;
             d["posterior"] = post;
             d["stored"] = stored;
             return d;
           },
           py::arg("states"), py::arg("b"),
           "Observes N demonstrations: states (N, n) and b (N,) integer arrays. Returns a dict of arrays, one row per "
           "datum: kept (N,) bool, posterior (N, m) (Bel(B | s) after it), stored (N,). Errors as observe().")
      .def("prior", [](const StateLearner& l) { return Eigen::VectorXd(l.prior()); }, "P(B) of all demonstrations (the behavior store).")
      .def("posterior",
           [states_of](const StateLearner& l, const py::handle& states) {
             Eigen::VectorXd out(l.behaviors());
             l.posterior(states_of(l, states).data(), out.data());
             return out;
           },
           py::arg("states"),
           "Bel(B | s) for states of shape (n,), float64 of shape (m,): the current mode's store of s when it was "
           "taught there, else the generalizer (nearest taught states, or their vote mapped through the previous "
           "policy), else the previous mode's answer, else uniform (source() says which). ValueError for another "
           "shape or a state out of range.")
      .def("posterior_batch",
           [](const StateLearner& l, const py::handle& states) {
             const RowMatrixXi s = int_matrix(states, "states");
             if (s.cols() != l.sensors()) throw py::value_error("posterior_batch needs states (N, " + std::to_string(l.sensors()) + ")");
             RowMatrixXd out(s.rows(), l.behaviors());
             for (Eigen::Index r = 0; r < s.rows(); ++r) l.posterior(s.row(r).data(), out.row(r).data());
             return out;
           },
           py::arg("states"), "posterior() for N states at once: states (N, n) integer -> (N, m) float64.")
      .def("act", [states_of](const StateLearner& l, const py::handle& states) { return l.act(states_of(l, states).data()); },
           py::arg("states"), "The behavior the robot drives by in s (shape (n,)): argmax Bel(B | s), the lowest index on ties.")
      .def("label",
           [states_of](const StateLearner& l, const py::handle& s, std::optional<int> mode) {
             return mode ? l.label_in(states_of(l, s).data(), *mode) : l.label(states_of(l, s).data());
           },
           py::arg("states"), py::arg("mode") = py::none(),
           "The behavior the current mode (or the given mode, 0 <= mode < modes) was taught in s, its store's "
           "argmax; -1 when that mode holds no label for s.")
      .def("is_fresh", [states_of](const StateLearner& l, const py::handle& s) { return l.is_fresh(states_of(l, s).data()); },
           py::arg("states"), "True if the current mode holds a label for s.")
      .def("source", [states_of](const StateLearner& l, const py::handle& s) { return l.source(states_of(l, s).data()); },
           py::arg("states"), "How posterior(s) answers: 0 the current mode's store, 1 nearest states, 2 nearest states "
           "mapped through the previous policy, 3 the previous mode, 4 uniform.")
      .def("experts",
           [states_of](const StateLearner& l, const py::handle& s) {
             int nearest = -1, mapped = -1;
             l.experts(states_of(l, s).data(), nearest, mapped);
             return py::make_tuple(nearest, mapped);
           },
           py::arg("states"), "The generalizer's experts' choices at s: (nearest, mapped); -1 where one has nothing to go on.")
      .def("key", [states_of](const StateLearner& l, const py::handle& s) { return l.key(states_of(l, s).data()); },
           py::arg("states"), "The mixed-radix index of s (sensor 0 most significant).")
      .def_property_readonly("states_held", &StateLearner::states_held, "Slots in use.")
      .def_property_readonly("fresh_states", &StateLearner::fresh_states, "Slots with a label in the current mode.")
      .def_property_readonly("mode", &StateLearner::mode, "The current mode (policy), in [0, modes).")
      .def_property_readonly("previous_mode", &StateLearner::previous_mode, "The mode before the last change (-1: none).")
      .def_property_readonly("change_count", &StateLearner::change_count, "Changes declared so far.")
      .def_property_readonly("recall_count", &StateLearner::recall_count, "Changes that went back to a mode in use.")
      .def_property_readonly("change_modes", &StateLearner::change_modes, "The mode each change switched to (last 64).")
      .def_property_readonly("observations", &StateLearner::observations, "Demonstrations observed so far.")
      .def_property_readonly("changes", &StateLearner::changes, "Observation counts at which changes were declared (last 64).")
      .def_property_readonly("config", &StateLearner::config, "The StateLearnerConfig it was built with.")
      .def(py::pickle([](const StateLearner& l) { return py::bytes(checkpoint_text(l)); }, &unpickled<StateLearner>))
      .def("__repr__", [](const StateLearner& l) {
        return "StateLearner(m=" + std::to_string(l.behaviors()) + ", sensors=" + std::to_string(l.sensors()) +
               ", rule=" + describe(l.rule()) + ", states_held=" + std::to_string(l.states_held()) +
               ", mode=" + std::to_string(l.mode()) + ", changes=" + std::to_string(l.change_count()) + ")";
      });
}

void bind_checkpoints(py::module_& m) {
  py::register_exception<CheckpointError>(m, "CheckpointError", PyExc_ValueError);
  py::register_exception<FileError>(m, "FileError", PyExc_OSError);
  m.def("save_model", [](const Learner& l, const std::filesystem::path& p) { save_model(l, p.string()); },
        py::arg("learner"), py::arg("path"), "Write a checkpoint atomically (temporary file, fsync, rename).");
  m.def("load_model", [](const std::filesystem::path& p) { return load_model(p.string()); }, py::arg("path"),
        "Read a checkpoint; CheckpointError (a ValueError) if it is truncated, corrupted or of another version.");
}

void bind_measures(py::module_& m) {
  m.def("adaptation_ticks",
        [](const py::handle& choice, long begin, long end, int label) {
          return adaptation_ticks(int_vector(choice, "choice"), begin, end, label);
        },
        py::arg("choice"), py::arg("begin"), py::arg("end"), py::arg("label"),
        "Ticks from the switch at `begin` until choice == label for good within [begin, end); -1: never.");
  m.def("ticks_to_reach",
        [](const py::handle& p, long begin, long end, double level) {
          return ticks_to_reach(float_vector(p, "probability"), begin, end, level);
        },
        py::arg("probability"), py::arg("begin"), py::arg("end"), py::arg("level") = 0.95,
        "Ticks from the switch at `begin` until probability[i] >= level for the first time within [begin, end) "
        "(i - begin + 1); -1: never. probability: float array of shape (T,), e.g. one column of a prior trace.");
  m.def("settle_ticks",
        [](const py::handle& kept, const py::handle& taught, long begin, long end, int label) {
          auto k = py::array_t<bool, py::array::c_style | py::array::forcecast>::ensure(kept);
          if (!k || k.ndim() != 1) throw py::value_error("kept must be a boolean array of shape (n,)");
          Eigen::Array<bool, Eigen::Dynamic, 1> kb = Eigen::Map<const Eigen::Array<bool, Eigen::Dynamic, 1>>(k.data(), k.shape(0));
          return settle_ticks(kb, int_vector(taught, "taught"), begin, end, label);
        },
        py::arg("kept"), py::arg("taught"), py::arg("begin"), py::arg("end"), py::arg("label"),
        "Settling (the end of the thesis' region g): ticks from the switch at `begin` to the last tick in [begin, end) "
        "whose datum of behavior `label` was kept (i - begin + 1); -1: none kept. kept: bool (T,), taught: int (T,) "
        "(the demonstrated behavior per tick, -1: none).");
  m.def("policy_adaptation_ticks",
        [](const py::handle& predicted, const py::handle& intended, const py::handle& alternative, long begin, long end,
           long window, double level) {
          return policy_adaptation_ticks(int_vector(predicted, "predicted"), int_vector(intended, "intended"),
                                         int_vector(alternative, "alternative"), begin, end, window, level);
        },
        py::arg("predicted"), py::arg("intended"), py::arg("alternative"), py::arg("begin"), py::arg("end"),
        py::arg("window") = 20, py::arg("level") = 0.95,
        "Policy adaptation over the informative ticks (intended != alternative): ticks from the switch until a "
        "trailing window of `window` informative ticks agrees at >= level, and every later one does; -1: never.");
  m.def("rapidness", &rapidness, py::arg("switch_interval"), py::arg("adaptation_time"),
        "Rapidness (thesis 3.7): switch_interval / adaptation_time, both in the same unit (seconds or ticks); 0 when "
        "adaptation_time is infinite (never adapted). ValueError unless switch_interval > 0 and adaptation_time > 0.");
}

}  // namespace

void bind_learning(py::module_& m) {
  m.def("confidence", &confidence_py, py::arg("alpha"), py::arg("u"),
        "C_k = P(w_k >= 1 - u) under Dir(alpha), for every k; alpha of shape (m,) or (N, m).");
  m.def("confidence_change", &confidence_change_py, py::arg("alpha"), py::arg("j"), py::arg("u"),
        "The exact change of every C_k when alpha_j -> alpha_j + 1; alpha (m,) with int j, or (N, m) with j int or (N,).");
  bind_rules(m);
  bind_store(m);
  bind_learner_contract(m);
  bind_preference(m);
  bind_policy(m);
  bind_measures(m);
  bind_checkpoints(m);
}

}  // namespace rapidadapt::bindings
