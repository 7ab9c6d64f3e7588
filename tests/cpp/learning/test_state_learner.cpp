// StateLearner (design.md §4.11): exact per-state memory, change detection in both directions,
// the generalizer over fresh states, eviction, checkpoints, and a tick that allocates nothing.
#include <doctest/doctest.h>

#include <array>
#include <cstdlib>
#include <vector>

#include "counting_allocator.hpp"
#include "rapidadapt/learning/state_learner.hpp"
#include "rapidadapt/loop/checkpoint.hpp"
#include "rapidadapt/loop/scenario.hpp"

using namespace rapidadapt;

namespace {

using State = std::array<int, 3>;

// Two deterministic "policies" over 3 sensors of 3 levels: b = f(s).
int policy_a(const State& s) { return (s[0] + s[1]) % 3; }
int policy_b(const State& s) { return (s[0] + 2 * s[2] + 1) % 3; }

std::vector<State> all_states() {
  std::vector<State> v;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      for (int c = 0; c < 3; ++c) v.push_back({a, b, c});
  return v;
}

}  // namespace

TEST_CASE("a mixed policy is held exactly, state by state") {
  StateLearner l(3, {3, 3, 3});
  for (int round = 0; round < 30; ++round)
    for (const State& s : all_states()) l.observe(s.data(), policy_a(s));
  for (const State& s : all_states()) {
    CHECK(l.act(s.data()) == policy_a(s));
    CHECK(l.source(s.data()) == 0);
  }
  CHECK(l.states_held() == 27);
  CHECK(l.epoch() == 0);  // a deterministic policy never contradicts itself
  double p[3];
  l.posterior(all_states()[5].data(), p);
  CHECK(p[0] + p[1] + p[2] == doctest::Approx(1.0));
}

TEST_CASE("a change is detected and adapts every state, in both directions") {
  StateLearner l(3, {3, 3, 3});
  for (int round = 0; round < 40; ++round)
    for (const State& s : all_states()) l.observe(s.data(), policy_a(s));
  const auto states = all_states();
  // Policy b: after the change is declared every state flips on its first datum of b.
  int round = 0;
  for (; round < 3; ++round)
    for (const State& s : states) l.observe(s.data(), policy_b(s));
  CHECK(l.epoch() == 1);
  for (const State& s : states) CHECK(l.act(s.data()) == policy_b(s));
  for (round = 0; round < 3; ++round)
    for (const State& s : states) l.observe(s.data(), policy_a(s));
  CHECK(l.epoch() == 2);
  for (const State& s : states) CHECK(l.act(s.data()) == policy_a(s));
  CHECK(l.changes().size() == 2);
}

TEST_CASE("unseen states follow the nearest fresh states, stale states do not answer") {
  StateLearner l(3, {3, 3, 3});
  const State a{0, 0, 0}, b{2, 2, 2}, near_a{0, 0, 1};
  for (int k = 0; k < 5; ++k) l.observe(a.data(), 1), l.observe(b.data(), 2);
  CHECK(l.source(near_a.data()) == 1);
  CHECK(l.act(near_a.data()) == 1);
  double p[3];
  l.posterior(near_a.data(), p);
  CHECK(p[1] == doctest::Approx(2.0 / 4.0));  // (1 + 1 vote) / (3 + 1)
  StateLearner empty(3, {3, 3, 3});
  CHECK(empty.source(a.data()) == 3);
  CHECK(empty.act(a.data()) == 0);
}

TEST_CASE("a full table evicts the least recently visited state") {
  StateLearner l(3, {3, 3, 3}, SignificanceConfig{}, StateLearnerConfig{4, 2, 200});
  const auto states = all_states();
  for (int k = 0; k < 10; ++k) l.observe(states[static_cast<std::size_t>(k)].data(), policy_a(states[static_cast<std::size_t>(k)]));
  CHECK(l.states_held() == 4);
  for (int k = 6; k < 10; ++k) CHECK(l.label(states[static_cast<std::size_t>(k)].data()) == policy_a(states[static_cast<std::size_t>(k)]));
  for (int k = 0; k < 6; ++k) CHECK(l.label(states[static_cast<std::size_t>(k)].data()) == -1);
  // Many insertions and evictions keep the table consistent (backward-shift deletion).
  for (int r = 0; r < 50; ++r)
    for (const State& s : states) l.observe(s.data(), policy_a(s));
  for (int k = 23; k < 27; ++k) CHECK(l.label(states[static_cast<std::size_t>(k)].data()) == policy_a(states[static_cast<std::size_t>(k)]));
}

