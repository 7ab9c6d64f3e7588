#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "rapidadapt/learning/policy_learner.hpp"
#include "rapidadapt/learning/preference_learner.hpp"

using namespace rapidadapt;

TEST_CASE("the preference learner's prior follows its store with either estimator") {
  PreferenceLearner mean(3), ml(3, SignificanceConfig{1e-6, 0.5, Criterion::decision, true, Forget::on_switch, 0, Estimator::ml});
  CHECK(ml.prior()[0] == doctest::Approx(1.0 / 3));  // uniform while empty
  for (int i = 0; i < 100; ++i) {
    mean.observe(1);
    ml.observe(1);
  }
  CHECK(mean.prior()[1] == doctest::Approx(23.0 / 25.0));
  CHECK(ml.prior()[1] == 1.0);
  CHECK(mean.choice() == 1);
  Eigen::VectorXi seq(3);
  seq << 0, 1, 7;
  const Eigen::VectorXd before = mean.counts();
  CHECK_THROWS_AS(mean.observe_sequence(seq), std::invalid_argument);
  CHECK(mean.counts() == before);  // a bad datum late in a sequence changes nothing
}

namespace {

// Bel(B | s) by the product formula, straight from the stores' counts (independent of the learner's caches).
Eigen::VectorXd brute_force_posterior(const PolicyLearner& l, const std::vector<int>& s) {
  const int m = l.behaviors();
  Eigen::VectorXd bel(m);
  const Eigen::VectorXd& n = l.prior_store().counts();
  for (int b = 0; b < m; ++b) {
    double p = (1.0 + n[b]) / (m + n.sum());
    for (int i = 0; i < l.sensors(); ++i) {
      const int card = l.sensor_states()[static_cast<std::size_t>(i)];
      double row = 0.0;
      for (int d = 0; d < card; ++d) row += l.store(i, d).counts()[b];
      p *= (1.0 + l.store(i, s[static_cast<std::size_t>(i)]).counts()[b]) / (card + row);
    }
    bel[b] = p;
  }
  return bel / bel.sum();
}

}  // namespace

TEST_CASE("policy learner: CPT rows sum to one, posterior equals brute force, batch equals per row") {
  const std::vector<int> cards{2, 3, 2, 4, 2};
  for (const KeepingRule& rule : {KeepingRule{SignificanceConfig{}}, KeepingRule{KeepAll{}}, KeepingRule{Window{15}},
                                  KeepingRule{Forgetting{0.97}}}) {
    PolicyLearner learner(3, cards, rule);
    std::mt19937 rng(3);
    RowMatrixXi states(400, 5);
    Eigen::VectorXi behaviors(400);
    for (int r = 0; r < 400; ++r) {
      for (int i = 0; i < 5; ++i) states(r, i) = static_cast<int>(rng() % static_cast<unsigned>(cards[static_cast<std::size_t>(i)]));
      behaviors[r] = states(r, 0) == 0 ? 1 : (states(r, 3) >= 2 ? 2 : 0);  // a policy with some structure
      if (r > 200) behaviors[r] = (behaviors[r] + 1) % 3;                    // and a switch
    }
    const PolicyTrace trace = learner.observe_sequence(states, behaviors);
    for (int i = 0; i < 5; ++i) {
      const RowMatrixXd& cpt = learner.cpt(i);
      CHECK(cpt.rows() == 3);
      CHECK(cpt.cols() == cards[static_cast<std::size_t>(i)]);
      for (int b = 0; b < 3; ++b) CHECK(cpt.row(b).sum() == doctest::Approx(1.0).epsilon(1e-14));
    }
    const RowMatrixXd batch = learner.posterior_batch(states);
    for (int r = 0; r < 400; r += 7) {
      std::vector<int> s(states.row(r).data(), states.row(r).data() + 5);
      Eigen::VectorXd one(3);
      learner.posterior(s.data(), one.data());
      CHECK((batch.row(r).transpose() - one).cwiseAbs().maxCoeff() == 0.0);
      CHECK(one.sum() == doctest::Approx(1.0).epsilon(1e-14));
      if (std::holds_alternative<SignificanceConfig>(rule) || std::holds_alternative<KeepAll>(rule)) {
        CHECK((one - brute_force_posterior(learner, s)).cwiseAbs().maxCoeff() < 1e-14);
      }
      Eigen::Index best;
      one.maxCoeff(&best);
      CHECK(learner.act(s.data()) == best);
    }
    CHECK(trace.posterior.rows() == 400);
  }
}

