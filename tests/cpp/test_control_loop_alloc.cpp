// A tick allocates nothing after start-up: every operator new in this executable is counted.
#include <doctest/doctest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "rapidadapt/arena.hpp"
#include "rapidadapt/control_loop.hpp"

namespace {
std::atomic<long> allocations{0};
}

void* operator new(std::size_t size) {
  ++allocations;
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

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
    const long before = allocations.load();
    policy_loop.run(2000);
    const long during = allocations.load() - before;
    CAPTURE(arena);
    CHECK(during == 0);

    ControlLoop preference_loop(world, &preference, teacher, config);
    preference_loop.run(400);
    const long before_preference = allocations.load();
    preference_loop.run(2000);
    CHECK(allocations.load() - before_preference == 0);
  }
}
