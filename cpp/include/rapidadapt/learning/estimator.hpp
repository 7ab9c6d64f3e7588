#pragma once
// Counts to a probability distribution (design.md §4.9).
#include <Eigen/Core>

#include "rapidadapt/learning/keeping_rule.hpp"

namespace rapidadapt {

// mean: (1 + n_k) / (K + sum n); ml: n_k / sum n, uniform while sum n == 0. Allocation-free.
template <class Counts, class Out>
void estimate_distribution(const Counts& counts, Estimator estimator, Out&& out) {
  const double total = counts.sum();
  const double K = static_cast<double>(counts.size());
  if (estimator == Estimator::mean) {
    out = (counts.array() + 1.0) / (K + total);
  } else if (total > 0.0) {
    out = counts.array() / total;
  } else {
    out.setConstant(1.0 / K);
  }
}

}  // namespace rapidadapt
