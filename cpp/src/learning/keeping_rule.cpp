#include "rapidadapt/learning/keeping_rule.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace rapidadapt {
namespace {

[[noreturn]] void unknown(const std::string& what, const std::string& name, const char* allowed) {
  throw std::invalid_argument(what + " '" + name + "' is unknown: allowed are " + allowed);
}

std::string number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
template <class... F>
Overloaded(F...) -> Overloaded<F...>;

}  // namespace

Criterion parse_criterion(const std::string& name) {
  if (name == "observed") return Criterion::observed;
  if (name == "decision") return Criterion::decision;
  unknown("criterion", name, "'observed', 'decision'");
}

Forget parse_forget(const std::string& name) {
  if (name == "switch") return Forget::on_switch;
  if (name == "none") return Forget::none;
  unknown("forget", name, "'switch', 'none'");
}

Estimator parse_estimator(const std::string& name) {
  if (name == "mean") return Estimator::mean;
  if (name == "ml") return Estimator::ml;
  unknown("estimator", name, "'mean', 'ml'");
}

std::string to_string(Criterion c) { return c == Criterion::observed ? "observed" : "decision"; }
std::string to_string(Forget f) { return f == Forget::on_switch ? "switch" : "none"; }
std::string to_string(Estimator e) { return e == Estimator::mean ? "mean" : "ml"; }

void validate(const KeepingRule& rule) {
  std::visit(Overloaded{
                 [](const SignificanceConfig& c) {
                   if (!(c.theta > 0.0 && c.theta < 1.0)) {
                     throw std::invalid_argument("theta = " + number(c.theta) +
                                                 " is out of range: theta must satisfy 0 < theta < 1");
                   }
                   if (!(c.u > 0.0 && c.u <= 0.5)) {
                     throw std::invalid_argument("u = " + number(c.u) +
                                                 " is out of range: u must satisfy 0 < u <= 0.5");
                   }
                   if (c.capacity < 0) {
                     throw std::invalid_argument("capacity = " + std::to_string(c.capacity) +
                                                 " is out of range: capacity must be >= 0 (0: unbounded)");
                   }
                 },
                 [](const KeepAll&) {},
                 [](const Window& w) {
                   if (w.n < 1) {
                     throw std::invalid_argument("Window n = " + std::to_string(w.n) +
                                                 " is out of range: n must be >= 1");
                   }
                 },
                 [](const Forgetting& f) {
                   if (!(f.decay > 0.0 && f.decay <= 1.0)) {
                     throw std::invalid_argument("Forgetting decay = " + number(f.decay) +
                                                 " is out of range: decay must satisfy 0 < decay <= 1");
                   }
                 },
             },
             rule);
}

Estimator estimator_of(const KeepingRule& rule) {
  return std::visit([](const auto& r) { return r.estimator; }, rule);
}

std::string describe(const KeepingRule& rule) {
  std::ostringstream s;
  std::visit(Overloaded{
                 [&](const SignificanceConfig& c) {
                   s << "SignificanceConfig(theta=" << c.theta << ", u=" << c.u << ", criterion='"
                     << to_string(c.criterion) << "', liveness=" << (c.liveness ? "True" : "False")
                     << ", forget='" << to_string(c.forget) << "', capacity=" << c.capacity;
                 },
                 [&](const KeepAll&) { s << "KeepAll("; },
                 [&](const Window& w) { s << "Window(n=" << w.n; },
                 [&](const Forgetting& f) { s << "Forgetting(decay=" << f.decay; },
             },
             rule);
  const bool first = std::holds_alternative<KeepAll>(rule);
  s << (first ? "" : ", ") << "estimator='" << to_string(estimator_of(rule)) << "')";
  return s.str();
}

}  // namespace rapidadapt
