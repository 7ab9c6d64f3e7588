#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <stdexcept>
#include <utility>
#include <vector>

#include <boost/math/special_functions/beta.hpp>
#include <boost/multiprecision/cpp_bin_float.hpp>

#include "learning/confidence_vector.hpp"  // private (cpp/src): to force each evaluation path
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

namespace {

// dC_k in 50 decimal digits (Boost.Multiprecision), from x^a y^b / B(a, b) with lgamma: none of
// the library's evaluation paths.
using Big = boost::multiprecision::cpp_bin_float_50;
Big reference_change(const Eigen::VectorXd& alpha, int j, double u, int k) {
  Big total = 0;
  for (Eigen::Index i = 0; i < alpha.size(); ++i) total += Big(alpha[i]);
  const Big a = alpha[k], b = total - a, x = Big(1) - Big(u), y = Big(u);
  const Big log_term = a * log(x) + b * log(y) - (lgamma(a) + lgamma(b) - lgamma(total));
  return k == j ? exp(log_term) / a : -exp(log_term) / b;
}

// Checks every element of confidence_change(alpha, j, u) against the reference: within 1e-12
// relative, or below 1e-290 where the reference is below 1e-300. Returns the worst relative error
// and adds the elements compared to `checked`.
double check_change_against_reference(const Eigen::VectorXd& alpha, int j, double u, int& checked) {
  const Eigen::VectorXd change = confidence_change(alpha, j, u);
  double worst = 0.0;
  for (Eigen::Index k = 0; k < alpha.size(); ++k) {
    CAPTURE(k);
    const Big want = reference_change(alpha, j, u, static_cast<int>(k));
    if (abs(want) < Big(1e-300)) {
      CHECK(std::fabs(change[k]) < 1e-290);
      continue;
    }
    const double err = static_cast<double>(abs((Big(change[k]) - want) / want));
    worst = std::max(worst, err);
    CHECK(err < 1e-12);
    ++checked;
  }
  return worst;
}

// Restores the automatic choice of the vector copy when a test ends, whatever happens.
struct ForcedIsa {
  explicit ForcedIsa(detail::VectorIsa isa) : ok(detail::force_vector_isa(isa)) {}
  ~ForcedIsa() { detail::force_vector_isa(detail::VectorIsa::automatic); }
  bool ok;
};

}  // namespace

TEST_CASE("non-integer alpha: every evaluation path is within 1e-12 of a 50-digit reference over a grid") {
  // design.md §4.2: the vector path (both compiled copies) and the scalar log path it falls back
  // to, against Boost.Multiprecision, over tiny (2^-20), small non-integer, large (1e12) and mixed
  // alphas, C near 1 (one large alpha beside small ones), u from 1/2 down to 1e-8, m = 2..16.
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double us[] = {0.5, 0.3, 0.1, 1e-3, 1e-8};
  std::vector<std::pair<Eigen::VectorXd, int>> cases;
  for (int trial = 0; trial < 360; ++trial) {
    const int m = std::vector<int>{2, 3, 4, 5, 8, 16}[trial % 6];
    Eigen::VectorXd alpha(m);
    const int kind = trial / 6 % 6;
    for (int i = 0; i < m; ++i) {
      const double r = unit(rng);
      switch (kind) {
        case 0: alpha[i] = 1.0 + 30.0 * r; break;                           // a store's alphas, fractional
        case 1: alpha[i] = std::pow(10.0, -6.0 + 18.0 * r); break;          // 1e-6 .. 1e12
        case 2: alpha[i] = i == 0 ? 50.0 + 5e3 * r : 0.5 + 2.0 * r; break;  // C_0 near 1
        case 3: alpha[i] = std::ldexp(1.0, -20) * (1.0 + r); break;         // the smallest in the domain
        case 4: alpha[i] = 1e5 * (1.0 + r); break;                          // large, near the mode
        default: alpha[i] = std::floor(2000.0 * r) + 1.0; break;            // integers, total > 1024
      }
    }
    cases.emplace_back(alpha, static_cast<int>(rng() % static_cast<unsigned>(m)));
  }
  int checked = 0;
  for (const auto isa : {detail::VectorIsa::none, detail::VectorIsa::baseline, detail::VectorIsa::avx2}) {
    const ForcedIsa forced(isa);
    if (!forced.ok) continue;  // not on this CPU or build
    double worst = 0.0;
    for (size_t t = 0; t < cases.size(); ++t) {
      const auto& [alpha, j] = cases[t];
      CAPTURE(static_cast<int>(isa));
      CAPTURE(t);
      worst = std::max(worst, check_change_against_reference(alpha, j, us[t % 5], checked));
    }
    MESSAGE("vector isa " << static_cast<int>(isa) << ": worst relative error " << worst);
  }
  CHECK(checked > 1500);
}

TEST_CASE("the vector path declines what lies outside its domain, and the log path answers") {
  // Outside [2^-20, 2^50] (or u < 1e-270) the scalar log path runs: same answers to 1e-12.
  Eigen::Vector3d tiny(1e-9, 2.5, 3.5), huge(3e15, 3e15 + 12345.5, 7.25);
  for (const Eigen::Vector3d& alpha : {tiny, huge}) {
    for (int k = 0; k < 3; ++k) {
      const Eigen::VectorXd change = confidence_change(alpha, 1, 0.5);
      const Big want = reference_change(alpha, 1, 0.5, k);
      if (abs(want) >= Big(1e-300)) CHECK(static_cast<double>(abs((Big(change[k]) - want) / want)) < 1e-12);
    }
  }
  Eigen::Vector2d alpha(2.5, 0.5);
  const Eigen::VectorXd small_u = confidence_change(alpha, 0, 1e-280);
  const Big want = reference_change(alpha, 0, 1e-280, 0);  // about u^(1/2): 1e-140
  CHECK(static_cast<double>(abs((Big(small_u[0]) - want) / want)) < 1e-12);
  CHECK(std::fabs(small_u[1]) < 1e-290);  // about u^(5/2): far below the double range
}

