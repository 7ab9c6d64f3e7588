// StateLearner (design.md §4.11): exact per-state memory, change detection in both directions,
// recall of a policy taught before, merging a mode that was the old policy all along, the two
// generalizer experts, eviction, checkpoints, and a tick that allocates nothing.
#include <doctest/doctest.h>

#include <array>
#include <cstdlib>
#include <vector>

#include "counting_allocator.hpp"
#include "rapidadapt/learning/state_learner.hpp"
#include "rapidadapt/loop/checkpoint.hpp"
#include "rapidadapt/loop/scenario.hpp"

#include <nlohmann/json.hpp>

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
  CHECK(l.change_count() == 0);  // a deterministic policy never contradicts itself
  CHECK(l.mode() == 0);
  double p[3];
  l.posterior(all_states()[5].data(), p);
  CHECK(p[0] + p[1] + p[2] == doctest::Approx(1.0));
}

TEST_CASE("a change is detected and adapts every state, in both directions; going back recalls the old policy") {
  StateLearner l(3, {3, 3, 3});
  for (int round = 0; round < 40; ++round)
    for (const State& s : all_states()) l.observe(s.data(), policy_a(s));
  const auto states = all_states();
  // Policy b: a new mode; every state answers b after its first datum of b.
  for (int round = 0; round < 3; ++round)
    for (const State& s : states) l.observe(s.data(), policy_b(s));
  CHECK(l.change_count() == 1);
  CHECK(l.mode() == 1);
  CHECK(l.previous_mode() == 0);
  CHECK(l.recall_count() == 0);
  for (const State& s : states) CHECK(l.act(s.data()) == policy_b(s));
  // Back to a: the first contradictions declare a change that recalls mode 0, which still holds
  // all of a. From then on every state answers a, also those not demonstrated again.
  std::size_t given = 0;
  while (l.change_count() == 1 && given < states.size()) {
    const State& s = states[given++];
    l.observe(s.data(), policy_a(s));
  }
  CHECK(l.change_count() == 2);
  CHECK(l.mode() == 0);
  CHECK(l.recall_count() == 1);
  CHECK(given < states.size() / 2);
  for (const State& s : states) {
    CHECK(l.act(s.data()) == policy_a(s));
    CHECK(l.source(s.data()) == StateLearner::kOwn);
  }
  CHECK(l.changes().size() == 2);
  CHECK(l.change_modes() == std::vector<int>{1, 0});
}

TEST_CASE("with one mode a change forgets the old policy") {
  StateLearnerConfig one;
  one.modes = 1;
  StateLearner l(3, {3, 3, 3}, SignificanceConfig{}, one);
  const auto states = all_states();
  for (int round = 0; round < 10; ++round)
    for (const State& s : states) l.observe(s.data(), policy_a(s));
  for (const State& s : states) l.observe(s.data(), policy_b(s));
  CHECK(l.change_count() >= 1);
  CHECK(l.mode() == 0);
  CHECK(l.previous_mode() == -1);
  for (const State& s : states) CHECK(l.act(s.data()) == policy_b(s));
}

TEST_CASE("a new mode that turns out to be an old policy is merged into it") {
  StateLearner l(3, {3, 3, 3});
  const auto states = all_states();
  const std::size_t half = 14;  // a is taught on states [0, 14) first
  for (int round = 0; round < 10; ++round)
    for (std::size_t k = 0; k < half; ++k) l.observe(states[k].data(), policy_a(states[k]));
  for (int round = 0; round < 3; ++round)
    for (const State& s : states) l.observe(s.data(), policy_b(s));
  REQUIRE(l.mode() == 1);
  // a again, first where mode 0 knows nothing: the contradictions find no mode that explains
  // them, so a new mode is made.
  for (std::size_t k = half; k < states.size(); ++k) l.observe(states[k].data(), policy_a(states[k]));
  REQUIRE(l.change_count() == 2);
  CHECK(l.mode() == 2);
  // Then a where mode 0 knows it: once the two modes share merge_states (8) states, all
  // agreeing, the new mode is folded into mode 0 and freed.
  for (std::size_t k = 0; k < half; ++k) l.observe(states[k].data(), policy_a(states[k]));
  CHECK(l.change_count() == 3);
  CHECK(l.mode() == 0);
  CHECK(l.previous_mode() == 1);
  CHECK(l.recall_count() == 1);
  // Mode 0 now holds what mode 2 learned too: every state but the first of the second a-round,
  // whose datum mode 1 took before the change was declared (change_states = 2).
  int held = 0;
  for (const State& s : states) {
    const int label = l.label_in(s.data(), 0);
    if (label < 0) continue;
    CHECK(label == policy_a(s));
    ++held;
    CHECK(l.label_in(s.data(), 2) == -1);
  }
  CHECK(held == static_cast<int>(states.size()) - 1);
  CHECK(l.label_in(states[half].data(), 0) == -1);
}

