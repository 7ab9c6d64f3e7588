#pragma once
// The policy learner of thesis chapter 4 (design.md §4.6): the behavior store of the preference
// learner for the prior P(B), plus one evidence store per sensor proposition (sensor i, state d)
// over behaviors. Observing (s, b) offers b to the store (i, s_i) of every sensor, each judged on
// its own; CPT_i[b, d] = P(S_i = d | B = b) follows the kept counts n_{i,d,b}.
// The posterior is Bel(B) = beta pi(B) prod_i lambda_i(B), lambda_i(B) = CPT_i lambda(s_i)
// (Eq. 3.2/3.3). observe() and posterior() allocate nothing.
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "rapidadapt/learning/learner.hpp"

namespace rapidadapt {

class BeliefNetwork;

using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using RowMatrixXi = Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using RowMatrixXb = Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// prior: the behavior store's verdict; sensors[i]: the verdict of the store (i, s_i).
using PolicyVerdict = LearnerVerdict;

struct PolicyTrace {
  Eigen::Array<bool, Eigen::Dynamic, 1> prior_kept;
  Eigen::VectorXd prior_change;
  RowMatrixXb kept;        // (N, n_sensors)
  RowMatrixXd change;      // (N, n_sensors)
  RowMatrixXi evicted;     // (N, n_sensors), -1 for none
  RowMatrixXd posterior;   // (N, m): Bel(B | s) after each datum
  Eigen::VectorXd stored;  // all kept data (prior store + proposition stores) after each datum
};

class PolicyLearner final : public Learner {
 public:
  // m >= 2 behaviors; sensor_states[i] >= 2 states of sensor i (at least one sensor).
  PolicyLearner(int m, std::vector<int> sensor_states, KeepingRule rule = SignificanceConfig{});
  // From checkpoint_payload(); throws std::invalid_argument or nlohmann::json::exception.
  static PolicyLearner from_checkpoint_payload(const std::string& payload);

  // states: one state per sensor. Throws std::invalid_argument on a bad state or behavior.
  const PolicyVerdict& observe(const int* states, int b) override;
  PolicyTrace observe_sequence(const Eigen::Ref<const RowMatrixXi>& states,
                               const Eigen::Ref<const Eigen::VectorXi>& behaviors);

  std::string type_name() const override { return "PolicyLearner"; }
  int behaviors() const override { return prior_store_.behaviors(); }
  const std::vector<int>& sensor_states() const override { return sensor_states_; }
  const KeepingRule& rule() const override { return prior_store_.rule(); }

  const Eigen::VectorXd& prior() const override { return prior_; }
  const RowMatrixXd& cpt(int i) const;  // (m, sensor_states[i]); rows sum to one
  const EvidenceStore& prior_store() const { return prior_store_; }
  const EvidenceStore& store(int i, int d) const;
  EvidenceStore& mutable_prior_store() { return prior_store_; }  // for checkpoints; refresh() after
  EvidenceStore& mutable_store(int i, int d);
  void refresh();
  double stored() const override;  // kept data over all stores
  // Asking (§4.12): evidence(s) = the fewest data kept by a store (i, s_i) that s touches;
  // confidence(s, Bel) = C_k (§4.1) of the best behavior k of a Dirichlet with mean Bel(B | s)
  // and mass evidence(s): alpha = 1 + Bel * evidence(s). Little evidence or a flat Bel: low.
  double evidence(const int* states) const override;
  double confidence(const int* states, const double* belief) const override;

  // Bel(B | hard evidence s) into out (m entries). Validates the states.
  void posterior(const int* states, double* out) const override;
  // Bel(B | soft evidence): lambdas[i] is the likelihood vector over sensor i's states.
  Eigen::VectorXd posterior_soft(const std::vector<Eigen::VectorXd>& lambdas) const;
  RowMatrixXd posterior_batch(const Eigen::Ref<const RowMatrixXi>& states) const;
  int act(const int* states) const override;  // argmax Bel, lowest index on ties
  // The behavior network B -> S1..Sn with the current prior and CPTs, for the general engine
  // (names "B", "S1".."Sn"); its beliefs equal posterior() to rounding.
  BeliefNetwork to_network() const;

  std::string checkpoint_payload() const override;
  std::unique_ptr<Learner> clone() const override { return std::make_unique<PolicyLearner>(*this); }

 private:
  int store_index(int i, int d) const { return offsets_[static_cast<std::size_t>(i)] + d; }
  void refresh_cpt(int i);
  void posterior_unchecked(const int* states, double* out) const;

  std::vector<int> sensor_states_;
  std::vector<int> offsets_;
  EvidenceStore prior_store_;
  std::vector<EvidenceStore> stores_;
  Eigen::VectorXd prior_;
  std::vector<RowMatrixXd> cpts_;
  PolicyVerdict verdict_;
};

}  // namespace rapidadapt
