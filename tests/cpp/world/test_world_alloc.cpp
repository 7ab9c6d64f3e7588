// No heap allocation in a world tick after start-up (every malloc of this executable is counted).
#include <doctest/doctest.h>

#include <cstddef>
#include <cstdlib>

#include "counting_allocator.hpp"
#include "rapidadapt/world/arena.hpp"
#include "rapidadapt/loop/teacher.hpp"
#include "rapidadapt/world/world.hpp"

using namespace rapidadapt;

TEST_CASE("a world tick allocates nothing once warmed up (walls, obstacle and wanderers touched)") {
  for (const char* name : {"static_obstacle", "dynamic_obstacles", "t_junction"}) {
    CAPTURE(name);
    WorldConfig c;
    c.sensors.noise_std = 0.01;
    c.sensors.dropout = 0.01;
    const long at_start = rapidadapt::test::heap_allocations;
    World w(find_arena(name), c, 3);
    REQUIRE(rapidadapt::test::heap_allocations > at_start);  // the counter does see allocations
    PolicyTeacher avoid({{0, Policy::avoid}, {3000, Policy::approach}});
    auto tick = [&](long k) {
      const auto b = avoid.command(w.time(), w);
      w.apply(b ? *b : (k % 60 < 40 ? World::kForward : World::kLeft));
      w.advance(0.05);
      const double r = w.ranges()[0] + w.states()[0] + w.pose().x + double(w.collisions());
      CHECK(r == r);
    };
    for (long k = 0; k < 6000; ++k) tick(k);  // start-up: Box2D fills its pools
    const long before = rapidadapt::test::heap_allocations;
    for (long k = 6000; k < 12000; ++k) tick(k);
    CHECK(rapidadapt::test::heap_allocations - before == 0);
  }
}