TEST_CASE("with the mirror, an old policy met again on the other side is recalled and merged") {
  // a turns toward the nearer side (sensor 0 left, 2 right; level 0 nearest), b away from it:
  // both are their own mirror images (behaviors forward, left, right; the mirror swaps the turns).
  auto a = [](const State& s) { return s[0] == s[2] ? 0 : s[0] < s[2] ? 1 : 2; };
  auto b = [&](const State& s) { return a(s) == 0 ? 0 : 3 - a(s); };
  std::vector<State> left_or_ahead, right;  // right: the mirror images of the left ones
  for (const State& s : all_states()) (s[0] > s[2] ? right : left_or_ahead).push_back(s);
  REQUIRE(right.size() == 9);
  for (const bool mirror : {false, true}) {
    CAPTURE(mirror);
    StateLearnerConfig config;
    if (mirror) config.mirror = {0, 2, 1};
    StateLearner l(3, {3, 3, 3}, SignificanceConfig{}, config);
    for (int round = 0; round < 3; ++round)
      for (const State& s : left_or_ahead) l.observe(s.data(), a(s));
    for (int round = 0; round < 3; ++round)
      for (const State& s : all_states()) l.observe(s.data(), b(s));
    REQUIRE(l.mode() == 1);
    // a again, only where mode 0 was never taught: on the right. The contradictions of mode 1
    // find no mode with a label there, so a new mode starts...
    for (int round = 0; round < 3; ++round)
      for (const State& s : right) l.observe(s.data(), a(s));
    if (!mirror) {
      CHECK(l.mode() == 2);  // ...and without the mirror nothing relates it to mode 0
      CHECK(l.recall_count() == 0);
      continue;
    }
    // ...but mode 0 holds the mirror image of each datum at the state's image: those hints, and
    // the two modes sharing enough states through the mirror, recall mode 0 and fold the new
    // mode into it.
    CHECK(l.mode() == 0);
    CHECK(l.recall_count() == 1);
    CHECK(l.previous_mode() == 1);
    int folded = 0;  // the right-hand states mode 2 learned, now in mode 0
    for (const State& s : right) {
      CHECK(l.label_in(s.data(), 2) == -1);  // mode 2 is freed
      const int label = l.label_in(s.data(), 0);
      if (label < 0) continue;
      CHECK(label == a(s));
      ++folded;
    }
    CHECK(folded >= 8);
    for (const State& s : left_or_ahead) CHECK(l.label_in(s.data(), 0) == a(s));
  }
}

TEST_CASE("the mapped expert learns how the new policy relates to the old one") {
  // The new policy is the old one shifted by one behavior: nearest states say little about an
  // unseen state, the map from old to new labels says everything.
  const auto old_policy = [](const State& s) { return (s[0] + s[1] + s[2]) % 3; };
  const auto new_policy = [&](const State& s) { return (old_policy(s) + 1) % 3; };
  StateLearner l(3, {3, 3, 3});
  const auto states = all_states();
  for (int round = 0; round < 10; ++round)
    for (const State& s : states) l.observe(s.data(), old_policy(s));
  std::size_t k = 0;
  for (; k < 12; ++k) l.observe(states[k].data(), new_policy(states[k]));
  REQUIRE(l.mode() == 1);
  int mapped_right = 0, nearest_right = 0, unseen = 0;
  for (std::size_t j = k; j < states.size(); ++j) {
    int nearest = -1, mapped = -1;
    l.experts(states[j].data(), nearest, mapped);
    if (l.label(states[j].data()) >= 0) continue;
    ++unseen;
    mapped_right += mapped == new_policy(states[j]);
    nearest_right += nearest == new_policy(states[j]);
  }
  REQUIRE(unseen > 5);
  CHECK(mapped_right == unseen);
  CHECK(nearest_right < unseen);
  // Scored on the mode's first visits, the mapped expert takes over the answers.
  for (; k < 20; ++k) l.observe(states[k].data(), new_policy(states[k]));
  for (std::size_t j = k; j < states.size(); ++j) {
    CHECK(l.source(states[j].data()) == StateLearner::kMapped);
    CHECK(l.act(states[j].data()) == new_policy(states[j]));
  }
}

