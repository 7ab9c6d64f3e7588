#include "rapidadapt/common/input_files.hpp"
#include "rapidadapt/learning/ask.hpp"

#include "learning/rule_json.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <boost/math/special_functions/beta.hpp>
#include <nlohmann/json.hpp>

#include "rapidadapt/learning/learner.hpp"

namespace rapidadapt {
namespace {

constexpr std::size_t kMaxKeys = 4096;  // state keys: the mixed-radix index of a state modulo this

std::string range_error(const char* field, double value, const char* allowed) {
  return std::string("ask.") + field + " = " + std::to_string(value) + " is out of range: " + allowed;
}

}  // namespace

double confidence_of_best(const double* weights, int m, double scale, double offset, double u) {
  int best = 0;
  double total = 0.0;
  for (int j = 0; j < m; ++j) {
    total += offset + scale * weights[j];
    if (weights[j] > weights[best]) best = j;
  }
  const double a = offset + scale * weights[best];
  return boost::math::ibeta(std::max(total - a, 1e-300), a, u);
}

AskGate parse_ask_gate(const std::string& name) {
  if (name == "thesis") return AskGate::thesis;
  if (name == "cba") return AskGate::cba;
  if (name == "thrifty") return AskGate::thrifty;
  if (name == "never") return AskGate::never;
  throw std::invalid_argument("ask gate '" + name + "' is unknown: allowed are 'thesis', 'cba', 'thrifty', 'never'");
}

const char* to_string(AskGate g) {
  switch (g) {
    case AskGate::thesis: return "thesis";
    case AskGate::cba: return "cba";
    case AskGate::thrifty: return "thrifty";
    default: return "never";
  }
}

const char* to_string(AskReason r) {
  switch (r) {
    case AskReason::unfamiliar: return "unfamiliar";
    case AskReason::ambiguous: return "ambiguous";
    case AskReason::contradicted: return "contradicted";
    default: return "none";
  }
}

void AskConfig::validate() const {
  if (!(evidence >= 0 && std::isfinite(evidence))) throw std::invalid_argument(range_error("evidence", evidence, "it must be >= 0"));
  if (!(tau >= 0 && tau <= 1)) throw std::invalid_argument(range_error("tau", tau, "it must be in [0, 1]"));
  if (!(margin >= 0 && margin < 1)) throw std::invalid_argument(range_error("margin", margin, "it must be in [0, 1)"));
  if (contradiction_ticks < 0) throw std::invalid_argument(range_error("contradiction_ticks", contradiction_ticks, "it must be >= 0"));
  if (!(budget >= 0 && budget < 0.5)) throw std::invalid_argument(range_error("budget", budget, "it must be in [0, 0.5)"));
  if (gate == AskGate::thrifty && !(budget > 0)) throw std::invalid_argument("ask.budget must be > 0 for the 'thrifty' gate");
  if (budget_window < 10 || budget_window > 1000000)
    throw std::invalid_argument(range_error("budget_window", budget_window, "it must be in [10, 1e6] ticks"));
  if (!(cba_confidence >= 0 && cba_confidence <= 1))
    throw std::invalid_argument(range_error("cba_confidence", cba_confidence, "it must be in [0, 1]"));
  if (cba_distance < 1) throw std::invalid_argument(range_error("cba_distance", cba_distance, "it must be >= 1"));
}

AskRule::AskRule(AskConfig config, const Learner& learner) : config_(config), cards_(learner.sensor_states()) {
  config_.validate();
  std::size_t keys = 1;
  for (int c : cards_) keys = std::min(kMaxKeys, keys * static_cast<std::size_t>(std::max(1, c)));
  contradicted_at_.assign(keys, -1);
  seen_key_.assign(keys, 0);
  seen_states_.assign(keys * std::max<std::size_t>(1, cards_.size()), 0);
  window_.assign(static_cast<std::size_t>(config_.budget_window), 0.0);
  scratch_.assign(window_.size(), 0.0);
}

std::size_t AskRule::key(const int* states) const {
  std::size_t k = 0;
  for (std::size_t i = 0; i < cards_.size(); ++i) k = (k * static_cast<std::size_t>(cards_[i]) + static_cast<std::size_t>(states[i])) % 1000000007ULL;
  return k % contradicted_at_.size();
}

int AskRule::nearest_distance(const int* states) const {
  if (seen_ == 0) return std::numeric_limits<int>::max();
  const std::size_t n = cards_.size();
  int best = std::numeric_limits<int>::max();
  for (std::size_t r = 0; r < seen_ && best > 0; ++r) {
    int d = 0;
    for (std::size_t i = 0; i < n; ++i) d += seen_states_[r * n + i] != states[i];
    best = std::min(best, d);
  }
  return best;
}

void AskRule::remember_state(const int* states) {
  const std::size_t k = key(states);
  if (seen_key_[k] || seen_ >= seen_key_.size()) return;  // known (or a key collision: counted as known)
  seen_key_[k] = 1;
  const std::size_t n = cards_.size();
  for (std::size_t i = 0; i < n; ++i) seen_states_[seen_ * n + i] = states[i];
  ++seen_;
}

bool AskRule::budget_ask(double doubt) {
  // Half the budget goes to the ticks of highest doubt (the quantile), half to probes: one ask
  // after 2 / budget ticks without any. A doubt that only falls (a store filling up) would
  // otherwise stay below the quantile of its own past for a whole window.
  const double share = config_.budget / 2;
  credit_ = std::min(1.0, credit_ + share);
  window_[window_next_] = doubt;
  window_next_ = (window_next_ + 1) % window_.size();
  window_size_ = std::min(window_size_ + 1, window_.size());
  const std::size_t fill = std::min(window_.size(), std::max<std::size_t>(10, static_cast<std::size_t>(std::ceil(1.0 / config_.budget))));
  if (window_size_ < fill) {
    threshold_ = std::numeric_limits<double>::quiet_NaN();
    return doubt > 1.0 - config_.tau;  // until the window is filled: the fixed threshold
  }
  std::copy_n(window_.begin(), window_size_, scratch_.begin());
  const auto k = static_cast<std::ptrdiff_t>(std::floor((1.0 - share) * static_cast<double>(window_size_ - 1)));
  std::nth_element(scratch_.begin(), scratch_.begin() + k, scratch_.begin() + static_cast<std::ptrdiff_t>(window_size_));
  threshold_ = scratch_[static_cast<std::size_t>(k)];
  return doubt > threshold_ || credit_ >= 1.0;
}

AskDecision AskRule::decide(const Learner& learner, const int* states, const double* belief) {
  ++tick_;
  const int m = learner.behaviors();
  double best = -1.0, second = -1.0;
  for (int b = 0; b < m; ++b) {
    if (belief[b] > best) second = best, best = belief[b];
    else if (belief[b] > second) second = belief[b];
  }
  AskDecision d;
  auto ask = [&](AskReason r) { d.ask = true, d.reason = r; };
  switch (config_.gate) {
    case AskGate::thesis: {
      d.doubt = 1.0 - learner.confidence(states, belief);
      const std::int64_t at = contradicted_at_[key(states)];
      const double evidence = learner.evidence(states);
      informed_ = evidence > 0.0;
      if (evidence < config_.evidence) ask(AskReason::unfamiliar);
      else if (at >= 0 && tick_ - at <= config_.contradiction_ticks) ask(AskReason::contradicted);
      else if (config_.budget > 0 ? budget_ask(d.doubt) : d.doubt > 1.0 - config_.tau) ask(AskReason::ambiguous);
      else if (config_.margin > 0 && best - second < config_.margin) ask(AskReason::ambiguous);
      break;
    }
    case AskGate::cba:
      d.doubt = 1.0 - best;
      if (best < config_.cba_confidence) ask(AskReason::ambiguous);
      else if (nearest_distance(states) >= config_.cba_distance) ask(AskReason::unfamiliar);
      break;
    case AskGate::thrifty:
      d.doubt = 1.0 - best;
      if (budget_ask(d.doubt)) ask(AskReason::ambiguous);
      break;
    case AskGate::never:
      d.doubt = 1.0 - best;
      break;
  }
  if (d.ask) credit_ = 0.0;
  return d;
}

void AskRule::observe(const int* states, int predicted, int datum) {
  if (datum < 0) return;
  if (config_.gate == AskGate::cba) remember_state(states);
  if (predicted >= 0 && datum != predicted && informed_) contradicted_at_[key(states)] = tick_;
}

std::string AskRule::state_json() const {
  using nlohmann::json;
  json contradicted = json::array();
  for (std::size_t k = 0; k < contradicted_at_.size(); ++k)
    if (contradicted_at_[k] >= 0) contradicted.push_back({k, contradicted_at_[k]});
  const std::size_t n = cards_.size();
  json seen = json::array();
  for (std::size_t r = 0; r < seen_; ++r)
    seen.push_back(std::vector<int>(seen_states_.begin() + static_cast<std::ptrdiff_t>(r * n),
                                    seen_states_.begin() + static_cast<std::ptrdiff_t>((r + 1) * n)));
  std::vector<double> window;  // oldest first
  for (std::size_t i = 0; i < window_size_; ++i)
    window.push_back(window_[(window_next_ + window_.size() - window_size_ + i) % window_.size()]);
  const json j = {{"tick", tick_}, {"contradicted", contradicted}, {"seen", seen}, {"window", window},
                  {"credit", credit_}, {"threshold", std::isnan(threshold_) ? json(nullptr) : json(threshold_)}};
  return j.dump();
}

void AskRule::restore_state(const std::string& text) {
  using nlohmann::json;
  if (const std::string deep = json_depth_problem(text); !deep.empty()) throw std::invalid_argument("ask state: " + deep);
  AskRule fresh = *this;
  try {
    const json j = json::parse(text);
    fresh.tick_ = strict_value<std::int64_t>(j.at("tick"), "tick");
    std::fill(fresh.contradicted_at_.begin(), fresh.contradicted_at_.end(), -1);
    for (const json& e : j.at("contradicted")) {
      const auto k = strict_value<std::size_t>(e.at(0), "contradicted[] state");
      if (k >= fresh.contradicted_at_.size()) throw std::invalid_argument("ask state: a state key is out of range");
      fresh.contradicted_at_[k] = strict_value<std::int64_t>(e.at(1), "contradicted[] observation");
    }
    std::fill(fresh.seen_key_.begin(), fresh.seen_key_.end(), 0);
    fresh.seen_ = 0;
    for (const json& s : j.at("seen")) {
      const auto v = strict_vector<int>(s, "seen[]");
      if (v.size() != cards_.size()) throw std::invalid_argument("ask state: a seen state has the wrong number of sensors");
      for (std::size_t i = 0; i < v.size(); ++i)
        if (v[i] < 0 || v[i] >= cards_[i]) throw std::invalid_argument("ask state: a seen state is out of range");
      fresh.remember_state(v.data());
    }
    const auto window = strict_vector<double>(j.at("window"), "window");
    if (window.size() > fresh.window_.size()) throw std::invalid_argument("ask state: the window is longer than budget_window");
    std::copy(window.begin(), window.end(), fresh.window_.begin());
    fresh.window_size_ = window.size();
    fresh.window_next_ = window.size() % fresh.window_.size();
    fresh.credit_ = strict_value<double>(j.at("credit"), "credit");
    fresh.threshold_ =
        j.at("threshold").is_null() ? std::numeric_limits<double>::quiet_NaN() : strict_value<double>(j.at("threshold"), "threshold");
  } catch (const json::exception& e) {  // not JSON, a missing key or a value of the wrong type
    throw std::invalid_argument(std::string("ask state: ") + e.what() +
                                " (expected the object of AskRule::state_json: tick, contradicted, seen, window, credit, threshold)");
  } catch (const std::invalid_argument& e) {  // a field of the wrong kind or out of range
    const std::string what = e.what();
    throw std::invalid_argument(what.rfind("ask state", 0) == 0 ? what : "ask state: " + what);
  }
  *this = std::move(fresh);
}

}  // namespace rapidadapt
