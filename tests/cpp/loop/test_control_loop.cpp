#include <doctest/doctest.h>

#include <stdexcept>

#include "rapidadapt/world/arena.hpp"
#include "rapidadapt/learning/policy_learner.hpp"
#include "rapidadapt/learning/preference_learner.hpp"
#include "rapidadapt/loop/control_loop.hpp"

using namespace rapidadapt;

namespace {

struct PolicyScenario {
  World world{find_arena("static_obstacle"), WorldConfig{}, 7};
  PolicyLearner learner{3, std::vector<int>(8, 2)};
  PolicyTeacher teacher{};
};

bool same_logs(const TickLog& a, const TickLog& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k) {
    const Eigen::Index ra = a.row(k), rb = b.row(k);
    if (a.time[ra] != b.time[rb] || a.pose.row(ra) != b.pose.row(rb) || a.ranges.row(ra) != b.ranges.row(rb) ||
        a.command[ra] != b.command[rb] || a.action[ra] != b.action[rb] || a.belief.row(ra) != b.belief.row(rb) ||
        a.collisions[ra] != b.collisions[rb]) {
      return false;
    }
  }
  return true;
}

}  // namespace

TEST_CASE("virtual and realtime runs of one scenario and seed log identical ticks") {
  PolicyScenario v, r;
  LoopConfig vc;
  vc.rate_hz = 200;
  LoopConfig rc = vc;
  rc.pacing = Pacing::realtime;
  ControlLoop virtual_loop(v.world, v.learner, v.teacher, vc), realtime_loop(r.world, r.learner, r.teacher, rc);
  virtual_loop.run(300);
  const PacingReport report = realtime_loop.run(300);
  CHECK(report.ticks == 300);
  CHECK(virtual_loop.log().size() == 300);
  CHECK(same_logs(virtual_loop.log(), realtime_loop.log()));
  CHECK(v.world.time() == doctest::Approx(1.5));
}

TEST_CASE("realtime at 20 Hz for 10 s: every tick starts within its period") {
  PolicyScenario s;
  LoopConfig c;
  c.pacing = Pacing::realtime;
  ControlLoop loop(s.world, s.learner, s.teacher, c);
  const PacingReport report = loop.run(200);
  CHECK(report.ticks == 200);
  CHECK(report.max_us < 50000.0);  // tolerant: the real jitter figures are in bench/
}

TEST_CASE("the teacher's commands are learned and the robot drives itself when the user lets go") {
  PolicyScenario s;
  s.teacher.set_duty(10.0, 5.0);  // teaching 5 s of every 10 s
  LoopConfig c;
  ControlLoop loop(s.world, s.learner, s.teacher, c);
  loop.run(400);
  const TickLog& log = loop.log();
  int taught = 0, own = 0;
  for (std::size_t k = 0; k < log.size(); ++k) {
    const Eigen::Index r = log.row(k);
    if (log.teaching[r]) {
      ++taught;
      CHECK(log.action[r] == log.command[r]);
    } else {
      ++own;
      Eigen::Index best;
      log.belief.row(r).maxCoeff(&best);
      CHECK(log.action[r] == best);
    }
  }
  CHECK(taught >= 199);  // 5 s of every 10 s at 20 Hz; the boundary tick depends on rounding of t
  CHECK(taught <= 201);
  CHECK(taught + own == 400);
  CHECK(s.learner.prior_store().offers() == taught);
}

TEST_CASE("the log is a ring: the newest rows survive and dropped ones are counted") {
  PolicyScenario s;
  LoopConfig c;
  c.log_capacity = 50;
  ControlLoop loop(s.world, s.learner, s.teacher, c);
  loop.run(120);
  CHECK(loop.log().size() == 50);
  CHECK(loop.log().dropped() == 70);
  CHECK(loop.log().time[loop.log().row(49)] == doctest::Approx(119 * 0.05));
}

TEST_CASE("bad loop settings are refused") {
  PolicyScenario s;
  LoopConfig c;
  c.rate_hz = 2000;
  CHECK_THROWS_WITH_AS(ControlLoop(s.world, s.learner, s.teacher, c), doctest::Contains("[1, 1000]"), std::invalid_argument);
  PolicyLearner wrong(3, std::vector<int>(5, 2));
  CHECK_THROWS_WITH_AS(ControlLoop(s.world, wrong, s.teacher, LoopConfig{}), doctest::Contains("5 sensors"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(parse_pacing("fast"), doctest::Contains("'virtual', 'realtime'"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(parse_overrun("drop"), doctest::Contains("'skip', 'late'"), std::invalid_argument);
}
