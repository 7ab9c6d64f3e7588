#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include <boost/math/special_functions/beta.hpp>

#include "rapidadapt/learning/confidence.hpp"

using namespace rapidadapt;

namespace {
double rel(double got, double want) { return std::fabs(got - want) / std::fabs(want); }
}  // namespace

TEST_CASE("for alpha = (a, 1) and u = 1/2 the change is exactly 2^-(a+1), down to 1e-300") {
  // Beta(a, 1): C_0 = 1 - x^a, so adding a datum of 0 changes it by x^a u; of 1, C_1 = y^a... exact powers of two.
  for (int a : {1, 2, 7, 22, 100, 500, 997}) {
    Eigen::Vector2d alpha(a, 1.0);
    const Eigen::VectorXd d = confidence_change(alpha, 0, 0.5);
    const double want = std::ldexp(1.0, -(a + 1));
    CHECK(d[0] == doctest::Approx(want).epsilon(1e-13));
    CHECK(rel(d[0], want) < 1e-13);
    CHECK(rel(-d[1], want) < 1e-13);
  }
}

TEST_CASE("the closed form equals differences of the incomplete beta where they are well conditioned") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 400; ++trial) {
    const int m = 2 + static_cast<int>(rng() % 7);
    Eigen::VectorXd alpha(m);
    for (int k = 0; k < m; ++k) alpha[k] = 0.5 + 30.0 * unit(rng);
    const double u = 0.05 + 0.45 * unit(rng);
    const int j = static_cast<int>(rng() % static_cast<unsigned>(m));
    const Eigen::VectorXd before = confidence(alpha, u);
    Eigen::VectorXd after_alpha = alpha;
    after_alpha[j] += 1.0;
    const Eigen::VectorXd after = confidence(after_alpha, u);
    const Eigen::VectorXd change = confidence_change(alpha, j, u);
    for (int k = 0; k < m; ++k) {
      const double diff = after[k] - before[k];
      // Well conditioned: the difference keeps at least ~9 of its digits.
      if (std::fabs(diff) > 1e-7 * std::max(before[k], after[k])) CHECK(rel(change[k], diff) < 1e-8);
    }
    CHECK(change[j] > 0.0);
    for (int k = 0; k < m; ++k) {
      if (k != j) CHECK(change[k] < 0.0);
    }
  }
}

TEST_CASE("near C = 1 the closed form keeps the digits a difference loses") {
  Eigen::Vector3d alpha(400.0, 1.0, 1.0);
  const Eigen::VectorXd c = confidence(alpha, 0.5);
  const Eigen::VectorXd d = confidence_change(alpha, 0, 0.5);
  Eigen::Vector3d next = alpha;
  next[0] += 1.0;
  CHECK(confidence(next, 0.5)[0] - c[0] == 0.0);  // the subtraction has lost everything
  // Analytic: a = 400, b = 2, u = 1/2: x^a y^b / (a B(a, 2)) = 2^-(a+2) (a+1).
  CHECK(rel(d[0], std::ldexp(401.0, -402)) < 1e-13);
}

TEST_CASE("confidence is the Beta marginal tail and is invariant under permutation") {
  Eigen::Vector4d alpha(3.0, 1.5, 7.0, 2.0);
  const Eigen::VectorXd c = confidence(alpha, 0.3);
  for (int k = 0; k < 4; ++k) {
    const double a = alpha[k], b = alpha.sum() - a;
    CHECK(rel(c[k], boost::math::ibetac(a, b, 0.7L)) < 1e-12);
  }
  Eigen::Vector4d permuted(7.0, 2.0, 3.0, 1.5);
  const Eigen::VectorXd cp = confidence(permuted, 0.3);
  CHECK(cp[0] == c[2]);
  CHECK(cp[3] == c[1]);
  Eigen::Vector2d two(4.0, 9.0);
  CHECK(confidence(two, 0.5).sum() == doctest::Approx(1.0).epsilon(1e-15));  // disjoint halves cover the simplex
}

TEST_CASE("bad input is refused with a message naming the value and the allowed range") {
  Eigen::Vector3d alpha(1.0, 2.0, 3.0);
  Eigen::Vector3d negative(1.0, -2.0, 3.0);
  Eigen::Vector3d not_a_number(1.0, std::nan(""), 3.0);
  Eigen::VectorXd one(1);
  one << 1.0;
  CHECK_THROWS_WITH_AS(confidence_change(negative, 0, 0.5), doctest::Contains("alpha[1] = -2"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(confidence(not_a_number, 0.5), doctest::Contains("finite and > 0"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(confidence(alpha, 0.7), doctest::Contains("0 < u <= 0.5"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(confidence(alpha, 0.0), doctest::Contains("u = 0"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(confidence_change(alpha, 3, 0.5), doctest::Contains("[0, 3)"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(confidence_change(alpha, -1, 0.5), doctest::Contains("j = -1"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(confidence(one, 0.5), doctest::Contains("at least 2"), std::invalid_argument);
}
