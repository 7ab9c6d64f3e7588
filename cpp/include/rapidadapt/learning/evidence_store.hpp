#pragma once
// The thesis' "secondary database" (design.md §4.4): one store per Dirichlet over m behaviors.
//
// Each offered datum (a behavior index j) is judged by the store's keeping rule. Kept data are held
// in arrival order with their counts; with SignificanceConfig and forget = "switch", keeping a datum
// of behavior j deletes the oldest kept datum of another behavior, so the stored count stays bounded
// by a constant of (theta, u, m) and a new behavior takes over in a fixed number of data however
// long the old one was taught. After construction, offer() allocates nothing (the data buffer is
// reserved up front; only forget = "none" without a capacity can grow it).
#include <cstdint>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "rapidadapt/learning/keeping_rule.hpp"

namespace rapidadapt {

struct Datum {
  int behavior = 0;
  std::int64_t offer = 0;  // index of the offer that brought it (0-based, per store)
};

struct Verdict {
  bool kept = false;
  // E, the size of the change of confidence (the significance rule's measure; NaN for baselines,
  // which do not evaluate it).
  double change = std::numeric_limits<double>::quiet_NaN();
  int evicted = -1;      // behavior of the datum deleted to make room, or -1
  bool guarded = false;  // kept by the liveness guard although E < theta
};

class EvidenceStore {
 public:
  // m >= 2 behaviors; throws std::invalid_argument on a bad m or rule.
  EvidenceStore(int m, KeepingRule rule);
  // Copies keep the reserved data buffer (a plain vector copy would drop it, and the copy's
  // first kept data would then allocate inside a control tick).
  EvidenceStore(const EvidenceStore& other);
  EvidenceStore& operator=(const EvidenceStore& other);
  EvidenceStore(EvidenceStore&&) noexcept = default;
  EvidenceStore& operator=(EvidenceStore&&) noexcept = default;

  Verdict offer(int j);  // throws std::invalid_argument unless 0 <= j < m

  int behaviors() const { return static_cast<int>(counts_.size()); }
  const KeepingRule& rule() const { return rule_; }
  // Kept count per behavior (fractional under Forgetting).
  const Eigen::VectorXd& counts() const { return counts_; }
  double total() const { return counts_.sum(); }
  // Kept data in arrival order; empty for KeepAll and Forgetting, which keep counts only.
  const std::vector<Datum>& data() const { return data_; }
  std::int64_t offers() const { return offers_; }

  // Replaces the contents (for checkpoints). Validates that data and counts agree with the rule.
  void restore(std::vector<Datum> data, const Eigen::VectorXd& counts, std::int64_t offers);
  void clear();

 private:
  Verdict offer_significance(const SignificanceConfig& rule, int j);
  Verdict offer_window(const Window& rule, int j);
  Verdict offer_forgetting(const Forgetting& rule, int j);
  bool is_unique_argmax(int j) const;
  void keep(int j);
  int evict_at(std::size_t index);

  KeepingRule rule_;
  Eigen::VectorXd counts_;
  std::vector<Datum> data_;
  std::int64_t offers_ = 0;
  Eigen::VectorXd alpha_;   // scratch: 1 + counts
  Eigen::VectorXd change_;  // scratch: dC for every behavior
};

}  // namespace rapidadapt
