#pragma once
// Keeping rules: which offered data an evidence store keeps (design.md §4.3, §4.7).
//
// SignificanceConfig is the thesis' rule: keep a datum when the change E it makes to the
// Dirichlet degree of confidence is at least theta. The baselines exist to be beaten in the same
// learners and runs: KeepAll (every datum counted, Eq. 3.4/3.5), Window (the last n data) and
// Forgetting (exponentially decayed, fractional counts).
// Every rule also names the estimator that turns its counts into probabilities (design.md §4.9).
#include <string>
#include <variant>

namespace rapidadapt {

// observed: E = |dC_j| for the observed behavior j (Eq. 3.9/3.14 to the letter; with m >= 3 or
//           u < 0.5 it locks a new behavior out once the old one is confident).
// decision: E = max_k |dC_k|, the change of the whole confidence vector (default).
enum class Criterion { observed, decision };
// on_switch ("switch"): keeping a datum of behavior j deletes the oldest datum of another behavior.
// none: nothing is deleted (capacity may still bound the store).
enum class Forget { on_switch, none };
// mean: (1 + n) / (card + sum n), the Dirichlet posterior mean. ml: n / sum n, uniform while empty.
enum class Estimator { mean, ml };

Criterion parse_criterion(const std::string& name);  // throws std::invalid_argument listing choices
Forget parse_forget(const std::string& name);
Estimator parse_estimator(const std::string& name);
std::string to_string(Criterion c);
std::string to_string(Forget f);
std::string to_string(Estimator e);

struct SignificanceConfig {
  double theta = 1e-6;  // keep when E >= theta; 0 < theta < 1
  double u = 0.5;       // integration limit, 0 < u <= 0.5 (0.5: the maximum non-overlapping area)
  Criterion criterion = Criterion::decision;
  // A datum whose behavior is not the unique argmax of the counts is kept whatever its E, so a
  // persistently taught behavior always becomes the argmax (the thesis' rule alone can lock it out).
  bool liveness = true;
  Forget forget = Forget::on_switch;
  int capacity = 0;  // > 0: at most this many data kept (oldest deleted); 0: unbounded
  Estimator estimator = Estimator::mean;
};

struct KeepAll {
  Estimator estimator = Estimator::mean;
};

struct Window {
  int n = 1;  // keep the last n data, n >= 1
  Estimator estimator = Estimator::mean;
};

struct Forgetting {
  double decay = 0.99;  // counts *= decay before each datum is added; 0 < decay <= 1
  Estimator estimator = Estimator::mean;
};

using KeepingRule = std::variant<SignificanceConfig, KeepAll, Window, Forgetting>;

// Throws std::invalid_argument naming the bad field, its value and the allowed range.
void validate(const KeepingRule& rule);
Estimator estimator_of(const KeepingRule& rule);
// A constructor-like description, e.g. "Window(n=20, estimator='mean')".
std::string describe(const KeepingRule& rule);

}  // namespace rapidadapt