TEST_CASE("checkpoint payload restores an equal learner") {
  StateLearner l(3, {3, 3, 3});
  const auto states = all_states();
  for (int r = 0; r < 20; ++r)
    for (const State& s : states) l.observe(s.data(), policy_a(s));
  for (const State& s : states) l.observe(s.data(), policy_b(s));
  const std::string text = checkpoint_text(l);
  std::unique_ptr<Learner> back = learner_from_checkpoint(text, "test");
  REQUIRE(back->type_name() == "StateLearner");
  CHECK(back->checkpoint_payload() == l.checkpoint_payload());
  auto& r = dynamic_cast<StateLearner&>(*back);
  CHECK(r.epoch() == l.epoch());
  for (const State& s : states) {
    CHECK(r.act(s.data()) == l.act(s.data()));
    r.observe(s.data(), policy_a(s));
    l.observe(s.data(), policy_a(s));
  }
  CHECK(r.checkpoint_payload() == l.checkpoint_payload());
  CHECK_THROWS_AS(StateLearner::from_checkpoint_payload("{\"behaviors\": 3}"), std::exception);
}

TEST_CASE("bad input is rejected without a change") {
  StateLearner l(3, {3, 3, 3});
  const State bad{0, 3, 0}, good{0, 1, 2};
  CHECK_THROWS_AS(l.observe(bad.data(), 0), std::invalid_argument);
  CHECK_THROWS_AS(l.observe(good.data(), 3), std::invalid_argument);
  CHECK(l.observations() == 0);
  CHECK_THROWS_AS(StateLearner(3, {}), std::invalid_argument);
  CHECK_THROWS_AS(StateLearner(3, {3, 1}), std::invalid_argument);
  CHECK_THROWS_AS(StateLearner(3, {3}, SignificanceConfig{}, StateLearnerConfig{0, 2, 200}), std::invalid_argument);
}

TEST_CASE("the policy scenarios' ticks allocate nothing with the state learner") {
  for (const char* name : {"policy_dynamic", "policy_static"}) {
    for (const char* kind : {"state", "policy"}) {
      ScenarioSpec spec = find_scenario(name);
      spec.learner = kind;
      spec.state.capacity = 64;  // small, so that eviction runs inside the measured ticks
      Scenario scenario(spec);
      scenario.loop().run(600);  // warm-up: Box2D's pools
      const long before = rapidadapt::test::heap_allocations;
      scenario.loop().run(3000);  // through a policy change and into the handover
      const long during = rapidadapt::test::heap_allocations - before;  // before the label below allocates
      const std::string label = std::string(name) + " / " + kind;
      CAPTURE(label);
      CHECK(during == 0);
    }
  }
}

TEST_CASE("the state learner alone allocates nothing per observe, posterior, act: changes and evictions included") {
  StateLearner l(3, std::vector<int>(8, 3), SignificanceConfig{}, StateLearnerConfig{16, 2, 200});
  std::array<int, 8> s{};
  double p[3];
  auto step = [&](int t, int shift) {
    // mostly 12 recurring states, every 10th a rare one (so the table of 16 evicts)
    const int idx = t % 10 == 0 ? 12 + (t / 10) % 30 : t % 12;
    for (int i = 0, v = idx + 5; i < 8; ++i, v /= 3) s[static_cast<std::size_t>(i)] = v % 3;
    const int b = (s[0] + s[3] + shift) % 3;
    l.posterior(s.data(), p);
    (void)l.act(s.data());
    l.observe(s.data(), b);
  };
  for (int t = 0; t < 500; ++t) step(t, 0);  // fills the table
  const long before = rapidadapt::test::heap_allocations;
  for (int t = 0; t < 5000; ++t) step(t, t / 1000);  // a new policy every 1000 observations
  CHECK(rapidadapt::test::heap_allocations - before == 0);
  CHECK(l.change_count() >= 3);
  CHECK(l.states_held() == 16);
}
