#include "rapidadapt/confidence.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <boost/math/special_functions/beta.hpp>

namespace rapidadapt {
namespace {

constexpr double kLogSqrt2Pi = 0.918938533204672741780329736406;  // log(sqrt(2 pi))

// Exact sum of two doubles as hi + lo (Knuth's TwoSum).
inline void two_sum(double a, double b, double& hi, double& lo) {
  hi = a + b;
  const double bb = hi - a;
  lo = (a - (hi - bb)) + (b - bb);
}

// Stirling remainder delta(z) = lgamma(z) - [(z - 1/2) log z - z + log sqrt(2 pi)].
// Small integers (the usual alpha = 1 + count) come from a table built in long double.
double stirling_remainder(double z) {
  static const std::array<double, 16> table = [] {
    std::array<double, 16> t{};
    for (int n = 1; n < 16; ++n) {
      const long double x = n;
      t[n] = static_cast<double>(std::lgamma(x) - ((x - 0.5L) * std::log(x) - x) -
                                 0.918938533204672741780329736406L);
    }
    return t;
  }();
  if (z > 15.0) {
    const double z2 = 1.0 / (z * z);
    constexpr double s0 = 1.0 / 12, s1 = 1.0 / 360, s2 = 1.0 / 1260, s3 = 1.0 / 1680,
                     s4 = 1.0 / 1188, s5 = 691.0 / 360360, s6 = 1.0 / 156;
    return (s0 - (s1 - (s2 - (s3 - (s4 - (s5 - s6 * z2) * z2) * z2) * z2) * z2) * z2) / z;
  }
  if (z == std::floor(z) && z >= 1.0) return table[static_cast<int>(z)];
  return std::lgamma(z) - ((z - 0.5) * std::log(z) - z) - kLogSqrt2Pi;
}

// Loader's deviance term bd0(k, mu) = k log(k / mu) + mu - k >= 0, given mu and diff = k - mu
// both to working precision. Near k = mu the direct formula cancels; the series in
// v = diff / (k + mu) does not. Far from it, log(k / mu) keeps its digits even when mu << k.
// The series has only positive terms; it is used out to |v| < 1/2 (at most ~26 terms), where the
// direct formula would still cancel a decimal digit.
double deviance(double k, double mu, double diff) {
  double v = diff / (k + mu);
  if (std::fabs(v) < 0.5) {
    double sum = diff * v;
    double term_factor = 2.0 * k * v;
    v *= v;
    for (int i = 1; i < 1000; ++i) {
      term_factor *= v;
      const double next = sum + term_factor / (2 * i + 1);
      if (next == sum) return next;
      sum = next;
    }
    return sum;
  }
  return k * std::log(k / mu) - diff;
}

std::string format_number(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

}  // namespace

void check_alpha(const ConstVectorRef& alpha) {
  if (alpha.size() < 2) {
    throw std::invalid_argument("alpha has " + std::to_string(alpha.size()) +
                                " entries; a Dirichlet over behaviors needs at least 2");
  }
  for (Eigen::Index k = 0; k < alpha.size(); ++k) {
    const double a = alpha[k];
    if (!std::isfinite(a) || a <= 0.0) {
      throw std::invalid_argument("alpha[" + std::to_string(k) + "] = " + format_number(a) +
                                  " is not allowed: every alpha must be finite and > 0");
    }
  }
}

void check_integration_limit(double u) {
  if (!(u > 0.0 && u <= 0.5)) {
    throw std::invalid_argument("u = " + format_number(u) +
                                " is out of range: the integration limit u must satisfy 0 < u <= 0.5");
  }
}

void check_behavior_index(int j, int m) {
  if (j < 0 || j >= m) {
    throw std::invalid_argument("behavior j = " + std::to_string(j) + " is out of range: j must be in [0, " +
                                std::to_string(m) + ") for m = " + std::to_string(m) + " behaviors");
  }
}

double log_power_term(double a, double b, double u) {
  // log[x^a y^b / B(a,b)] = -bd0(a, c x) - bd0(b, c y) + log sqrt(a b / (2 pi c))
  //                         + delta(c) - delta(a) - delta(b),   c = a + b, y = u, x = 1 - u.
  // Only b - c u needs care: c and c u are carried as double-doubles so that difference is exact
  // to working precision, and a - c x = -(b - c u) follows from c x + c u = a + b.
  double c, c_lo;
  two_sum(a, b, c, c_lo);
  const double cu = c * u;
  const double cu_lo = std::fma(c, u, -cu) + c_lo * u;
  const double d = (b - cu) - cu_lo;  // b - c u
  const double cx = (c - cu) + (c_lo - cu_lo);
  const double prefactor = 0.5 * (std::log(a) + std::log(b) - std::log(c)) - kLogSqrt2Pi;
  return prefactor + stirling_remainder(c) - stirling_remainder(a) - stirling_remainder(b) -
         deviance(a, cx, -d) - deviance(b, cu + cu_lo, d);
}

void confidence(const ConstVectorRef& alpha, double u, VectorRef out) {
  check_alpha(alpha);
  check_integration_limit(u);
  const double total = alpha.sum();
  for (Eigen::Index k = 0; k < alpha.size(); ++k) {
    // C_k = 1 - I_{1-u}(a, b) = I_u(b, a): evaluated directly, so a small C keeps its digits.
    const double b = total - alpha[k];
    out[k] = boost::math::ibeta(b, alpha[k], u);
  }
}

Eigen::VectorXd confidence(const ConstVectorRef& alpha, double u) {
  Eigen::VectorXd out(alpha.size());
  confidence(alpha, u, out);
  return out;
}

void confidence_change_unchecked(const ConstVectorRef& alpha, int j, double u, VectorRef out) {
  // b_k = alpha_0 - alpha_k from a compensated total, so non-integer alphas lose nothing either.
  double total = 0.0, total_lo = 0.0;
  for (Eigen::Index k = 0; k < alpha.size(); ++k) {
    double lo;
    two_sum(total, alpha[k], total, lo);
    total_lo += lo;
  }
  for (Eigen::Index k = 0; k < alpha.size(); ++k) {
    const double a = alpha[k];
    double rest, rest_lo;
    two_sum(total, -a, rest, rest_lo);
    const double b = rest + (rest_lo + total_lo);
    const double log_term = log_power_term(a, b, u);
    out[k] = (k == j) ? std::exp(log_term - std::log(a)) : -std::exp(log_term - std::log(b));
  }
}

void confidence_change(const ConstVectorRef& alpha, int j, double u, VectorRef out) {
  check_alpha(alpha);
  check_integration_limit(u);
  check_behavior_index(j, static_cast<int>(alpha.size()));
  confidence_change_unchecked(alpha, j, u, out);
}

Eigen::VectorXd confidence_change(const ConstVectorRef& alpha, int j, double u) {
  Eigen::VectorXd out(alpha.size());
  confidence_change(alpha, j, u, out);
  return out;
}

}  // namespace rapidadapt
