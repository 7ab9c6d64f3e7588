// The ask rule (learning/ask.hpp, design.md §4.12): its three reasons, the budget mode, the CBA and
// ThriftyDAgger-style gates, its checkpointed state, and no allocation in a tick of a loop that
// asks and a teacher that answers only when asked (loop/asking_teacher.hpp).
#include <doctest/doctest.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "counting_allocator.hpp"
#include "rapidadapt/learning/ask.hpp"
#include "rapidadapt/learning/policy_learner.hpp"
#include "rapidadapt/learning/preference_learner.hpp"
#include "rapidadapt/learning/state_learner.hpp"
#include "rapidadapt/loop/asking_teacher.hpp"
#include "rapidadapt/loop/control_loop.hpp"
#include "rapidadapt/world/arena.hpp"

using namespace rapidadapt;

namespace {

AskDecision decide(AskRule& rule, const Learner& learner, const int* states = nullptr) {
  std::vector<double> bel(static_cast<std::size_t>(learner.behaviors()));
  learner.posterior(states, bel.data());
  return rule.decide(learner, states, bel.data());
}

}  // namespace

TEST_CASE("thesis gate: unfamiliar, then ambiguous, then confident; a contradiction asks again") {
  PreferenceLearner learner(3);
  AskConfig config;
  config.budget = 0.0;  // fixed tau
  AskRule rule(config, learner);
  AskDecision d = decide(rule, learner);
  CHECK(d.ask);
  CHECK(d.reason == AskReason::unfamiliar);
  for (int k = 0; k < 3; ++k) learner.observe(0);
  d = decide(rule, learner);
  CHECK(d.ask);
  CHECK(d.reason == AskReason::ambiguous);  // C of (3, 0, 0) = 0.81 < 0.95
  for (int k = 0; k < 30; ++k) learner.observe(0);
  d = decide(rule, learner);
  CHECK_FALSE(d.ask);
  CHECK(d.doubt < 1e-3);
  rule.observe(nullptr, 0, 1);  // the user wanted behavior 1 where the robot would have done 0
  d = decide(rule, learner);
  CHECK(d.ask);
  CHECK(d.reason == AskReason::contradicted);
  for (int k = 0; k < config.contradiction_ticks; ++k) decide(rule, learner);
  CHECK_FALSE(decide(rule, learner).ask);  // the contradiction has aged out
}

TEST_CASE("thesis gate: a contradicted guess (no data held for the state) is no contradiction") {
  // A state learner guesses in a state its policy was never taught; the user's other datum there
  // is learned (and asked for while the state is unfamiliar), not taken as a change of mind. Where
  // it was taught, the same contradiction keeps the robot asking.
  StateLearner learner(3, {3});
  AskConfig config;
  config.budget = 0.0;
  config.evidence = 1.0;
  AskRule rule(config, learner);
  const int taught[1] = {0}, guessed[1] = {2};
  for (int k = 0; k < 30; ++k) learner.observe(taught, 0);
  REQUIRE(learner.evidence(guessed) == 0.0);
  CHECK(decide(rule, learner, guessed).reason == AskReason::unfamiliar);
  rule.observe(guessed, 0, 1);  // the generalizer said 0, the user shows 1
  learner.observe(guessed, 1);
  for (int k = 0; k < 29; ++k) learner.observe(guessed, 1);
  CHECK_FALSE(decide(rule, learner, guessed).ask);  // taught now and confident: no contradiction
  CHECK(decide(rule, learner, taught).reason == AskReason::none);
  rule.observe(taught, 0, 2);  // an informed choice contradicted
  CHECK(decide(rule, learner, taught).reason == AskReason::contradicted);
}

TEST_CASE("budget mode: a stable state with one doubt gets only the probes, half the budget") {
  PreferenceLearner learner(3);
  for (int k = 0; k < 40; ++k) learner.observe(2);
  AskConfig config;
  config.budget = 0.02;
  AskRule rule(config, learner);
  int asks = 0;
  for (int k = 0; k < 5000; ++k) asks += decide(rule, learner).ask;
  CHECK(asks >= 45);
  CHECK(asks <= 55);
}

TEST_CASE("policy learner: evidence and confidence of a state; CBA asks in undemonstrated states") {
  PolicyLearner learner(3, std::vector<int>(2, 2));
  const int far[2] = {1, 1}, near[2] = {0, 1};
  CHECK(learner.evidence(far) == 0.0);
  for (int k = 0; k < 10; ++k) learner.observe(far, 0);
  CHECK(learner.evidence(far) > 3.0);
  CHECK(learner.evidence(near) == 0.0);  // store (0, near) holds nothing
  std::vector<double> bel(3);
  learner.posterior(far, bel.data());
  const double c_far = learner.confidence(far, bel.data());
  learner.posterior(near, bel.data());
  CHECK(learner.confidence(near, bel.data()) < c_far);

  AskConfig config;
  config.gate = AskGate::cba;
  config.cba_confidence = 0.0;  // only the distance
  AskRule cba(config, learner);
  CHECK(decide(cba, learner, far).ask);  // nothing demonstrated yet
  cba.observe(far, 0, 0);
  CHECK_FALSE(decide(cba, learner, far).ask);
  const AskDecision d = decide(cba, learner, near);
  CHECK(d.ask);
  CHECK(d.reason == AskReason::unfamiliar);
}

