#include "world_timing.hpp"

#include <chrono>
#include <stdexcept>

namespace rapidadapt {

double time_world_ticks(World& world, long ticks, double dt, int behavior) {
  if (ticks <= 0) throw std::invalid_argument("time_world_ticks: ticks must be > 0");
  const auto start = std::chrono::steady_clock::now();
  for (long k = 0; k < ticks; ++k) {
    world.apply(behavior < 0 ? timing_pattern(k) : behavior);
    world.advance(dt);
  }
  const auto end = std::chrono::steady_clock::now();
  return std::chrono::duration<double, std::nano>(end - start).count() / double(ticks);
}

}  // namespace rapidadapt
