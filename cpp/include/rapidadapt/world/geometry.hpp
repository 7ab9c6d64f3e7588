#pragma once
// Plain 2-D value types shared by the world, its arenas and its teachers (metres, radians).
#include <cmath>

namespace rapidadapt {

struct Point {
  double x = 0.0;
  double y = 0.0;
};

struct Segment {
  Point a;
  Point b;
};

// theta: heading in radians, counter-clockwise from +x, wrapped to (-pi, pi].
struct Pose {
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;
};

// A sensor ray in world coordinates: origin and unit direction.
struct Ray {
  Point origin;
  Point direction;
};

constexpr double kPi = 3.14159265358979323846;
inline double deg_to_rad(double deg) { return deg * (kPi / 180.0); }
inline double rad_to_deg(double rad) { return rad * (180.0 / kPi); }

// Wraps to (-pi, pi].
inline double wrap_angle(double a) {
  a = std::remainder(a, 2.0 * kPi);
  return a <= -kPi ? a + 2.0 * kPi : a;
}

}  // namespace rapidadapt
