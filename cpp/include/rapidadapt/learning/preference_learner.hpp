#pragma once
// The preference learner of thesis chapter 3 (design.md §4.5): one evidence store over the behavior
// node B; the prior P(B) follows the kept counts. It has no sensor model: through the learner
// contract (learner.hpp) it ignores the states, its posterior is the prior and it acts on argmax P(B).
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "rapidadapt/learning/learner.hpp"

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

class PreferenceLearner final : public Learner {
 public:
  explicit PreferenceLearner(int m, KeepingRule rule = SignificanceConfig{});
  // From checkpoint_payload(); throws std::invalid_argument or nlohmann::json::exception.
  static PreferenceLearner from_checkpoint_payload(const std::string& payload);

  Verdict observe(int b);  // throws std::invalid_argument unless 0 <= b < m
  PreferenceTrace observe_sequence(const Eigen::Ref<const Eigen::VectorXi>& behaviors);

  const Eigen::VectorXd& counts() const { return store_.counts(); }
  int choice() const;  // argmax prior, lowest index on ties
  const EvidenceStore& store() const { return store_; }
  EvidenceStore& mutable_store() { return store_; }  // for checkpoints; call refresh() after
  void refresh();

  // The learner contract.
  std::string type_name() const override { return "PreferenceLearner"; }
  int behaviors() const override { return store_.behaviors(); }
  const std::vector<int>& sensor_states() const override { return no_sensors_; }
  const KeepingRule& rule() const override { return store_.rule(); }
  const LearnerVerdict& observe(const int* states, int b) override;  // states ignored (may be null)
  const Eigen::VectorXd& prior() const override { return prior_; }
  void posterior(const int* states, double* out) const override;     // = prior()
  int act(const int* /*states*/) const override { return choice(); }
  double stored() const override { return store_.total(); }
  // Asking (§4.12): the store's kept data, and the degree of confidence C_k (§4.1) of the chosen
  // behavior k at alpha = 1 + counts (u from the rule; 0.5 for the baselines).
  double evidence(const int* /*states*/) const override { return store_.total(); }
  double confidence(const int* states, const double* belief) const override;
  std::string checkpoint_payload() const override;
  std::unique_ptr<Learner> clone() const override { return std::make_unique<PreferenceLearner>(*this); }

 private:
  EvidenceStore store_;
  Eigen::VectorXd prior_;
  std::vector<int> no_sensors_;
  LearnerVerdict verdict_;
};

}  // namespace rapidadapt
