#pragma once
// The robot's range sensors: one ray cast per sensor from its mount on the robot, in the robot's
// frame (x forward, y left). Default: the Pioneer's eight front sonars "from left to right" at
// +90, +50, +30, +10, -10, -30, -50, -90 degrees, 5 m range. A ray that meets nothing reads
// max_range. Optional Gaussian noise (clamped to [0, max_range]) and dropouts (a dropped reading
// is max_range, like a lost sonar echo) come from the sensor's own generator.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "rapidadapt/world/geometry.hpp"
#include "rapidadapt/common/rng.hpp"

class b2World;
class b2Body;

namespace rapidadapt {

struct SensorMount {
  double x = 0.0;          // m, forward of the robot's centre
  double y = 0.0;          // m, to the left
  double angle_deg = 0.0;  // counter-clockwise from straight ahead
};

struct SensorLayout {
  std::vector<SensorMount> mounts = pioneer_front();
  double max_range = 5.0;  // m
  double noise_std = 0.0;  // m, standard deviation of additive Gaussian noise
  double dropout = 0.0;    // probability in [0, 1] that a reading is lost (reads max_range)

  // The Pioneer front sonar ring, left to right (positions close to the real ring, inside the footprint).
  static std::vector<SensorMount> pioneer_front();
  // Sensors at the given angles, all mounted at (x, y).
  static SensorLayout fan(const std::vector<double>& angles_deg, double x = 0.0, double y = 0.0);

  // Throws std::invalid_argument saying what is wrong and what is allowed: 1..1024 mounts, each
  // finite and within 100 m of the centre; max_range in (0, 1000] m; noise_std in [0, 1000] m;
  // dropout in [0, 1].
  void validate() const;
};

class RangeSensors {
 public:
  explicit RangeSensors(SensorLayout layout = {}, std::uint64_t seed = 0);

  void reseed(std::uint64_t seed) { rng_.seed_with(seed); }
  std::size_t size() const { return layout_.mounts.size(); }
  const SensorLayout& layout() const { return layout_; }

  // Casts every ray from the robot body's current transform; fixtures of `robot` are not seen.
  // Writes size() ranges to out. No allocation.
  void sense(const b2World& world, const b2Body& robot, double* out);

  // The rays for a robot at pose (world coordinates, double precision).
  void rays(const Pose& pose, Ray* out) const;

 private:
  SensorLayout layout_;
  std::vector<double> cos_, sin_;  // each mount's direction in the robot frame
  Rng rng_;
};

}  // namespace rapidadapt
