// No heap allocation in a control tick after start-up: malloc is counted for this executable
// (glibc lets a program interpose malloc; operator new goes through it too).
#include <doctest/doctest.h>

#include <cstddef>
#include <cstdlib>

#include "rapidadapt/arena.hpp"
#include "rapidadapt/teacher.hpp"
#include "rapidadapt/world.hpp"

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void __libc_free(void*);
}

namespace {
long g_allocations = 0;
}

extern "C" {
void* malloc(std::size_t n) {
  ++g_allocations;
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t s) {
  ++g_allocations;
  return __libc_calloc(n, s);
}
void* realloc(void* p, std::size_t n) {
  ++g_allocations;
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
}

using namespace rapidadapt;

TEST_CASE("a world tick allocates nothing once warmed up (walls, obstacle and wanderers touched)") {
  for (const char* name : {"static_obstacle", "dynamic_obstacles", "t_junction"}) {
    CAPTURE(name);
    WorldConfig c;
    c.sensors.noise_std = 0.01;
    c.sensors.dropout = 0.01;
    const long at_start = g_allocations;
    World w(find_arena(name), c, 3);
    REQUIRE(g_allocations > at_start);  // the counter does see allocations
    PolicyTeacher avoid({{0, Policy::avoid}, {3000, Policy::approach}});
    auto tick = [&](long k) {
      const auto b = avoid.command(w.time(), w);
      w.apply(b ? *b : (k % 60 < 40 ? World::kForward : World::kLeft));
      w.advance(0.05);
      const double r = w.ranges()[0] + w.states()[0] + w.pose().x + double(w.collisions());
      CHECK(r == r);
    };
    for (long k = 0; k < 6000; ++k) tick(k);  // start-up: Box2D fills its pools
    const long before = g_allocations;
    for (long k = 6000; k < 12000; ++k) tick(k);
    CHECK(g_allocations - before == 0);
  }
}