TEST_CASE("the rule's state survives a JSON round trip: the same decisions after it") {
  PolicyLearner learner(3, std::vector<int>(3, 2));
  AskConfig config;
  config.budget = 0.05;
  config.budget_window = 50;
  AskRule a(config, learner);
  Rng rng(7);
  std::vector<std::vector<int>> states;
  for (int k = 0; k < 300; ++k) states.push_back({rng.below(2), rng.below(2), rng.below(2)});
  for (int k = 0; k < 150; ++k) {
    const AskDecision d = decide(a, learner, states[static_cast<std::size_t>(k)].data());
    const int datum = rng.below(3);
    if (d.ask) learner.observe(states[static_cast<std::size_t>(k)].data(), datum);
    a.observe(states[static_cast<std::size_t>(k)].data(), 0, d.ask ? datum : -1);
  }
  AskRule b(config, learner);
  b.restore_state(a.state_json());
  CHECK(b.state_json() == a.state_json());
  for (int k = 150; k < 300; ++k) {
    const AskDecision da = decide(a, learner, states[static_cast<std::size_t>(k)].data());
    const AskDecision db = decide(b, learner, states[static_cast<std::size_t>(k)].data());
    CHECK(da.ask == db.ask);
    CHECK(da.reason == db.reason);
  }
  // A text that is not the state: std::invalid_argument saying so, and the rule unchanged.
  const std::string before = b.state_json();
  CHECK_THROWS_WITH_AS(b.restore_state("{}"), doctest::Contains("ask state"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(b.restore_state("not json"), doctest::Contains("ask state"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(b.restore_state(R"({"tick": "many"})"), doctest::Contains("ask state"), std::invalid_argument);
  CHECK(b.state_json() == before);
}

TEST_CASE("bad thresholds are refused with the field's name") {
  AskConfig c;
  c.tau = 1.5;
  CHECK_THROWS_WITH_AS(c.validate(), doctest::Contains("ask.tau"), std::invalid_argument);
  c = AskConfig{};
  c.gate = AskGate::thrifty;
  c.budget = 0.0;
  CHECK_THROWS_AS(c.validate(), std::invalid_argument);
  CHECK_THROWS_AS(parse_ask_gate("sometimes"), std::invalid_argument);
}

TEST_CASE("an asking teacher answers after its delay and only while asked; no allocation in a tick") {
  for (AskGate gate : {AskGate::thesis, AskGate::cba, AskGate::thrifty}) {
    World world(find_arena("static_obstacle"), WorldConfig{}, 3);
    PolicyLearner learner(3, std::vector<int>(8, 2));
    PolicyTeacher base;
    AskingTeacher teacher(base, 0.1, 0.2, 5);
    AskConfig config;
    config.gate = gate;
    AskRule rule(config, learner);
    LoopConfig loop_config;
    loop_config.log_capacity = 256;
    ControlLoop loop(world, learner, teacher, loop_config);
    loop.set_ask_rule(&rule);
    loop.run(2000);  // warm-up: Box2D's pools, the stores' first data, the quantile window
    const long before = rapidadapt::test::heap_allocations;
    loop.run(2000);
    // Counted before anything of doctest's runs: CAPTURE and the expression decomposition allocate
    // (the "3 allocations with the thesis gate" once reported were doctest's, not the loop's).
    const long during = rapidadapt::test::heap_allocations - before;
    const std::string name = to_string(gate);
    CAPTURE(name);
    CHECK(during == 0);
    // every datum came with a request, after the delay (2 ticks at 20 Hz), or as a correction
    const TickLog& log = loop.log();
    int taught = 0, asked = 0;
    for (std::size_t k = 0; k < log.size(); ++k) {
      taught += log.teaching[log.row(k)];
      asked += log.asked[log.row(k)];
    }
    CHECK(teacher.requests() > 0);
    CHECK(taught <= asked + static_cast<int>(log.size()) / 4);  // data come with requests (or corrections)
    CHECK(taught < static_cast<int>(log.size()));
  }
}

TEST_CASE("decide() and observe() allocate nothing, for every gate") {
  for (AskGate gate : {AskGate::thesis, AskGate::cba, AskGate::thrifty}) {
    PolicyLearner learner(3, std::vector<int>(8, 2));
    AskConfig config;
    config.gate = gate;
    AskRule rule(config, learner);
    Rng rng(3);
    int states[8];
    std::vector<double> bel(3);
    const auto round = [&](int n) {
      for (int k = 0; k < n; ++k) {
        for (int& s : states) s = rng.below(2);
        learner.posterior(states, bel.data());
        const AskDecision d = rule.decide(learner, states, bel.data());
        const int datum = d.ask ? rng.below(3) : -1;
        rule.observe(states, 0, datum);
      }
    };
    round(3000);
    const long before = rapidadapt::test::heap_allocations;
    round(3000);
    CHECK(rapidadapt::test::heap_allocations - before == 0);
  }
}
