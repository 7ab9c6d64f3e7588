#pragma once
// The preference learner of thesis chapter 3 (DESIGN 4.5): one evidence store over the behavior
// node B; the prior P(B) follows the kept counts.
#include <Eigen/Core>

#include "rapidadapt/learning/evidence_store.hpp"

namespace rapidadapt {

// One row per datum of a sequence fed through observe_sequence(): everything a plot or a
// measure needs, in one call (no per-datum binding overhead for Python).
struct PreferenceTrace {
  Eigen::Array<bool, Eigen::Dynamic, 1> kept, guarded;
  Eigen::VectorXd change;
  Eigen::VectorXi evicted, choice;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> prior;  // (N, m) after each datum
  Eigen::VectorXd stored;  // kept count after each datum
};

class PreferenceLearner {
 public:
  explicit PreferenceLearner(int m, KeepingRule rule = SignificanceConfig{});

  Verdict observe(int b);  // throws std::invalid_argument unless 0 <= b < m
  PreferenceTrace observe_sequence(const Eigen::Ref<const Eigen::VectorXi>& behaviors);

  int behaviors() const { return store_.behaviors(); }
  const Eigen::VectorXd& prior() const { return prior_; }
  const Eigen::VectorXd& counts() const { return store_.counts(); }
  int choice() const;  // argmax prior, lowest index on ties
  const EvidenceStore& store() const { return store_; }
  EvidenceStore& mutable_store() { return store_; }  // for checkpoints; call refresh() after
  void refresh();

 private:
  EvidenceStore store_;
  Eigen::VectorXd prior_;
};

}  // namespace rapidadapt
