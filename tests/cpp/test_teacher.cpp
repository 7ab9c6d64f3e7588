#include <doctest/doctest.h>

#include <cmath>
#include <optional>

#include "rapidadapt/arena.hpp"
#include "rapidadapt/teacher.hpp"
#include "rapidadapt/world.hpp"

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
  w.place({4.0, 2.8, kPi / 2 - 0.6});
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