TEST_CASE("integer alpha with 170 < alpha_0 <= 1024: the exact path is within 1e-12 of a 50-digit reference") {
  // design.md §4.2 path 2: every factor as m * 2^e, the powers from a ladder of f = x 2^-e in
  // [sqrt(1/2), sqrt(2)). The grid reaches both ends of the range (171 and 1024) and the changes
  // near 2^-1000, where the path hands over to the log path.
  std::mt19937_64 rng(1024);
  const double us[] = {0.5, 0.3, 0.1, 0.02, 1.0 / 3};
  std::vector<Eigen::VectorXd> cases;
  for (const auto& fixed : {std::vector<double>{1000, 1, 1}, {1020, 2, 2}, {990, 1, 1}, {1, 1023},
                            {512, 512}, {169, 1, 1}, {100, 50, 21}, {600, 400, 24}}) {
    cases.push_back(Eigen::Map<const Eigen::VectorXd>(fixed.data(), static_cast<Eigen::Index>(fixed.size())));
  }
  for (int trial = 0; trial < 300; ++trial) {
    const int m = 2 + trial % 5;
    const int total = 171 + static_cast<int>(rng() % 854);
    Eigen::VectorXd alpha = Eigen::VectorXd::Ones(m);
    for (int left = total - m; left > 0; --left) alpha[static_cast<Eigen::Index>(rng() % static_cast<unsigned>(m))] += 1.0;
    cases.push_back(alpha);
  }
  double worst = 0.0;
  int checked = 0;
  for (size_t t = 0; t < cases.size(); ++t) {
    const Eigen::VectorXd& alpha = cases[t];
    CAPTURE(t);
    const int j = static_cast<int>(t % static_cast<size_t>(alpha.size()));
    worst = std::max(worst, check_change_against_reference(alpha, j, us[t % 5], checked));
  }
  MESSAGE("exact path, 170 < alpha_0 <= 1024: worst relative error " << worst);
  CHECK(checked > 800);
}

TEST_CASE("the same alpha gives the same change, to 1e-12, whichever path computes it") {
  // Integer alpha take an exact path (alpha_0 <= 1024) or the vector path; the vector path
  // (both copies) accepts them too, so each can be checked against the other on the same alpha,
  // on both sides of alpha_0 = 170 and 1024.
  std::mt19937_64 rng(170);
  int compared = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int m = 2 + trial % 4;
    const int total = std::vector<int>{20, 170, 171, 600, 1024}[trial % 5];
    Eigen::VectorXd alpha = Eigen::VectorXd::Ones(m);
    for (int left = total - m; left > 0; --left) alpha[static_cast<Eigen::Index>(rng() % static_cast<unsigned>(m))] += 1.0;
    const int j = static_cast<int>(rng() % static_cast<unsigned>(m));
    const double u = std::vector<double>{0.5, 0.3, 0.05}[trial % 3];
    const Eigen::VectorXd exact = confidence_change(alpha, j, u);
    for (const auto isa : {detail::VectorIsa::baseline, detail::VectorIsa::avx2}) {
      const ForcedIsa forced(isa);
      if (!forced.ok) continue;
      Eigen::VectorXd vector(m);
      REQUIRE(detail::confidence_change_vector(alpha.data(), m, j, u, vector.data()));
      for (int k = 0; k < m; ++k) {
        CAPTURE(trial);
        CAPTURE(k);
        if (std::fabs(exact[k]) < 1e-290) continue;  // the log path's, and below the double range's digits
        CHECK(rel(vector[k], exact[k]) < 1e-12);
        ++compared;
      }
    }
  }
  CHECK(compared > 1000);
}

TEST_CASE("permuting the other components permutes their changes and leaves the observed one") {
  // One alpha per evaluation path: exact plain (alpha_0 <= 170), exact scaled (<= 1024), and the
  // vector path (non-integer; integer with alpha_0 > 1024).
  const auto close = [](double got, double want) { return got == want || rel(got, want) < 1e-13; };  // 0 = 0
  const std::vector<Eigen::Vector4d> alphas = {{7, 3, 12, 1}, {300, 41, 2, 500}, {7.25, 30.5, 1.75, 900.5},
                                               {20000, 3, 55555, 1234}};
  for (const auto& alpha : alphas) {
    for (const double u : {0.5, 0.2}) {
      const Eigen::VectorXd change = confidence_change(alpha, 1, u);
      const int others[3] = {0, 2, 3};
      std::array<int, 3> order = {0, 1, 2};
      do {  // every permutation of the components k != j = 1
        Eigen::Vector4d permuted = alpha;
        for (int i = 0; i < 3; ++i) permuted[others[i]] = alpha[others[order[i]]];
        const Eigen::VectorXd pc = confidence_change(permuted, 1, u);
        CAPTURE(alpha.transpose());
        CHECK(close(pc[1], change[1]));
        for (int i = 0; i < 3; ++i) CHECK(close(pc[others[i]], change[others[order[i]]]));
      } while (std::next_permutation(order.begin(), order.end()));
    }
  }
}
