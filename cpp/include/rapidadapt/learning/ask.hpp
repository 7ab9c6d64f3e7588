#pragma once
// Asking (design.md §4.12, thesis 5.3.1): before it acts, the robot decides whether to ask the
// user for a demonstration, and says why. An AskRule reads a learner only through the learner
// contract (learner.hpp): posterior(s), and the two asking queries evidence(s) and
// confidence(s, Bel), so any learner that implements the contract can be asked about.
//
// Gates (AskConfig::gate):
//  thesis   ours. unfamiliar: the least-informed store a datum in s would go to holds less than
//           `evidence` kept data (Dirichlet mass); ambiguous: the degree of confidence (§4.1) of
//           the best behavior is below `tau`, or the two best posteriors are within `margin`;
//           contradicted: the user's datum differed from the robot's choice in this state within
//           the last `contradiction_ticks` ticks, where that choice was informed (the learner
//           held data for the state: a generalizer's guess is no evidence of a change of mind). With budget > 0 (budget mode) tau is not fixed:
//           it is set online, ThriftyDAgger-like, as the quantile of the doubt 1 - confidence over
//           the last `budget_window` ticks that no other reason asked for: half the budget asks
//           above its (1 - budget/2)-quantile, half as probes (one ask after 2/budget ticks
//           without any), so a stable period asks at about `budget`.
//  cba      Chernova & Veloso's Confidence-Based Autonomy: ask when max Bel < cba_confidence or
//           when no demonstrated state lies within Hamming distance < cba_distance of s.
//  thrifty  ThriftyDAgger's novelty gate: ask when the doubt 1 - max Bel exceeds its online
//           quantile, with the same window, split and probes (no risk term: no task critic here).
//  never    never asks (the rule only logs its scores).
// decide() and observe() allocate nothing: every table is sized at construction.
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace rapidadapt {

class Learner;

// The degree of confidence C_k = I_u(alpha_0 - alpha_k, alpha_k) (§4.1) of the behavior k with the
// largest weight (lowest index on ties), for alpha_j = offset + scale * weights[j], j < m.
// Allocation-free; for the learners' confidence() (learner.hpp). Preconditions: alpha_j > 0.
double confidence_of_best(const double* weights, int m, double scale, double offset, double u);

enum class AskGate { thesis, cba, thrifty, never };
AskGate parse_ask_gate(const std::string& name);  // "thesis" | "cba" | "thrifty" | "never"
const char* to_string(AskGate g);

// Logged as the tick log's ask_reason column (its integer value).
enum class AskReason : int { none = 0, unfamiliar = 1, ambiguous = 2, contradicted = 3 };
const char* to_string(AskReason r);

struct AskConfig {
  AskGate gate = AskGate::thesis;
  double evidence = 3.0;         // thesis: unfamiliar below this kept mass (>= 0)
  double tau = 0.95;             // thesis: ambiguous below this degree of confidence, in [0, 1]
  double margin = 0.0;           // thesis: ambiguous when the two best posteriors are within it, in [0, 1)
  int contradiction_ticks = 40;  // thesis: ticks a contradiction keeps asking in its state (>= 0)
  double budget = 0.01;          // thesis, thrifty: target ask rate in [0, 0.5); 0: fixed tau (thesis only)
  int budget_window = 1000;      // ticks the quantile is taken over (>= 10)
  double cba_confidence = 0.8;   // cba: ask below this max Bel, in [0, 1]
  int cba_distance = 1;          // cba: ask when the nearest demonstrated state is this far or more (>= 1)
  void validate() const;         // throws std::invalid_argument naming the field and its range
};

struct AskDecision {
  bool ask = false;
  AskReason reason = AskReason::none;
  double doubt = std::numeric_limits<double>::quiet_NaN();  // the gate's score, 1 - confidence
};

class AskRule {
 public:
  // Sized for `learner`'s sensors (its sensor_states()); the learner itself is not kept.
  AskRule(AskConfig config, const Learner& learner);

  // Before acting in `states`: belief is the learner's posterior(states) (behaviors() entries).
  AskDecision decide(const Learner& learner, const int* states, const double* belief);
  // After the tick: the user gave `datum` (-1: none) where the robot would have chosen `predicted`.
  void observe(const int* states, int predicted, int datum);

  const AskConfig& config() const { return config_; }
  std::int64_t ticks() const { return tick_; }
  // The doubt above which the budget mode asks now (NaN until the window holds enough ticks).
  double doubt_threshold() const { return threshold_; }

  // Everything decide() and observe() depend on, as JSON (run checkpoints), and back. A text that
  // is not such an object (not JSON, a key missing, a value out of range) is std::invalid_argument
  // naming what is wrong, and the rule is left as it was.
  std::string state_json() const;
  void restore_state(const std::string& json);

 private:
  std::size_t key(const int* states) const;
  int nearest_distance(const int* states) const;
  void remember_state(const int* states);
  bool budget_ask(double doubt);

  AskConfig config_;
  std::vector<int> cards_;
  std::int64_t tick_ = 0;
  // contradicted: last contradiction tick per state key (a state's mixed-radix index modulo the table)
  std::vector<std::int64_t> contradicted_at_;
  // Whether this tick's choice was informed (thesis gate: evidence(s) > 0), set by decide() for
  // observe(): only an informed choice the user contradicts is evidence of a change of mind.
  bool informed_ = true;
  // cba: the distinct demonstrated states (flat, sensors per row), and which keys are among them
  std::vector<int> seen_states_;
  std::vector<unsigned char> seen_key_;
  std::size_t seen_ = 0;
  // budget mode: a ring of recent doubts, a scratch copy for the quantile, the credit for ties
  std::vector<double> window_, scratch_;
  std::size_t window_size_ = 0, window_next_ = 0;
  double credit_ = 0.0, threshold_ = std::numeric_limits<double>::quiet_NaN();
};

}  // namespace rapidadapt
