#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "rapidadapt/measures.hpp"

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
