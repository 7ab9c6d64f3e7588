#pragma once
// The state-keyed policy learner (design.md §4.11): one evidence store per visited discretized
// state (the whole sensor vector s, not one proposition s_i), change detection that discounts the
// old policy everywhere, and a nearest-state generalizer over the states of the current policy.
//
// Slots. At most `capacity` states are held, each in a slot reserved at construction: its key (the
// mixed-radix index of s), an EvidenceStore over the m behaviors with the learner's keeping rule,
// its label (the argmax of the store's counts; ties: the newest kept datum's behavior among the
// tied), the last behavior demonstrated there, its epoch and the observation of its last visit.
// An open-addressing table (2^k >= 2 capacity entries, linear probing, backward-shift deletion)
// maps keys to slots. When every slot is used, the least recently visited stale slot is evicted
// (stale: epoch older than the learner's), else the least recently visited one.
//
// observe(s, b): the behavior store over B takes b (the thesis' P(B), for the log). The slot of s
// (found or made) takes b, judged by the keeping rule. A kept datum that contradicts the label of
// a fresh slot holding >= 2 data is a *contradiction*: a deterministic policy never contradicts
// itself in a state, so it is evidence that the policy changed. When `change_states` distinct
// states were contradicted within the last `change_window` observations, a change is declared:
// the epoch advances, every store is cut to its newest datum (so one datum of the new policy flips
// it), and the contradicted states become fresh (their newest datum is the new policy's). A
// stale slot taught again becomes fresh.
//
// posterior(s): a fresh slot answers from its store (the keeping rule's estimator). Otherwise the
// fresh slots nearest to s (distance sum_i |s_i - s'_i|, in states) vote with their labels, and
// Bel = (1 + votes) / (m + all votes). With no fresh slot, a stale slot answers from its store,
// else the belief is uniform. act() is the argmax, the lowest index on ties.
//
// Cost: observe is one table probe and one store offer (plus an O(capacity) scan when the table is
// full or a change is declared); posterior is O(1) at a fresh state and O(capacity * n) elsewhere.
// Nothing is allocated after construction.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "rapidadapt/learning/learner.hpp"

namespace rapidadapt {

struct StateLearnerConfig {
  int capacity = 1024;       // states held at most, >= 1
  int change_states = 2;     // distinct contradicted states that declare a change, >= 1
  int change_window = 200;   // ... within this many observations (200 = 10 s at 20 Hz), >= 1
  void validate() const;     // throws std::invalid_argument naming the field
};

class StateLearner final : public Learner {
 public:
  // m >= 2 behaviors; sensor_states[i] >= 2 (at least one sensor; the product of all must stay
  // below 2^62 so that a state fits its key).
  StateLearner(int m, std::vector<int> sensor_states, KeepingRule rule = SignificanceConfig{},
               StateLearnerConfig config = {});
  static StateLearner from_checkpoint_payload(const std::string& payload);

  std::string type_name() const override { return "StateLearner"; }
  int behaviors() const override { return prior_store_.behaviors(); }
  const std::vector<int>& sensor_states() const override { return sensor_states_; }
  const KeepingRule& rule() const override { return prior_store_.rule(); }
  const StateLearnerConfig& config() const { return config_; }

  const LearnerVerdict& observe(const int* states, int b) override;
  const Eigen::VectorXd& prior() const override { return prior_; }
  void posterior(const int* states, double* out) const override;
  int act(const int* states) const override;
  double stored() const override { return stored_; }

  // Introspection (tests, reports).
  std::int64_t key(const int* states) const;  // validates the states
  int states_held() const { return used_; }   // slots in use
  int fresh_states() const;                   // slots of the current epoch
  std::uint32_t epoch() const { return epoch_; }
  std::int64_t observations() const { return tick_; }
  // Observations (1-based counts) at which a change was declared, the newest last; at most the
  // last 64 are kept.
  std::vector<std::int64_t> changes() const;
  std::int64_t change_count() const { return change_count_; }
  // The label the learner holds for s (-1 if s has no slot) and whether it is fresh.
  int label(const int* states) const;
  bool is_fresh(const int* states) const;
  // How posterior(s) answers: 0 fresh slot, 1 generalizer, 2 stale slot, 3 uniform.
  int source(const int* states) const;

  std::string checkpoint_payload() const override;
  std::unique_ptr<Learner> clone() const override { return std::make_unique<StateLearner>(*this); }

 private:
  static constexpr int kEmpty = -1;
  std::int64_t key_unchecked(const int* states) const;
  int find(std::int64_t key) const;  // slot or -1
  void table_insert(std::int64_t key, int slot);
  void table_erase(std::int64_t key);
  int take_slot(std::int64_t key);  // a slot for a new key (evicts when full)
  int compute_label(int slot) const;
  void declare_change();
  void store_belief(int slot, double* out) const;
  void generalize(const int* states, double* out, bool& any) const;
  void decode(std::int64_t key, int* out) const;
  void recount_stored();

  std::vector<int> sensor_states_;
  std::vector<std::int64_t> radix_;  // radix_[i] = prod_{j > i} sensor_states_[j]
  StateLearnerConfig config_;
  EvidenceStore prior_store_;
  Eigen::VectorXd prior_;
  // slots
  std::vector<std::int64_t> keys_;
  std::vector<EvidenceStore> stores_;
  std::vector<int> labels_, newest_;
  std::vector<std::uint32_t> epochs_;
  std::vector<std::int64_t> last_;
  std::vector<int> slot_states_;  // capacity x n decoded states, for the generalizer
  int used_ = 0;
  // key -> slot table
  std::vector<std::int64_t> table_keys_;
  std::vector<int> table_slots_;
  std::size_t mask_ = 0;
  // change detection: the last change_states contradictions at distinct states
  std::vector<std::int64_t> ring_keys_, ring_ticks_;
  int ring_size_ = 0;
  std::uint32_t epoch_ = 0;
  std::int64_t tick_ = 0;
  std::vector<std::int64_t> changes_;  // ring of the last 64 change ticks
  std::int64_t change_count_ = 0;
  double stored_ = 0.0;
  mutable Eigen::VectorXd votes_;   // scratch for the generalizer
  mutable Eigen::VectorXd belief_;  // scratch for act()
  LearnerVerdict verdict_;
};

}  // namespace rapidadapt
