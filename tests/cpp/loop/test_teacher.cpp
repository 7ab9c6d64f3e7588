#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <optional>
#include <vector>

#include "rapidadapt/world/arena.hpp"
#include "rapidadapt/common/rng.hpp"
#include "rapidadapt/loop/teacher.hpp"
#include "rapidadapt/world/world.hpp"

using namespace rapidadapt;

namespace {

constexpr double kDt = 0.05;  // 20 Hz

// One control tick with the teacher at the joystick (forward when it lets go).
void tick(World& w, Teacher& teacher) {
  const std::optional<int> b = teacher.command(w.time(), w);
  w.apply(b ? *b : World::kForward);
  w.advance(kDt);
  if (teacher.episode_over(w.time(), w)) w.restart();
}

}  // namespace

TEST_CASE("preference teacher: 50 trials in t_junction, the preferred turn each time, no collision") {
  World w(find_arena("t_junction"));
  PreferenceTeacher teacher({{0.0, World::kRight}, {2500.0, World::kLeft}});
  int rights = 0, lefts = 0, last_trials = 0;
  bool went_right_side = false, went_left_side = false;
  while (teacher.trials() < 50 && w.time() < 8000) {
    tick(w, teacher);
    went_right_side |= w.pose().x > 6.0;
    went_left_side |= w.pose().x < 2.0;
    if (teacher.trials() != last_trials) {
      last_trials = teacher.trials();
      // The trial just ended in the arm of the preference at the time of the junction.
      const bool right = teacher.last_turn() == World::kRight;
      rights += right;
      lefts += !right;
      CHECK(went_right_side == right);
      CHECK(went_left_side == !right);
      went_right_side = went_left_side = false;
    }
  }
  CHECK(teacher.trials() == 50);
  CHECK(teacher.failures() == 0);
  CHECK(w.collisions() == 0);
  CHECK(rights > 10);
  CHECK(lefts > 10);
}

TEST_CASE("preference teacher follows the corridors' forced turns to the end") {
  for (const char* name : {"corridor", "peoplebot_corridor"}) {
    CAPTURE(name);
    World w(find_arena(name));
    PreferenceTeacher teacher;
    while (teacher.trials() < 2 && w.time() < 1000) tick(w, teacher);
    CHECK(teacher.trials() == 2);
    CHECK(w.collisions() == 0);
  }
}

TEST_CASE("preference schedule, validation") {
  PreferenceTeacher t({{0.0, World::kRight}, {75.0, World::kLeft}});
  CHECK(t.preference(10) == World::kRight);
  CHECK(t.preference(75) == World::kLeft);
  CHECK_THROWS_AS(PreferenceTeacher(PreferenceTeacher::Schedule{}), std::invalid_argument);
  CHECK_THROWS_AS(PreferenceTeacher({{0.0, 5}}), std::invalid_argument);
  CHECK_THROWS_AS(PreferenceTeacher({{10.0, 1}, {5.0, 2}}), std::invalid_argument);
}

TEST_CASE("policy teacher: avoid stays collision-free in static_obstacle for 10 minutes") {
  World w(find_arena("static_obstacle"));
  PolicyTeacher teacher({{0, Policy::avoid}});
  int turns = 0;
  for (int k = 0; k < 20 * 600; ++k) {
    const auto b = teacher.command(w.time(), w);
    REQUIRE(b.has_value());
    turns += *b != World::kForward;
    w.apply(*b);
    w.advance(kDt);
  }
  CHECK(w.collisions() == 0);
  CHECK(turns > 100);  // it did meet things
}

TEST_CASE("policy teacher: approach reaches the obstacle") {
  World w(find_arena("static_obstacle"));
  PolicyTeacher teacher({{0, Policy::approach}});
  double closest = 1e9;
  for (int k = 0; k < 20 * 120 && w.collisions() == 0; ++k) {
    w.apply(*teacher.command(w.time(), w));
    w.advance(kDt);
    const Pose p = w.pose();
    closest = std::min(closest, std::max(std::abs(p.x - 4.0), std::abs(p.y - 4.0)) - 0.5);
  }
  CHECK(w.collisions() >= 1);
  CHECK(closest < 0.3);  // the contact was with the obstacle, not a wall
}

TEST_CASE("policy teacher: schedule switches after 200 steps") {
  PolicyTeacher t;
  CHECK(t.policy(0) == Policy::avoid);
  CHECK(t.policy(199) == Policy::avoid);
  CHECK(t.policy(200) == Policy::approach);
  World w(find_arena("static_obstacle"));
  w.place({4.0, 2.0, kPi / 2 - 0.4});  // obstacle ahead, a little to the left
  CHECK(PolicyTeacher::act(Policy::avoid, w, 1.0, 20) == World::kForward);  // 1.5 m away: nothing near
  w.place({4.0, 2.8, kPi / 2 - 0.6});  // near: +50, +30, +10 (inside the front cone)
  CHECK(PolicyTeacher::act(Policy::avoid, w, 1.0, 20) == World::kRight);
  CHECK(PolicyTeacher::act(Policy::approach, w, 1.0, 20) == World::kForward);
  w.place({4.0, 2.8, kPi / 2 - 0.8});  // near: +50, +30; the front sensors read far
  CHECK(PolicyTeacher::act(Policy::avoid, w, 1.0, 20) == World::kRight);
  CHECK(PolicyTeacher::act(Policy::approach, w, 1.0, 20) == World::kLeft);
  CHECK_THROWS_AS(PolicyTeacher(PolicyTeacher::Schedule{}), std::invalid_argument);
  CHECK_THROWS_AS(PolicyTeacher({{0, Policy::avoid}}, -1.0), std::invalid_argument);
}

