#include "rapidadapt/learning/measures.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace rapidadapt {
namespace {

void check_period(long begin, long end, Eigen::Index size) {
  if (begin < 0 || end > size || begin >= end) {
    throw std::invalid_argument("teaching period [" + std::to_string(begin) + ", " + std::to_string(end) +
                                ") is not allowed: it must satisfy 0 <= begin < end <= " + std::to_string(size));
  }
}

}  // namespace

int unique_argmax(const Eigen::Ref<const Eigen::VectorXd>& values) {
  if (values.size() == 0) throw std::invalid_argument("unique_argmax needs at least one value");
  Eigen::Index best;
  const double top = values.maxCoeff(&best);
  return (values.array() == top).count() > 1 ? -1 : static_cast<int>(best);
}

long adaptation_ticks(const Eigen::Ref<const Eigen::VectorXi>& choice, long begin, long end, int label) {
  check_period(begin, end, choice.size());
  long first = end;  // walking back from the end: where the final run of `label` starts
  while (first > begin && choice[first - 1] == label) --first;
  return first == end ? -1 : first - begin + 1;
}

long ticks_to_reach(const Eigen::Ref<const Eigen::VectorXd>& probability, long begin, long end, double level) {
  check_period(begin, end, probability.size());
  for (long i = begin; i < end; ++i) {
    if (probability[i] >= level) return i - begin + 1;
  }
  return -1;
}

long settle_ticks(const Eigen::Ref<const Eigen::Array<bool, Eigen::Dynamic, 1>>& kept,
                  const Eigen::Ref<const Eigen::VectorXi>& taught, long begin, long end, int label) {
  if (kept.size() != taught.size()) {
    throw std::invalid_argument("kept and taught must have the same length; got " + std::to_string(kept.size()) +
                                " and " + std::to_string(taught.size()));
  }
  check_period(begin, end, kept.size());
  for (long i = end - 1; i >= begin; --i) {
    if (kept[i] && taught[i] == label) return i - begin + 1;
  }
  return -1;
}

long policy_adaptation_ticks(const Eigen::Ref<const Eigen::VectorXi>& predicted,
                             const Eigen::Ref<const Eigen::VectorXi>& intended,
                             const Eigen::Ref<const Eigen::VectorXi>& alternative, long begin, long end, long window,
                             double level) {
  if (predicted.size() != intended.size() || alternative.size() != intended.size()) {
    throw std::invalid_argument("predicted, intended and alternative must have the same length");
  }
  check_period(begin, end, predicted.size());
  if (window < 1) throw std::invalid_argument("window must be >= 1 tick");
  if (!(level > 0.0 && level <= 1.0)) throw std::invalid_argument("level must be in (0, 1]");
  std::vector<long> informative;
  for (long i = begin; i < end; ++i) {
    if (intended[i] >= 0 && intended[i] != alternative[i]) informative.push_back(i);
  }
  const auto n = static_cast<long>(informative.size());
  long adapted_from = -1;  // index into `informative` where the final run of good windows starts
  for (long last = n - 1; last >= 0; --last) {
    const long first = std::max(0L, last - window + 1);
    long agree = 0;
    for (long k = first; k <= last; ++k) agree += predicted[informative[k]] == intended[informative[k]];
    if (static_cast<double>(agree) < level * static_cast<double>(last - first + 1)) break;
    adapted_from = first;
  }
  return adapted_from < 0 ? -1 : informative[adapted_from] - begin + 1;
}

double rapidness(double switch_interval, double adaptation_time) {
  if (!(switch_interval > 0.0) || std::isnan(adaptation_time) || adaptation_time <= 0.0) {
    throw std::invalid_argument("rapidness needs switch_interval > 0 and adaptation_time > 0 (or inf)");
  }
  return std::isinf(adaptation_time) ? 0.0 : switch_interval / adaptation_time;
}

}  // namespace rapidadapt
