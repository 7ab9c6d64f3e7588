#include "rapidadapt/world/range_sensors.hpp"
#include "rapidadapt/world/limits.hpp"

#include <box2d/box2d.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace rapidadapt {
namespace {

// Keeps the nearest hit, ignoring the robot's own fixtures (the sonars sit inside its footprint).
struct NearestHit final : b2RayCastCallback {
  const b2Body* self = nullptr;
  float fraction = 1.0f;
  float ReportFixture(b2Fixture* fixture, const b2Vec2&, const b2Vec2&, float f) override {
    if (fixture->GetBody() == self) return -1.0f;
    fraction = f;
    return f;
  }
};

}  // namespace

std::vector<SensorMount> SensorLayout::pioneer_front() {
  return {{0.075, 0.130, 90}, {0.115, 0.115, 50}, {0.150, 0.080, 30}, {0.170, 0.025, 10},
          {0.170, -0.025, -10}, {0.150, -0.080, -30}, {0.115, -0.115, -50}, {0.075, -0.130, -90}};
}

SensorLayout SensorLayout::fan(const std::vector<double>& angles_deg, double x, double y) {
  SensorLayout layout;
  layout.mounts.clear();
  for (double a : angles_deg) layout.mounts.push_back({x, y, a});
  layout.validate();
  return layout;
}

void SensorLayout::validate() const {
  if (mounts.empty()) throw std::invalid_argument("SensorLayout: no sensors; give at least one mount");
  for (std::size_t i = 0; i < mounts.size(); ++i) {
    const auto& m = mounts[i];
    if (!std::isfinite(m.x) || !std::isfinite(m.y) || !std::isfinite(m.angle_deg))
      throw std::invalid_argument("SensorLayout: sensor " + std::to_string(i) + " has a non-finite position or angle");
    if (!(std::fabs(m.x) <= limits::kMaxMountOffset && std::fabs(m.y) <= limits::kMaxMountOffset))
      throw std::invalid_argument("SensorLayout: sensor " + std::to_string(i) + " is mounted at (" + std::to_string(m.x) + ", " +
                                  std::to_string(m.y) + "); |x| and |y| must be at most " +
                                  std::to_string(limits::kMaxMountOffset) + " metres");
  }
  if (mounts.size() > 1024) throw std::invalid_argument("SensorLayout: at most 1024 sensors, got " + std::to_string(mounts.size()));
  if (!std::isfinite(max_range) || !(max_range > 0) || max_range > limits::kMaxSensorRange)
    throw std::invalid_argument("SensorLayout: max_range must be in (0, " + std::to_string(limits::kMaxSensorRange) +
                                "] metres, got " + std::to_string(max_range));
  if (!std::isfinite(noise_std) || noise_std < 0 || noise_std > limits::kMaxSensorRange)
    throw std::invalid_argument("SensorLayout: noise_std must be in [0, " + std::to_string(limits::kMaxSensorRange) +
                                "] metres, got " + std::to_string(noise_std));
  if (!(dropout >= 0 && dropout <= 1))
    throw std::invalid_argument("SensorLayout: dropout must be a probability in [0, 1], got " + std::to_string(dropout));
}

RangeSensors::RangeSensors(SensorLayout layout, std::uint64_t seed) : layout_(std::move(layout)), rng_(seed) {
  layout_.validate();
  for (const auto& m : layout_.mounts) {
    cos_.push_back(std::cos(deg_to_rad(m.angle_deg)));
    sin_.push_back(std::sin(deg_to_rad(m.angle_deg)));
  }
}

void RangeSensors::rays(const Pose& pose, Ray* out) const {
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  for (std::size_t i = 0; i < size(); ++i) {
    const auto& m = layout_.mounts[i];
    out[i].origin = {pose.x + c * m.x - s * m.y, pose.y + s * m.x + c * m.y};
    out[i].direction = {c * cos_[i] - s * sin_[i], s * cos_[i] + c * sin_[i]};
  }
}

void RangeSensors::sense(const b2World& world, const b2Body& robot, double* out) {
  const b2Vec2 p = robot.GetPosition();
  const Pose pose{p.x, p.y, robot.GetAngle()};
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  const double r = layout_.max_range;
  const bool noisy = layout_.noise_std > 0 || layout_.dropout > 0;
  for (std::size_t i = 0; i < size(); ++i) {
    const auto& m = layout_.mounts[i];
    const double ox = pose.x + c * m.x - s * m.y, oy = pose.y + s * m.x + c * m.y;
    const double dx = c * cos_[i] - s * sin_[i], dy = s * cos_[i] + c * sin_[i];
    NearestHit hit;
    hit.self = &robot;
    world.RayCast(&hit, b2Vec2(float(ox), float(oy)), b2Vec2(float(ox + r * dx), float(oy + r * dy)));
    double range = double(hit.fraction) * r;
    if (noisy) {
      // Draw both numbers every time so the stream does not depend on what was hit.
      const double drop = rng_.uniform();
      const double noise = layout_.noise_std > 0 ? layout_.noise_std * rng_.normal() : 0.0;
      range = drop < layout_.dropout ? r : std::clamp(range + noise, 0.0, r);
    }
    out[i] = range;
  }
}

}  // namespace rapidadapt
