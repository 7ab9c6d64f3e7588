#pragma once
// Timing kernels for bench/: the loop runs inside C++, so a measurement holds no binding or
// interpreter overhead. Each returns nanoseconds per unit of work (stated per function) and
// folds every result into a sink so the optimiser cannot drop the work.
#include <Eigen/Core>

namespace rapidadapt {

using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// One evaluation = one row: (alpha_r, j_r, u) -> the full change vector dC (m entries), through
// confidence_change_unchecked. Runs all N rows `repeats` times; returns ns per row.
// Throws std::invalid_argument on bad alpha, j, u or repeats (checked once, before timing).
double time_confidence_change_ns(const Eigen::Ref<const RowMatrixXd>& alpha,
                                 const Eigen::Ref<const Eigen::VectorXi>& j, double u, int repeats);

// The sink of every kernel (a sum of the results); reading it keeps the work observable.
double timing_sink();

}  // namespace rapidadapt
