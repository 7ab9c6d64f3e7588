#pragma once
// Helpers shared by the world tests: an analytic ray cast that knows nothing of Box2D.
#include <algorithm>
#include <cmath>
#include <vector>

#include "rapidadapt/world/geometry.hpp"

namespace world_test {

// Distance along a unit ray to the nearest segment, or max_range when none is met.
inline double analytic_range(const rapidadapt::Ray& ray, const std::vector<rapidadapt::Segment>& segments,
                             double max_range) {
  double best = max_range;
  const double dx = ray.direction.x, dy = ray.direction.y;
  for (const auto& s : segments) {
    const double ex = s.b.x - s.a.x, ey = s.b.y - s.a.y;
    const double denom = dx * ey - dy * ex;
    if (std::abs(denom) < 1e-12) continue;
    const double wx = s.a.x - ray.origin.x, wy = s.a.y - ray.origin.y;
    const double t = (wx * ey - wy * ex) / denom;  // along the ray
    const double u = (wx * dy - wy * dx) / denom;  // along the segment
    if (t >= 0 && u >= 0 && u <= 1) best = std::min(best, t);
  }
  return best;
}

}  // namespace world_test
