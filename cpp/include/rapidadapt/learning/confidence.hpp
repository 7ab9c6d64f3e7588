#pragma once
// Dirichlet degree of confidence and its exact change (design.md §4.1–§4.2, thesis Eq. 3.7-3.14).
//
// For Dirichlet parameters alpha (m >= 2, every alpha_k finite and > 0) and an integration limit
// u in (0, 0.5], behavior k's region is the simplex corner {w : w_k >= 1 - u}, and
//   C_k = P(w_k >= 1 - u) = 1 - I_{1-u}(a, b),   a = alpha_k, b = alpha_0 - alpha_k,
// since the marginal of w_k is Beta(a, b). Adding one datum of behavior j (alpha_j += 1) changes
// every C_k by one exact term (x = 1 - u):
//   k == j:  dC_j = + x^a (1-x)^b / (a B(a, b))
//   k != j:  dC_k = - x^a (1-x)^b / (b B(a, b))
// The changes are computed from that closed form in log space, never as a difference of two
// confidences: near C = 1 the difference loses every digit, the closed form none.
#include <Eigen/Core>

namespace rapidadapt {

using ConstVectorRef = Eigen::Ref<const Eigen::VectorXd>;
using VectorRef = Eigen::Ref<Eigen::VectorXd>;

// Throws std::invalid_argument naming the offending value and the allowed range.
void check_alpha(const ConstVectorRef& alpha);
void check_integration_limit(double u);
void check_behavior_index(int j, int m);

// log( x^a (1-x)^b / B(a, b) ) with x = 1 - u, accurate to a few ulps of the result's log for
// a, b up to 1e6 and beyond (saddle-point form: Loader's bd0 and Stirling remainders).
// Preconditions (unchecked): a > 0, b > 0, 0 < u <= 0.5.
double log_power_term(double a, double b, double u);

// C_k for every k. `out` must have alpha.size() entries.
void confidence(const ConstVectorRef& alpha, double u, VectorRef out);
Eigen::VectorXd confidence(const ConstVectorRef& alpha, double u);

// dC_k for every k when alpha_j -> alpha_j + 1. `out` must have alpha.size() entries.
// Allocation-free; validates nothing (use the checked overload at API boundaries).
void confidence_change_unchecked(const ConstVectorRef& alpha, int j, double u, VectorRef out);
void confidence_change(const ConstVectorRef& alpha, int j, double u, VectorRef out);
Eigen::VectorXd confidence_change(const ConstVectorRef& alpha, int j, double u);

}  // namespace rapidadapt