TEST_CASE("duty cycle, error rate, function teachers") {
  World w(find_arena("static_obstacle"));
  FunctionTeacher always_left([](double, const World&) { return std::optional<int>(World::kLeft); }, 3);
  always_left.set_duty(10.0, 4.0);
  CHECK(always_left.command(1.0, w) == World::kLeft);
  CHECK_FALSE(always_left.command(5.0, w).has_value());
  CHECK(always_left.command(13.9, w) == World::kLeft);
  CHECK(always_left.steps() == 3);
  always_left.set_duty(0, 0);
  always_left.set_error_rate(0.25);
  int wrong = 0;
  for (int k = 0; k < 4000; ++k) {
    const int b = *always_left.command(0.0, w);
    CHECK(b >= 0);
    CHECK(b < 3);
    wrong += b != World::kLeft;
  }
  CHECK(wrong == doctest::Approx(1000).epsilon(0.1));
  CHECK_THROWS_AS(always_left.set_error_rate(1.5), std::invalid_argument);
  CHECK_THROWS_AS(always_left.set_duty(1.0, 2.0), std::invalid_argument);
  FunctionTeacher silent([](double, const World&) { return std::optional<int>(); });
  CHECK_FALSE(silent.command(0.0, w).has_value());
}

TEST_CASE("policy teacher: each policy is a function of the discretized state") {
  // Over many poses, two poses with the same sensor states always get the same behavior: the
  // property that lets a learner over sensor states reproduce the policy at all.
  World w(find_arena("dynamic_obstacles"), {}, 7);
  Rng rng(11);
  std::map<std::vector<int>, std::array<int, 2>> seen;
  int near_states = 0;
  for (int k = 0; k < 20000; ++k) {
    w.place({0.5 + 7.0 * rng.uniform(), 0.5 + 7.0 * rng.uniform(), 2 * kPi * rng.uniform()});
    const std::vector<int> s(w.states().begin(), w.states().end());
    const std::array<int, 2> acts{PolicyTeacher::act(Policy::avoid, w, 1.0, 20), PolicyTeacher::act(Policy::approach, w, 1.0, 20)};
    const auto [it, fresh] = seen.emplace(s, acts);
    if (!fresh) REQUIRE(it->second == acts);
    near_states += fresh && std::count(s.begin(), s.end(), 0) > 0;
  }
  CHECK(near_states > 30);  // the property was tried on many different near patterns
}

TEST_CASE("preference teacher: what it teaches (route, junctions, stated)") {
  for (PreferenceTeaching mode : {PreferenceTeaching::route, PreferenceTeaching::junctions, PreferenceTeaching::stated}) {
    CAPTURE(to_string(mode));
    World w(find_arena("t_junction"));
    PreferenceTeacher teacher({{0.0, World::kRight}}, 600.0, 1, mode);
    const Region& junction = w.arena().regions.front();
    int demonstrations = 0, inside = 0;
    while (teacher.trials() < 3) {
      const std::optional<int> command = teacher.command(w.time(), w);
      REQUIRE(command.has_value());
      const std::optional<int> datum = teacher.last_demonstration();
      const bool in_junction = junction.contains({w.pose().x, w.pose().y});
      inside += in_junction;
      demonstrations += datum.has_value();
      if (mode == PreferenceTeaching::route) CHECK(datum == command);
      if (mode == PreferenceTeaching::junctions) CHECK(datum.has_value() == in_junction);
      if (mode != PreferenceTeaching::route && datum) CHECK(*datum == World::kRight);
      w.apply(*command);
      w.advance(kDt);
      if (teacher.episode_over(w.time(), w)) w.restart();
    }
    CHECK(w.collisions() == 0);
    if (mode == PreferenceTeaching::junctions) CHECK(demonstrations == inside);
    if (mode != PreferenceTeaching::junctions) CHECK(demonstrations == teacher.steps());
    CHECK(inside > 20);
  }
  CHECK(parse_preference_teaching("stated") == PreferenceTeaching::stated);
  CHECK_THROWS_WITH_AS(parse_preference_teaching("always"), doctest::Contains("'route', 'junctions', 'stated'"), std::invalid_argument);
}

TEST_CASE("the error rate falsifies a stated preference, not the driving") {
  World w(find_arena("corridor"));
  PreferenceTeacher teacher({{0.0, World::kForward}}, 600.0, 5, PreferenceTeaching::stated);
  teacher.set_error_rate(0.2);
  int wrong = 0, n = 0;
  while (teacher.trials() < 1 && w.time() < 300) {
    const std::optional<int> command = teacher.command(w.time(), w);
    wrong += *teacher.last_demonstration() != World::kForward;
    ++n;
    w.apply(*command);
    w.advance(kDt);
    if (teacher.episode_over(w.time(), w)) w.restart();
  }
  CHECK(teacher.trials() == 1);  // the route was driven without the errors
  CHECK(w.collisions() == 0);
  CHECK(wrong == doctest::Approx(0.2 * n).epsilon(0.15));
}
