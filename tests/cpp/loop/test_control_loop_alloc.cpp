// A tick allocates nothing after start-up: every heap allocation of this executable is counted
// (malloc itself, so Box2D's allocations count too).
#include <doctest/doctest.h>

#include <cstdlib>

#include "counting_allocator.hpp"
#include "rapidadapt/world/arena.hpp"
#include "rapidadapt/loop/control_loop.hpp"

using namespace rapidadapt;

TEST_CASE("no heap allocation inside ticks after the first ones, for every learner and arena") {
  for (const char* arena : {"static_obstacle", "dynamic_obstacles", "corridor"}) {
    World world(find_arena(arena), WorldConfig{}, 3);
    PolicyLearner policy(3, std::vector<int>(8, 2));
    PreferenceLearner preference(3, Window{30});
    PolicyTeacher teacher;
    teacher.set_duty(20.0, 12.0);
    LoopConfig config;
    config.log_capacity = 256;
    ControlLoop policy_loop(world, &policy, teacher, config);
    policy_loop.run(400);  // warm-up: Box2D's block allocator, contact pools, first kept data
    const long before = rapidadapt::test::heap_allocations;
    policy_loop.run(2000);
    const long during = rapidadapt::test::heap_allocations - before;
    CAPTURE(arena);
    CHECK(during == 0);

    ControlLoop preference_loop(world, &preference, teacher, config);
    preference_loop.run(400);
    const long before_preference = rapidadapt::test::heap_allocations;
    preference_loop.run(2000);
    CHECK(rapidadapt::test::heap_allocations - before_preference == 0);
  }
}
