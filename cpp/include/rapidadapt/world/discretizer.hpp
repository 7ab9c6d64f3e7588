#pragma once
// Maps ranges to sensor states by thresholds: state = the number of thresholds t with range >= t.
// With the default single threshold 1.0 m (thesis 3.5.4): state 0 = near (< 1 m), 1 = far.
#include <cstddef>
#include <vector>

namespace rapidadapt {

class Discretizer {
 public:
  // One threshold list for every sensor. Thresholds must be finite, positive, strictly increasing.
  Discretizer() : Discretizer(std::vector<double>{1.0}) {}
  explicit Discretizer(std::vector<double> thresholds);
  // One list per sensor (sensors may differ in their number of states).
  explicit Discretizer(std::vector<std::vector<double>> per_sensor);

  int state(std::size_t sensor, double range) const;
  // out[i] = state(i, ranges[i]) for i < n; no allocation.
  void states(const double* ranges, int* out, std::size_t n) const;
  std::vector<int> states(const std::vector<double>& ranges) const;

  // Number of states of sensor i (its thresholds + 1).
  int cardinality(std::size_t sensor) const;
  std::vector<int> cardinalities(std::size_t n_sensors) const;

  bool shared() const { return per_sensor_.size() == 1; }
  // Sensors this discretizer is made for (0 = any number, when shared).
  std::size_t sensor_count() const { return shared() ? 0 : per_sensor_.size(); }
  const std::vector<double>& thresholds(std::size_t sensor = 0) const;

 private:
  std::vector<std::vector<double>> per_sensor_;
};

}  // namespace rapidadapt