TEST_CASE("unseen states follow the nearest states the current mode was taught") {
  StateLearner l(3, {3, 3, 3});
  const State a{0, 0, 0}, b{2, 2, 2}, near_a{0, 0, 1};
  for (int k = 0; k < 5; ++k) l.observe(a.data(), 1), l.observe(b.data(), 2);
  CHECK(l.source(near_a.data()) == StateLearner::kNearest);
  CHECK(l.act(near_a.data()) == 1);
  double p[3];
  l.posterior(near_a.data(), p);
  CHECK(p[1] == doctest::Approx(2.0 / 4.0));  // (1 + 1 vote) / (3 + 1)
  StateLearner empty(3, {3, 3, 3});
  CHECK(empty.source(a.data()) == StateLearner::kUniform);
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
  CHECK(r.mode() == l.mode());
  CHECK(r.change_count() == l.change_count());
  for (const State& s : states) {
    CHECK(r.act(s.data()) == l.act(s.data()));
    r.observe(s.data(), policy_a(s));
    l.observe(s.data(), policy_a(s));
  }
  CHECK(r.checkpoint_payload() == l.checkpoint_payload());
  CHECK_THROWS_AS(StateLearner::from_checkpoint_payload("{\"behaviors\": 3}"), std::exception);
}

TEST_CASE("the generalizer's distance, temperature and mirror survive a checkpoint; older checkpoints load with the defaults") {
  StateLearnerConfig config;
  config.distance = StateDistance::vdm;
  config.temperature = 2.5;
  config.mirror = {0, 2, 1};
  StateLearner l(3, {3, 3, 3}, SignificanceConfig{}, config);
  const auto states = all_states();
  for (int r = 0; r < 3; ++r)
    for (std::size_t k = 0; k < states.size(); k += 2) l.observe(states[k].data(), policy_a(states[k]));
  std::unique_ptr<Learner> back = learner_from_checkpoint(checkpoint_text(l), "test");
  auto& r = dynamic_cast<StateLearner&>(*back);
  CHECK(r.config().distance == StateDistance::vdm);
  CHECK(r.config().temperature == 2.5);
  CHECK(r.config().mirror == std::vector<int>{0, 2, 1});
  double a[3], b[3];
  for (const State& s : states) {  // every untaught state goes through the generalizer
    l.posterior(s.data(), a);
    r.posterior(s.data(), b);
    for (int j = 0; j < 3; ++j) CHECK(a[j] == b[j]);
  }
  // A payload of before the generalizer's options: the keys absent, the library defaults.
  nlohmann::json old = nlohmann::json::parse(l.checkpoint_payload());
  old.erase("distance");
  old.erase("temperature");
  old.erase("mirror");
  const StateLearner o = StateLearner::from_checkpoint_payload(old.dump());
  CHECK(o.config().distance == StateDistance::levels);
  CHECK(o.config().temperature == 0.0);
  CHECK(o.config().mirror.empty());
  old["distance"] = "cosine";
  CHECK_THROWS_WITH_AS(StateLearner::from_checkpoint_payload(old.dump()), doctest::Contains("'levels', 'vdm'"), std::invalid_argument);
}

