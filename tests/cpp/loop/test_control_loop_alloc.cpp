// A tick allocates nothing after start-up: every heap allocation of this executable is counted
// (malloc itself, so Box2D's allocations count too). The loop reaches every learner through the
// learner contract, so the library's learners and a user's own are checked alike.
#include <doctest/doctest.h>

#include <array>
#include <cstdlib>

#include "counting_allocator.hpp"
#include "rapidadapt/world/arena.hpp"
#include "rapidadapt/learning/policy_learner.hpp"
#include "rapidadapt/learning/preference_learner.hpp"
#include "rapidadapt/loop/control_loop.hpp"

using namespace rapidadapt;

namespace {

// A user's learner written against the contract (learner.hpp) alone: the last behavior shown in
// each of the 256 states of eight binary sensors; a fixed table, so no tick allocates.
class LastShownLearner final : public Learner {
 public:
  LastShownLearner() : prior_(Eigen::VectorXd::Constant(3, 1.0 / 3)) { table_.fill(-1); }
  std::string type_name() const override { return "LastShownLearner"; }
  int behaviors() const override { return 3; }
  const std::vector<int>& sensor_states() const override { return cards_; }
  const KeepingRule& rule() const override { return rule_; }
  const LearnerVerdict& observe(const int* states, int b) override {
    int& slot = table_[key(states)];
    verdict_.prior.kept = slot != b;
    slot = b;
    return verdict_;
  }
  const Eigen::VectorXd& prior() const override { return prior_; }
  void posterior(const int* states, double* out) const override {
    const int b = table_[key(states)];
    for (int k = 0; k < 3; ++k) out[k] = b < 0 ? 1.0 / 3 : (k == b ? 1.0 : 0.0);
  }
  int act(const int* states) const override { return table_[key(states)] < 0 ? 0 : table_[key(states)]; }
  double stored() const override { return 0.0; }
  std::string checkpoint_payload() const override { return "{}"; }
  std::unique_ptr<Learner> clone() const override { return std::make_unique<LastShownLearner>(*this); }

 private:
  static int key(const int* s) {
    int k = 0;
    for (int i = 0; i < 8; ++i) k = 2 * k + s[i];
    return k;
  }
  std::vector<int> cards_ = std::vector<int>(8, 2);
  KeepingRule rule_ = KeepAll{};
  Eigen::VectorXd prior_;
  std::array<int, 256> table_{};
  LearnerVerdict verdict_;
};

}  // namespace

TEST_CASE("no heap allocation inside ticks after the first ones, for every learner and arena") {
  for (const char* arena : {"static_obstacle", "dynamic_obstacles", "corridor"}) {
    World world(find_arena(arena), WorldConfig{}, 3);
    PolicyLearner policy(3, std::vector<int>(8, 2));
    PreferenceLearner preference(3, Window{30});
    PolicyTeacher teacher;
    teacher.set_duty(20.0, 12.0);
    LoopConfig config;
    config.log_capacity = 256;
    ControlLoop policy_loop(world, policy, teacher, config);
    policy_loop.run(400);  // warm-up: Box2D's block allocator, contact pools, first kept data
    const long before = rapidadapt::test::heap_allocations;
    policy_loop.run(2000);
    const long during = rapidadapt::test::heap_allocations - before;
    CAPTURE(arena);
    CHECK(during == 0);

    ControlLoop preference_loop(world, preference, teacher, config);
    preference_loop.run(400);
    const long before_preference = rapidadapt::test::heap_allocations;
    preference_loop.run(2000);
    CHECK(rapidadapt::test::heap_allocations - before_preference == 0);

    LastShownLearner own;
    ControlLoop own_loop(world, own, teacher, config);
    own_loop.run(400);
    const long before_own = rapidadapt::test::heap_allocations;
    own_loop.run(2000);
    CHECK(rapidadapt::test::heap_allocations - before_own == 0);
  }
}
