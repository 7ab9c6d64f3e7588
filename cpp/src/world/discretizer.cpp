#include "rapidadapt/world/discretizer.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace rapidadapt {
namespace {

void check(const std::vector<double>& t, const std::string& which) {
  if (t.empty()) throw std::invalid_argument("Discretizer: " + which + " has no thresholds; give at least one (e.g. [1.0])");
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (!std::isfinite(t[i]) || !(t[i] > 0))
      throw std::invalid_argument("Discretizer: " + which + " threshold " + std::to_string(i) + " is " +
                                  std::to_string(t[i]) + "; thresholds must be finite and > 0 (metres)");
    if (i > 0 && !(t[i] > t[i - 1]))
      throw std::invalid_argument("Discretizer: " + which + " thresholds must be strictly increasing; " +
                                  std::to_string(t[i]) + " follows " + std::to_string(t[i - 1]));
  }
}

}  // namespace

Discretizer::Discretizer(std::vector<double> thresholds) : per_sensor_{std::move(thresholds)} {
  check(per_sensor_[0], "the shared list");
}

Discretizer::Discretizer(std::vector<std::vector<double>> per_sensor) : per_sensor_(std::move(per_sensor)) {
  if (per_sensor_.empty()) throw std::invalid_argument("Discretizer: give one threshold list per sensor (got none)");
  for (std::size_t i = 0; i < per_sensor_.size(); ++i) check(per_sensor_[i], "sensor " + std::to_string(i));
}

const std::vector<double>& Discretizer::thresholds(std::size_t sensor) const {
  if (shared()) return per_sensor_[0];
  if (sensor >= per_sensor_.size())
    throw std::out_of_range("Discretizer: sensor " + std::to_string(sensor) + " out of range; it has " +
                            std::to_string(per_sensor_.size()) + " sensors");
  return per_sensor_[sensor];
}

int Discretizer::state(std::size_t sensor, double range) const {
  const auto& t = shared() ? per_sensor_[0] : per_sensor_[sensor];
  int s = 0;
  while (s < static_cast<int>(t.size()) && range >= t[s]) ++s;
  return s;
}

void Discretizer::states(const double* ranges, int* out, std::size_t n) const {
  for (std::size_t i = 0; i < n; ++i) out[i] = state(i, ranges[i]);
}

std::vector<int> Discretizer::states(const std::vector<double>& ranges) const {
  if (!shared() && ranges.size() != per_sensor_.size())
    throw std::invalid_argument("Discretizer: got " + std::to_string(ranges.size()) + " ranges; this discretizer has " +
                                std::to_string(per_sensor_.size()) + " sensors");
  std::vector<int> out(ranges.size());
  states(ranges.data(), out.data(), ranges.size());
  return out;
}

int Discretizer::cardinality(std::size_t sensor) const { return static_cast<int>(thresholds(sensor).size()) + 1; }

std::vector<int> Discretizer::cardinalities(std::size_t n_sensors) const {
  std::vector<int> out(n_sensors);
  for (std::size_t i = 0; i < n_sensors; ++i) out[i] = cardinality(i);
  return out;
}

}  // namespace rapidadapt