TEST_CASE("the tree generalizer and the mapped expert and recall switches survive a checkpoint; a tree answers like its reload") {
  StateLearnerConfig config;
  config.generalizer = StateGeneralizer::tree;
  config.mirror = {0, 2, 1};
  config.mapped_expert = false;
  config.recall_by_generalizer = true;
  StateLearner l(3, {3, 3, 3}, SignificanceConfig{}, config);
  const auto states = all_states();
  for (int r = 0; r < 3; ++r)
    for (std::size_t k = 0; k < states.size(); k += 3) l.observe(states[k].data(), policy_a(states[k]));
  std::unique_ptr<Learner> back = learner_from_checkpoint(checkpoint_text(l), "test");
  auto& r = dynamic_cast<StateLearner&>(*back);
  CHECK(r.config().generalizer == StateGeneralizer::tree);
  CHECK_FALSE(r.config().mapped_expert);
  CHECK(r.config().recall_by_generalizer);
  double a[3], b[3];
  int generalized = 0;
  for (const State& s : states) {
    l.posterior(s.data(), a);
    r.posterior(s.data(), b);
    for (int j = 0; j < 3; ++j) CHECK(a[j] == b[j]);
    CHECK(std::abs(a[0] + a[1] + a[2] - 1.0) < 1e-12);
    generalized += l.source(s.data()) == StateLearner::kNearest;
  }
  CHECK(generalized > 0);
  nlohmann::json old = nlohmann::json::parse(l.checkpoint_payload());
  old.erase("generalizer");
  old.erase("mapped_expert");
  old.erase("recall_by_generalizer");
  const StateLearner o = StateLearner::from_checkpoint_payload(old.dump());
  CHECK(o.config().generalizer == StateGeneralizer::nearest);
  CHECK(o.config().mapped_expert);
  CHECK_FALSE(o.config().recall_by_generalizer);
  old["generalizer"] = "forest";
  CHECK_THROWS_WITH_AS(StateLearner::from_checkpoint_payload(old.dump()), doctest::Contains("'nearest', 'tree'"), std::invalid_argument);
  StateLearnerConfig bad = config;
  bad.distance = StateDistance::vdm;
  CHECK_THROWS_WITH_AS(bad.validate(), doctest::Contains("no distance or temperature"), std::invalid_argument);
}

