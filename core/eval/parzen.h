// core/eval/parzen.h: the Gaussian Parzen-window log-likelihood of the SAAE paper
// (Table 1), after Goodfellow et al. and Denton et al.
//
// Given N generated samples g_i and test samples x (each flattened to d
// numbers), log p(x) = logsumexp_i(-|x - g_i|^2 / (2 s^2)) - log N
// - (d/2) log(2 pi s^2). Squared distances come from one float product per
// block of test and generated rows (|x|^2 + |g|^2 - 2 x.g, core/eval/cross_dots.h)
// with the squared norms and the log-sum-exp in double, so memory stays
// bounded by the block size whatever N is, and every bandwidth of a grid
// search reuses the same distance blocks. Threads take the test-row blocks
// (core/base/parallel.h); the result does not depend on their number.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace saae {

using RowMatrixXf = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct ParzenResult {
  double sigma = 0;    // bandwidth used
  double mean_ll = 0;  // mean log-likelihood of the test samples
  double std_error = 0;  // std / sqrt(n)
  std::vector<double> per_sample;  // log p(x_k) for each test sample
};

// Log-likelihood of each row of `test` under the Parzen window on the rows of
// `generated`, for every bandwidth in `sigmas` at once. Result[s] is for sigmas[s].
// block_rows: test and generated rows per distance block.
std::vector<ParzenResult> parzen_log_likelihood(const RowMatrixXf& test,
                                                const RowMatrixXf& generated,
                                                const std::vector<double>& sigmas,
                                                int block_rows = 256);

// Picks the bandwidth of `grid` with the best mean log-likelihood on
// `validation`, then evaluates `test` with it.
struct ParzenEvaluation {
  std::vector<ParzenResult> validation;  // one per grid entry
  ParzenResult test;
};
ParzenEvaluation parzen_evaluate(const RowMatrixXf& validation, const RowMatrixXf& test,
                                 const RowMatrixXf& generated, const std::vector<double>& grid);

// A log-spaced grid of n bandwidths from lo to hi.
std::vector<double> log_grid(double lo, double hi, int n);

// The median over the rows of `rows` of the Euclidean distance to the
// nearest row of `reference` (same width). Novelty (`saae eval`) divides
// this median for generated windows by the one for real test windows, both
// against the training windows: 1 means as new as unseen takes, near 0
// copies of the training set. Distances come from one float GEMM
// (|a|^2 + |b|^2 - 2 a.b, clamped at 0), blocked over `rows`.
double median_nearest_distance(const RowMatrixXf& rows, const RowMatrixXf& reference);

}  // namespace saae
