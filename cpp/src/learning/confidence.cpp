#include "rapidadapt/learning/confidence.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <boost/math/special_functions/beta.hpp>

#include "learning/confidence_vector.hpp"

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
struct OddReciprocals {
  std::array<double, 64> value{};
  OddReciprocals() {
    for (int i = 0; i < 64; ++i) value[i] = 1.0 / (2 * i + 1);
  }
};

double deviance(double k, double mu, double diff) {
  static const OddReciprocals odd;  // 1/(2i+1): a multiply per term instead of a division
  double v = diff / (k + mu);
  if (std::fabs(v) < 0.5) {
    double sum = diff * v;
    double term_factor = 2.0 * k * v;
    v *= v;
    for (int i = 1; i < 1000; ++i) {
      term_factor *= v;
      const double next = sum + term_factor * (i < 64 ? odd.value[i] : 1.0 / (2 * i + 1));
      if (next == sum) return next;
      sum = next;
    }
    return sum;
  }
  return k * std::log(k / mu) - diff;
}

// Fast path for the usual case, alpha = 1 + integer counts with alpha_0 <= kMaxIntegerTotal: then
// 1 / B(a, b) = (c-1)! / ((a-1)! (b-1)!) exactly, and x^a y^b by binary powering, with no log or
// exp. Up to alpha_0 = 170 (a bounded store: the common case) plain doubles suffice; beyond, up to
// 1024, the factorials are held as m * 2^e (m in [1, 2)) and the powers as f^n 2^(e n) with f in
// [sqrt(1/2), sqrt(2)), so that neither 1024! nor 2^-1024 leaves the double range. Each factor
// is within a few ulps; x = 1 - u is rounded once and the squarings double its error, which
// costs about 2 a eps: at most ~3e-13 relative at alpha_0 = 1024, inside the 1e-12 the tests
// demand.
constexpr int kMaxIntegerTotal = 1024;
constexpr int kLadderLevels = 11;  // exponents below 2^11
static_assert(kMaxIntegerTotal < (1 << kLadderLevels), "the ladder must cover every exponent");

struct Scaled {
  double m = 1.0;  // in [1, 2)
  int e = 0;
};

// v = m * 2^e for a positive normal v, by bit manipulation (frexp is a library call).
inline Scaled split(double v) {
  std::uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  const int e = static_cast<int>((bits >> 52) & 0x7ff) - 1023;
  bits = (bits & 0x800fffffffffffffULL) | (std::uint64_t{1023} << 52);
  Scaled s;
  std::memcpy(&s.m, &bits, sizeof bits);
  s.e = e;
  return s;
}

