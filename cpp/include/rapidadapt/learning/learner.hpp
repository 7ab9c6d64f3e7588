#pragma once
// The learner contract (design.md §4.10): what the control loop, runs, checkpoints and the
// bindings need of a learner, and all they use. PreferenceLearner (thesis ch. 3) and
// PolicyLearner (thesis ch. 4) implement it; so can any user type (and, from Python, any object
// with behaviors / observe / posterior / act, through an adapter in the bindings).
//
// A learner maps the discretized sensor state s (one state per sensor, sensor_states()[i] states
// for sensor i) to a belief over m behaviors and learns from demonstrations (s, b):
//   observe(s, b)    offers one demonstration; returns the verdict of every store it touched
//                    (kept or discarded, E), for the tick log. A learner without a sensor model
//                    (sensor_states() empty) ignores s, which may then be null.
//   posterior(s)     Bel(B | s), m entries that sum to one.
//   act(s)           argmax Bel(B | s), the lowest index on ties.
//   prior()          P(B), m entries.
// In a control tick (observe, posterior, act) nothing is allocated and no I/O is done. States and
// behaviors are validated (std::invalid_argument naming the value and the allowed range) before
// anything changes, so a rejected call leaves the learner as it was.
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "rapidadapt/learning/evidence_store.hpp"

namespace rapidadapt {

// What one observe() did, for the log: the verdict of the store over B (the prior) and of one
// store per sensor (empty for a learner without a sensor model). A learner whose stores are not
// per sensor reports, for sensor i, the verdict of the store that took the datum for s_i.
struct LearnerVerdict {
  Verdict prior;
  std::vector<Verdict> sensors;
};

class Learner {
 public:
  virtual ~Learner() = default;

  // The learner's type as named in checkpoints, e.g. "PolicyLearner" (a scenario file names it
  // by kind: "policy").
  virtual std::string type_name() const = 0;
  virtual int behaviors() const = 0;
  // States per sensor; empty when the learner has no sensor model (a preference learner).
  virtual const std::vector<int>& sensor_states() const = 0;
  int sensors() const { return static_cast<int>(sensor_states().size()); }
  virtual const KeepingRule& rule() const = 0;

  virtual const LearnerVerdict& observe(const int* states, int b) = 0;
  virtual const Eigen::VectorXd& prior() const = 0;
  virtual void posterior(const int* states, double* out) const = 0;  // out: m entries
  virtual int act(const int* states) const = 0;
  // Data kept by all of the learner's stores (the size of what it remembers).
  virtual double stored() const = 0;

  // Throws std::invalid_argument unless states holds one valid state per sensor.
  void check_states(const int* states) const;

  // Asking (design.md §4.12, learning/ask.hpp): what an AskRule reads of a learner, per state.
  // Neither may allocate. Both have defaults, so a learner that knows nothing better still works.
  // evidence(s): the kept evidence (Dirichlet mass, data) of the least-informed store that a datum
  //   in s would go to. Default: stored().
  virtual double evidence(const int* /*states*/) const { return stored(); }
  // confidence(s, belief): the degree of confidence (§4.1) of the behavior the learner would choose
  //   in s, in [0, 1]; belief is posterior(s). Default: the largest entry of belief.
  virtual double confidence(const int* states, const double* belief) const;

  // The learner's full state as a JSON document (configuration and every store's contents), from
  // which restore_learner() (loop/checkpoint.hpp) rebuilds an equal learner.
  virtual std::string checkpoint_payload() const = 0;
  virtual std::unique_ptr<Learner> clone() const = 0;
};

}  // namespace rapidadapt