TEST_CASE("a mirror needs a world that is its own mirror image") {
  REQUIRE(find_scenario("policy_dynamic").state.mirror == std::vector<int>{0, 2, 1});
  ScenarioSpec spec = find_scenario("policy_dynamic_thesis");  // near/far policies: any sensor layout
  spec.learner = "state";
  spec.state.mirror = {0, 2, 1};
  CHECK_NOTHROW(Scenario{spec});
  spec.world.sensors.mounts[0].angle_deg = 80.0;  // no longer the mirror image of sensor 7 (-90 deg)
  CHECK_THROWS_WITH_AS(Scenario{spec}, doctest::Contains("not mirror images"), std::invalid_argument);
  spec.state.mirror.clear();
  CHECK_NOTHROW(Scenario{spec});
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

TEST_CASE("the ask rule's queries: evidence is what the current policy was taught in s") {
  StateLearner l(3, {3, 3, 3});
  const State a{0, 1, 2}, b{2, 2, 2};
  CHECK(l.evidence(a.data()) == 0.0);
  for (int k = 0; k < 4; ++k) l.observe(a.data(), 1);
  const double kept = l.evidence(a.data());
  CHECK(kept >= 1.0);
  CHECK(kept <= 4.0);
  CHECK(l.evidence(b.data()) == 0.0);  // the generalizer answers there, but nobody taught it
  double p[3];
  l.posterior(a.data(), p);
  const double taught = l.confidence(a.data(), p);
  l.posterior(b.data(), p);
  CHECK(l.confidence(b.data(), p) < taught);
  CHECK(taught > 0.0);
  CHECK(taught <= 1.0);
}

TEST_CASE("data taught into the old mode before a change was detected do not trigger a change on its recall") {
  // a on states [0, 14); then b, first on the states the old mode never saw ([14, 27): no
  // contradiction, so they go into mode 0 during the lag), then on [0, 14), where the
  // contradictions declare the change. Back to a: mode 0 is recalled, and where its cells were
  // born in the lag (holding b) the user's a contradicts them. That is no change of policy: the
  // cells are dropped and relearned, and no third change is declared.
  StateLearner l(3, {3, 3, 3});
  const auto states = all_states();
  const std::size_t half = 14;
  for (int round = 0; round < 10; ++round)
    for (std::size_t k = 0; k < half; ++k) l.observe(states[k].data(), policy_a(states[k]));
  for (std::size_t k = half; k < states.size(); ++k) l.observe(states[k].data(), policy_b(states[k]));
  for (int round = 0; round < 3; ++round)
    for (std::size_t k = 0; k < half; ++k) l.observe(states[k].data(), policy_b(states[k]));
  REQUIRE(l.change_count() == 1);
  REQUIRE(l.mode() == 1);
  int polluted = 0;  // lag cells of mode 0 that hold b where a differs
  for (std::size_t k = half; k < states.size(); ++k)
    polluted += l.label_in(states[k].data(), 0) == policy_b(states[k]) && policy_a(states[k]) != policy_b(states[k]);
  REQUIRE(polluted > 0);
  for (int round = 0; round < 3; ++round)
    for (const State& s : states) l.observe(s.data(), policy_a(s));
  CHECK(l.change_count() == 2);
  CHECK(l.mode() == 0);
  CHECK(l.recall_count() == 1);
  for (const State& s : states) CHECK(l.act(s.data()) == policy_a(s));
}

TEST_CASE("at a recall, what the old mode was taught in the lag before it was left goes, where the other policy says so") {
  // Mode 0 learns a on states [0, 14). The user switches to b; before a change is declared, b is
  // taught at `lag` (new to mode 0, so nothing contradicts it there: mode 0 keeps b's label).
  // Contradictions then make mode 1, which learns b everywhere. The user returns to a where
  // mode 0 knows it, and mode 0 is recalled without anyone visiting `lag` again.
  const auto states = all_states();
  for (const bool lag_taught_late : {false, true}) {
    CAPTURE(lag_taught_late);
    StateLearnerConfig config;
    config.change_states = 1;  // as the policy scenarios: the return to a recalls mode 0 at once
    config.change_window = 20;  // the lag window, 2 x 20 observations: only the lag datum is in it
    StateLearner l(3, {3, 3, 3}, SignificanceConfig{}, config);
    const std::size_t half = 14, lag = 16;  // a state where mode 0's nearest taught states do not say b
    REQUIRE(policy_a(states[lag]) != policy_b(states[lag]));
    for (int round = 0; round < 10; ++round)
      for (std::size_t k = 0; k < half; ++k) l.observe(states[k].data(), policy_a(states[k]));
    if (!lag_taught_late) {  // the same datum long before: born outside the lag window
      l.observe(states[lag].data(), policy_b(states[lag]));
      for (int round = 0; round < 60; ++round)
        for (std::size_t k = 0; k < half; ++k) l.observe(states[k].data(), policy_a(states[k]));
    } else {
      l.observe(states[lag].data(), policy_b(states[lag]));
    }
    REQUIRE(l.label_in(states[lag].data(), 0) == policy_b(states[lag]));
    for (int round = 0; round < 3; ++round)
      for (const State& s : states) l.observe(s.data(), policy_b(s));
    REQUIRE(l.mode() == 1);
    for (std::size_t k = 0; k < half; ++k) l.observe(states[k].data(), policy_a(states[k]));
    REQUIRE(l.mode() == 0);
    REQUIRE(l.recall_count() == 1);
    // taught in the lag: dropped; taught long before: a datum of mode 0's own, kept
    CHECK(l.label_in(states[lag].data(), 0) == (lag_taught_late ? -1 : policy_b(states[lag])));
    for (std::size_t k = 0; k < half; ++k) CHECK(l.label_in(states[k].data(), 0) == policy_a(states[k]));
  }
}

TEST_CASE("a contradiction of data born long before the mode was left still declares a change") {
  // The lag rule only covers the change_window observations before a mode was left.
  StateLearnerConfig c;
  c.change_window = 20;
  StateLearner l(3, {3, 3, 3}, SignificanceConfig{}, c);
  const auto states = all_states();
  for (int round = 0; round < 10; ++round)
    for (const State& s : states) l.observe(s.data(), policy_a(s));
  for (int round = 0; round < 3; ++round)
    for (const State& s : states) l.observe(s.data(), policy_b(s));
  REQUIRE(l.mode() == 1);
  const std::int64_t before = l.change_count();
  for (int round = 0; round < 3; ++round)
    for (const State& s : states) l.observe(s.data(), policy_a(s));
  CHECK(l.change_count() == before + 1);
  CHECK(l.mode() == 0);
  for (const State& s : states) CHECK(l.act(s.data()) == policy_a(s));
}
