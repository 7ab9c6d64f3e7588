#include "rapidadapt/learning/learner.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace rapidadapt {

void Learner::check_states(const int* states) const {
  const std::vector<int>& cards = sensor_states();
  if (cards.empty()) return;
  if (states == nullptr) throw std::invalid_argument("states is null; the learner needs one state per sensor");
  for (std::size_t i = 0; i < cards.size(); ++i) {
    if (states[i] < 0 || states[i] >= cards[i]) {
      throw std::invalid_argument("state of sensor " + std::to_string(i) + " = " + std::to_string(states[i]) +
                                  " is out of range: it must be in [0, " + std::to_string(cards[i]) + ")");
    }
  }
}

double Learner::confidence(const int* /*states*/, const double* belief) const {
  double best = 0.0;
  for (int b = 0; b < behaviors(); ++b) best = std::max(best, belief[b]);
  return best;
}

}  // namespace rapidadapt