TEST_CASE("soft evidence with one-hot likelihoods equals hard evidence") {
  PolicyLearner learner(3, {2, 2, 3});
  const int s1[] = {0, 1, 2}, s2[] = {1, 1, 0};
  for (int i = 0; i < 50; ++i) {
    learner.observe(s1, 1);
    learner.observe(s2, 2);
  }
  std::vector<Eigen::VectorXd> lambdas{Eigen::Vector2d(1, 0), Eigen::Vector2d(0, 1), Eigen::Vector3d(0, 0, 1)};
  Eigen::VectorXd hard(3);
  learner.posterior(s1, hard.data());
  CHECK((learner.posterior_soft(lambdas) - hard).cwiseAbs().maxCoeff() < 1e-15);
  lambdas[2] = Eigen::Vector3d(1, 1, 1);  // uninformative: sensor 2 drops out
  CHECK(learner.posterior_soft(lambdas).sum() == doctest::Approx(1.0));
}

TEST_CASE("per-proposition stores stay bounded while one policy is taught") {
  PolicyLearner learner(3, std::vector<int>(8, 2));
  std::mt19937 rng(11);
  auto teach = [&](int n) {
    for (int t = 0; t < n; ++t) {
      int s[8];
      for (int& v : s) v = static_cast<int>(rng() % 2);
      learner.observe(s, s[4] == 0 ? 1 : 0);  // "avoid": turn left when sensor 5 is near
    }
  };
  teach(20 * 60);
  const double after_minute = learner.stored();
  teach(20 * 600);
  CHECK(learner.stored() <= after_minute + 2.0);
}

TEST_CASE("policy learner bad input") {
  CHECK_THROWS_WITH_AS(PolicyLearner(3, {}), doctest::Contains("at least one sensor"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(PolicyLearner(3, {2, 1}), doctest::Contains("sensor_states[1] = 1"), std::invalid_argument);
  PolicyLearner learner(3, {2, 2});
  const int bad[] = {0, 2};
  CHECK_THROWS_WITH_AS(learner.observe(bad, 0), doctest::Contains("sensor 1 = 2"), std::invalid_argument);
  const int good[] = {0, 1};
  CHECK_THROWS_WITH_AS(learner.observe(good, 3), doctest::Contains("[0, 3)"), std::invalid_argument);
  CHECK_THROWS_AS(learner.cpt(2), std::invalid_argument);
  CHECK_THROWS_AS(learner.store(0, 2), std::invalid_argument);
}

#include "rapidadapt/network/belief_network.hpp"

TEST_CASE("the learner's fast posterior equals the general belief-network engine to 1e-12") {
  const std::vector<int> cards{2, 3, 2, 2, 4, 2, 2, 2};
  PolicyLearner learner(3, cards);
  std::mt19937 rng(17);
  std::vector<std::vector<int>> seen;
  for (int t = 0; t < 3000; ++t) {
    std::vector<int> s(cards.size());
    for (std::size_t i = 0; i < s.size(); ++i) s[i] = static_cast<int>(rng() % static_cast<unsigned>(cards[i]));
    const int b = t < 1500 ? (s[4] >= 2 ? 1 : 0) : (s[0] == 0 ? 2 : 0);
    learner.observe(s.data(), b);
    if (t % 97 == 0) seen.push_back(s);
  }
  BeliefNetwork fast = learner.to_network();
  BeliefNetwork general = learner.to_network();
  general.set_fast_path(false);
  for (const auto& s : seen) {
    Eigen::VectorXd ours(3);
    learner.posterior(s.data(), ours.data());
    for (BeliefNetwork* net : {&fast, &general}) {
      net->clear_evidence();
      for (std::size_t i = 0; i < s.size(); ++i) net->set_evidence("S" + std::to_string(i + 1), s[i]);
      const Eigen::VectorXd bel = net->belief("B");
      CHECK((bel - ours).cwiseAbs().maxCoeff() < 1e-12);
    }
  }
}
