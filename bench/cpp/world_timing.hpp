#pragma once
// Timing of world ticks from C++ for the benchmark (bench/bench_world.py), so the figure has no
// Python in it. One tick = apply(behavior) + advance(dt): the physics sub-steps and one ray cast
// per sensor. Behaviors follow a fixed pattern (40 ticks forward, then 20 turning left), the same
// pattern the Python and pybox2d sides of the benchmark drive; or, with behavior >= 0, that one
// behavior every tick (forward: the robot pushes against what it ran into, i.e. stays in contact).
#include "rapidadapt/world/world.hpp"

namespace rapidadapt {

inline int timing_pattern(long tick) { return tick % 60 < 40 ? World::kForward : World::kLeft; }

// Runs `ticks` ticks and returns nanoseconds per tick (steady clock). behavior < 0: the pattern.
double time_world_ticks(World& world, long ticks, double dt = 0.05, int behavior = -1);

}  // namespace rapidadapt
