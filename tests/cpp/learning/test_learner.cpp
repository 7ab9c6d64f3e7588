// The learner contract (learner.hpp, design.md §4.10): both library learners implement it, and a
// user's own learner written against it runs in the control loop like theirs.
#include <doctest/doctest.h>

#include <array>
#include <vector>

#include "rapidadapt/learning/learner.hpp"
#include "rapidadapt/learning/policy_learner.hpp"
#include "rapidadapt/learning/preference_learner.hpp"

using namespace rapidadapt;

TEST_CASE("through the contract a policy learner is the concrete one: observe, posterior, act, stored") {
  PolicyLearner concrete(3, std::vector<int>(8, 2));
  PolicyLearner twin(3, std::vector<int>(8, 2));
  Learner& learner = twin;
  const std::array<int, 8> near5{1, 1, 1, 1, 0, 1, 1, 1};
  for (int k = 0; k < 30; ++k) {
    const PolicyVerdict& a = concrete.observe(near5.data(), 1);
    const LearnerVerdict& b = learner.observe(near5.data(), 1);
    CHECK(a.prior.kept == b.prior.kept);
    REQUIRE(b.sensors.size() == 8);
    for (int i = 0; i < 8; ++i) CHECK(a.sensors[i].kept == b.sensors[i].kept);
  }
  double x[3], y[3];
  concrete.posterior(near5.data(), x);
  learner.posterior(near5.data(), y);
  for (int b = 0; b < 3; ++b) CHECK(x[b] == y[b]);
  CHECK(learner.act(near5.data()) == 1);
  CHECK(learner.stored() == concrete.stored());
  CHECK(learner.type_name() == "PolicyLearner");
  CHECK(learner.sensors() == 8);
  const std::array<int, 8> bad{1, 1, 1, 1, 2, 1, 1, 1};
  CHECK_THROWS_WITH_AS(learner.observe(bad.data(), 0), doctest::Contains("state of sensor 4 = 2 is out of range"),
                       std::invalid_argument);
}

TEST_CASE("a preference learner has no sensor model: states ignored, Bel is the prior, act is the choice") {
  PreferenceLearner learner(3);
  Learner& contract = learner;
  CHECK(contract.sensors() == 0);
  for (int k = 0; k < 5; ++k) contract.observe(nullptr, 2);
  double bel[3];
  contract.posterior(nullptr, bel);
  for (int b = 0; b < 3; ++b) CHECK(bel[b] == learner.prior()[b]);
  CHECK(contract.act(nullptr) == 2);
  CHECK(contract.stored() == learner.store().total());
}

TEST_CASE("clone gives an independent learner with the same state") {
  PolicyLearner learner(3, std::vector<int>(8, 2));
  const std::array<int, 8> s{0, 1, 1, 1, 1, 1, 1, 1};
  for (int k = 0; k < 10; ++k) learner.observe(s.data(), 2);
  std::unique_ptr<Learner> copy = learner.clone();
  CHECK(copy->checkpoint_payload() == learner.checkpoint_payload());
  copy->observe(s.data(), 0);
  CHECK(copy->checkpoint_payload() != learner.checkpoint_payload());
}