// 2^e for a normal exponent (-1022 <= e <= 1023), by bit manipulation (ldexp is a library call).
inline double power_of_two(int e) {
  const std::uint64_t bits = static_cast<std::uint64_t>(e + 1023) << 52;
  double v;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

// n! and 1/n! up to kMaxPlainTotal as doubles (170! is the largest finite one), and up to
// kMaxIntegerTotal as m * 2^e.
constexpr int kMaxPlainTotal = 170;

struct Factorials {
  std::array<Scaled, kMaxIntegerTotal + 1> value{}, inverse{};
  std::array<double, kMaxPlainTotal + 1> plain{}, plain_inverse{};
  Factorials() {
    long double m = 1.0L;  // n! = m * 2^e, renormalised each step so any long double suffices
    int e = 0;
    for (int n = 0; n <= kMaxIntegerTotal; ++n) {
      if (n > 0) {
        int step;
        m = std::frexp(m * n, &step);
        e += step;
      }
      value[n] = split_long(m, e);
      inverse[n] = split_long(1.0L / m, -e);
      if (n <= kMaxPlainTotal) {
        plain[n] = std::ldexp(value[n].m, value[n].e);
        plain_inverse[n] = std::ldexp(inverse[n].m, inverse[n].e);
      }
    }
  }
  static Scaled split_long(long double m, int e) {
    int step;
    const long double mant = std::frexp(m, &step);  // in [0.5, 1)
    Scaled s = split(static_cast<double>(mant * 2.0L));
    s.e += e + step - 1;
    return s;
  }
};

const Factorials& factorials() {
  static const Factorials table;
  return table;
}

// x^n for 0 <= n < 256 as a product of the squares x^(2^i) selected by the bits of n. The squares
// are shared by every element of a change vector, and the selection is a table load rather than a
// branch (the bits of counts are unpredictable). Plain doubles: for alpha_0 <= kMaxPlainTotal.
class PowerLadder {
 public:
  explicit PowerLadder(double x) {
    for (int i = 0; i < kBits; ++i) {
      pick_[i][0] = 1.0;
      pick_[i][1] = x;
      x *= x;
    }
  }
  double operator()(unsigned n) const {
    double even = 1.0, odd = 1.0;
    for (int i = 0; i < kBits; i += 2) {
      even *= pick_[i][(n >> i) & 1u];
      odd *= pick_[i + 1][(n >> (i + 1)) & 1u];
    }
    return even * odd;
  }

 private:
  static constexpr int kBits = 8;
  double pick_[kBits][2];
};

// The same for kMaxPlainTotal < alpha_0 <= kMaxIntegerTotal, where x^(2^i) would leave the double
// range. x = f 2^e with f in [sqrt(1/2), sqrt(2)): then f^n for n <= kMaxIntegerTotal lies within
// 2^+-512, so every square and partial product of f is a plain double, and x^n = f^n 2^(e n).
// Scaling by a power of two commutes with rounding inside the normal range, so each f^n has the
// significand of the ladder of m * 2^e pairs this replaced (the same squares, multiplied in the
// same order), at a third of its instructions: no renormalisation, no exponent per square.
class BalancedPowerLadder {
 public:
  explicit BalancedPowerLadder(double x) {
    Scaled s = split(x);
    if (s.m > 1.4142135623730951) {
      s.m *= 0.5;
      s.e += 1;
    }
    exponent_ = s.e;
    double f = s.m;
    for (int i = 0; i < kLadderLevels; ++i) {
      pick_[i][0] = 1.0;
      pick_[i][1] = f;
      f *= f;
    }
  }
  // f^n, the squares multiplied in increasing order (a factor 1 where a bit is 0: exact).
  double mantissa(unsigned n) const {
    double r = 1.0;
    for (int i = 0; i < kLadderLevels; ++i) r *= pick_[i][(n >> i) & 1u];
    return r;
  }
  int exponent(unsigned n) const { return exponent_ * static_cast<int>(n); }

 private:
  int exponent_ = 0;
  double pick_[kLadderLevels][2];
};

// True when every alpha is an integer and their sum is at most kMaxIntegerTotal.
bool small_integer_alphas(const ConstVectorRef& alpha, int& total) {
  total = 0;
  for (Eigen::Index k = 0; k < alpha.size(); ++k) {
    const double a = alpha[k];
    if (!(a >= 1.0 && a <= kMaxIntegerTotal)) return false;  // also keeps the table indices valid
    const int n = static_cast<int>(a);
    if (n != a) return false;
    total += n;
  }
  return total <= kMaxIntegerTotal;
}

// Below 2^kSmallestExponent a result would be subnormal and lose digits; the log path takes over.
constexpr int kSmallestExponent = -1000;

// log_power_term with log(a) and log(b) given, so that the caller reuses them for the division.
// b may carry a low part b_lo (b + b_lo exactly): it matters in b - c u, see below.
double log_power_term_with_logs(double a, double b, double log_a, double log_b, double u, double b_lo = 0.0) {
  // log[x^a y^b / B(a,b)] = -bd0(a, c x) - bd0(b, c y) + log sqrt(a b / (2 pi c))
  //                         + delta(c) - delta(a) - delta(b),   c = a + b, y = u, x = 1 - u.
  // Only b - c u needs care: b, c and c u are carried as double-doubles so that difference is
  // exact to working precision (rounding b alone would cost 1e-16 sqrt(5000 c) relative where the
  // change is near 1e-300: 4e-12 at c = 1e6), and a - c x = -(b - c u) follows from c x + c u = a + b.
  double c, c_lo;
  two_sum(a, b, c, c_lo);
  c_lo += b_lo;
  const double cu = c * u;
  const double cu_lo = std::fma(c, u, -cu) + c_lo * u;
  const double d = ((b - cu) + b_lo) - cu_lo;  // b - c u
  const double cx = (c - cu) + (c_lo - cu_lo);
  const double prefactor = 0.5 * (log_a + log_b - std::log(c)) - kLogSqrt2Pi;
  return prefactor + stirling_remainder(c) - stirling_remainder(a) - stirling_remainder(b) -
         deviance(a, cx, -d) - deviance(b, cu + cu_lo, d);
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
  if (!std::isfinite(alpha.sum())) {
    throw std::invalid_argument("the alphas sum to infinity (in double): their total must be finite, at most about 1.8e308");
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

double log_power_term(double a, double b, double u) { return log_power_term_with_logs(a, b, std::log(a), std::log(b), u); }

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

namespace {

// dC_k on the log path (any alpha): b_k = alpha_0 - alpha_k from a compensated total, kept as a
// double-double, so non-integer alphas lose nothing either.
double log_path_change(double a, double b, bool observed, double u, double b_lo = 0.0) {
  const double log_a = std::log(a), log_b = std::log(b);
  const double log_term = log_power_term_with_logs(a, b, log_a, log_b, u, b_lo);
  return observed ? std::exp(log_term - log_a) : -std::exp(log_term - log_b);
}

void change_by_logs(const ConstVectorRef& alpha, int j, double u, VectorRef out) {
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
    double b, b_lo;  // b = alpha_0 - a exactly, as a double-double
    two_sum(rest, rest_lo + total_lo, b, b_lo);
    out[k] = log_path_change(a, b, k == j, u, b_lo);
  }
}

// k == j: x^a y^b (c-1)! / (a! (b-1)!);  k != j: -x^a y^b (c-1)! / ((a-1)! b!).
// Below kSmallestPowerProduct x^a y^b could lose digits to subnormals; the log path takes over.
constexpr double kSmallestPowerProduct = 1e-280;

void change_by_plain_factorials(const ConstVectorRef& alpha, int total, int j, double u, VectorRef out) {
  const Factorials& f = factorials();
  const PowerLadder x_power(1.0 - u), u_power(u);
  const double top = f.plain[total - 1];
  for (Eigen::Index k = 0; k < alpha.size(); ++k) {
    const int a = static_cast<int>(alpha[k]), b = total - a;
    const double powers = x_power(static_cast<unsigned>(a)) * u_power(static_cast<unsigned>(b));
    const int other = k != j;  // unpredictable: selected by arithmetic, not by a branch
    if (powers < kSmallestPowerProduct) {
      out[k] = log_path_change(a, b, other == 0, u);
    } else {
      out[k] = powers * (top * f.plain_inverse[a - other]) * f.plain_inverse[b - 1 + other] * (1.0 - 2.0 * other);
    }
  }
}

void change_by_scaled_factorials(const ConstVectorRef& alpha, int total, int j, double u, VectorRef out) {
  const Factorials& f = factorials();
  const BalancedPowerLadder x_power(1.0 - u), u_power(u);
  const Scaled& top = f.value[total - 1];
  for (Eigen::Index k = 0; k < alpha.size(); ++k) {
    const unsigned a = static_cast<unsigned>(alpha[k]), b = static_cast<unsigned>(total) - a;
    // k == j is unpredictable (j is the offered datum): selected by arithmetic, not by a branch.
    const unsigned other = k != j;
    const Scaled& da = f.inverse[a - other];
    const Scaled& db = f.inverse[b - 1 + other];
    // |log2| of the power product is at most (a + b) / 2 <= 512 and every mantissa is in [1, 2):
    // the product is a normal double, split once more into m * 2^e.
    const Scaled product =
        split(((x_power.mantissa(a) * u_power.mantissa(b)) * top.m) * (da.m * db.m));
    const int e = product.e + x_power.exponent(a) + u_power.exponent(b) + top.e + da.e + db.e;
    if (e < kSmallestExponent) {
      out[k] = log_path_change(a, b, other == 0, u);
      continue;
    }
    // The change is below 1, so e <= 0 and 2^e is a normal double; the sign is exact.
    out[k] = (product.m * power_of_two(e)) * (1.0 - 2.0 * other);
  }
}

}  // namespace

void confidence_change_unchecked(const ConstVectorRef& alpha, int j, double u, VectorRef out) {
  int total = 0;
  // split() needs normal numbers: a subnormal u (allowed, if odd) takes the log path.
  if (u >= std::numeric_limits<double>::min() && small_integer_alphas(alpha, total)) {
    if (total <= kMaxPlainTotal) {
      change_by_plain_factorials(alpha, total, j, u, out);
    } else {
      change_by_scaled_factorials(alpha, total, j, u, out);
    }
  } else if (!detail::confidence_change_vector(alpha.data(), static_cast<int>(alpha.size()), j, u, out.data())) {
    change_by_logs(alpha, j, u, out);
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
