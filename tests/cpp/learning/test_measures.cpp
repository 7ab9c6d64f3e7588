#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "rapidadapt/learning/measures.hpp"

using namespace rapidadapt;

TEST_CASE("adaptation counts ticks from the switch until the choice is the new label for good") {
  Eigen::VectorXi choice(10);
  choice << 0, 0, 0, 0, 1, 0, 1, 1, 1, 1;  // switch at 2; a false start at 4, for good from 6
  CHECK(adaptation_ticks(choice, 2, 10, 1) == 5);
  CHECK(adaptation_ticks(choice, 2, 10, 2) == -1);
  CHECK(adaptation_ticks(choice, 6, 10, 1) == 1);
  CHECK(ticks_to_reach(Eigen::VectorXd::LinSpaced(10, 0.0, 0.9), 2, 10, 0.5) == 4);
  Eigen::Array<bool, Eigen::Dynamic, 1> kept(10);
  kept << true, true, false, true, true, false, true, false, false, false;
  Eigen::VectorXi taught = Eigen::VectorXi::Constant(10, 1);
  CHECK(settle_ticks(kept, taught, 2, 10, 1) == 5);
  CHECK(rapidness(60.0, 0.6) == doctest::Approx(100.0));
  CHECK(rapidness(60.0, std::numeric_limits<double>::infinity()) == 0.0);
  CHECK_THROWS_AS(adaptation_ticks(choice, 5, 11, 1), std::invalid_argument);
  CHECK_THROWS_AS(rapidness(0.0, 1.0), std::invalid_argument);
}

TEST_CASE("policy adaptation counts only the ticks where the new and the old policy disagree") {
  // 0 forward everywhere but near obstacles; the new policy turns left (1) there, the old right (2).
  Eigen::VectorXi intended(12), alternative(12), predicted(12);
  intended << 0, 1, 0, 1, 0, 1, 0, 1, 0, 1, 0, 1;
  alternative << 0, 2, 0, 2, 0, 2, 0, 2, 0, 2, 0, 2;
  predicted << 0, 2, 0, 2, 0, 1, 0, 2, 0, 1, 0, 1;  // a false start at 5, for good from 9
  CHECK(policy_adaptation_ticks(predicted, intended, alternative, 0, 12, 1, 1.0) == 10);
  // Over windows of 3 informative ticks at 2/3 agreement it counts from the window starting at 5.
  CHECK(policy_adaptation_ticks(predicted, intended, alternative, 0, 12, 3, 0.66) == 6);
  Eigen::VectorXi wrong = Eigen::VectorXi::Constant(12, 2);
  CHECK(policy_adaptation_ticks(wrong, intended, alternative, 0, 12, 3, 0.95) == -1);
  CHECK(policy_adaptation_ticks(predicted, intended, intended, 0, 12, 3, 0.95) == -1);  // nothing informative
  CHECK_THROWS_AS(policy_adaptation_ticks(predicted, intended, alternative, 0, 12, 0, 0.95), std::invalid_argument);
}

TEST_CASE("a tie is not a choice: unique_argmax gives -1, and a tied tick does not count as adapted") {
  Eigen::VectorXd p(3);
  p << 0.2, 0.4, 0.4;
  CHECK(unique_argmax(p) == -1);
  p << 0.2, 0.5, 0.3;
  CHECK(unique_argmax(p) == 1);
  CHECK_THROWS_AS(unique_argmax(Eigen::VectorXd()), std::invalid_argument);
  // right (2) -> left (1) at tick 2; ticks 4 is an 11:11 tie, left for good from 5
  Eigen::Matrix<double, 8, 3> prior;
  prior << 0, 0, 1, 0, 0, 1, 0, .4, .6, 0, .45, .55, 0, .5, .5, 0, .55, .45, 0, .6, .4, 0, .7, .3;
  Eigen::VectorXi choice(8);
  for (int i = 0; i < 8; ++i) choice[i] = unique_argmax(prior.row(i).transpose());
  CHECK(choice[4] == -1);
  CHECK(adaptation_ticks(choice, 2, 8, 1) == 4);  // from tick 5, not from the tie at 4
}
