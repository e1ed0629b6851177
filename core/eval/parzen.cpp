#include "core/eval/parzen.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "core/base/error.h"
#include "core/eval/metrics.h"

namespace saae {

std::vector<ParzenResult> parzen_log_likelihood(const RowMatrixXf& test, const RowMatrixXf& generated,
                                                const std::vector<double>& sigmas, int block_rows) {
  if (test.cols() != generated.cols())
    throw Error("parzen: test and generated samples differ in dimension");
  if (generated.rows() == 0) throw Error("parzen: no generated samples");
  const Eigen::Index n = test.rows(), N = generated.rows(), d = test.cols();
  const int S = static_cast<int>(sigmas.size());
  // Running log-sum-exp per (sigma, test row): the maximum and the scaled sum.
  std::vector<double> run_max(static_cast<size_t>(S) * n, -std::numeric_limits<double>::infinity());
  std::vector<double> run_sum(static_cast<size_t>(S) * n, 0.0);
  const Eigen::VectorXf g_sq = generated.rowwise().squaredNorm();
  const Eigen::VectorXf x_sq = test.rowwise().squaredNorm();
  Eigen::MatrixXf dots;  // (test block, generated block)
  std::vector<double> inv2s2(S);
  for (int s = 0; s < S; ++s) inv2s2[s] = 1.0 / (2.0 * sigmas[s] * sigmas[s]);

  for (Eigen::Index i0 = 0; i0 < n; i0 += block_rows) {
    const Eigen::Index bi = std::min<Eigen::Index>(block_rows, n - i0);
    for (Eigen::Index j0 = 0; j0 < N; j0 += block_rows) {
      const Eigen::Index bj = std::min<Eigen::Index>(block_rows, N - j0);
      // The product runs on Eigen's threads; the log-sum-exp updates below
      // are split over test rows, each owned by one thread.
      dots.noalias() = test.middleRows(i0, bi) * generated.middleRows(j0, bj).transpose();
#pragma omp parallel for schedule(static) num_threads(Eigen::nbThreads())
      for (Eigen::Index a = 0; a < bi; ++a) {
        for (Eigen::Index b = 0; b < bj; ++b) {
          // Rounding can make the expanded distance slightly negative.
          const double dist = std::max(
              0.0, double(x_sq[i0 + a]) + double(g_sq[j0 + b]) - 2.0 * double(dots(a, b)));
          for (int s = 0; s < S; ++s) {
            const double e = -dist * inv2s2[s];
            double& m = run_max[static_cast<size_t>(s) * n + i0 + a];
            double& sum = run_sum[static_cast<size_t>(s) * n + i0 + a];
            if (e > m) {
              sum = sum * std::exp(m - e) + 1.0;
              m = e;
            } else {
              sum += std::exp(e - m);
            }
          }
        }
      }
    }
  }

  std::vector<ParzenResult> out(S);
  for (int s = 0; s < S; ++s) {
    ParzenResult& r = out[s];
    r.sigma = sigmas[s];
    r.per_sample.resize(n);
    const double norm = std::log(double(N)) + 0.5 * double(d) * std::log(2.0 * M_PI * sigmas[s] * sigmas[s]);
    double total = 0;
    for (Eigen::Index k = 0; k < n; ++k) {
      const size_t idx = static_cast<size_t>(s) * n + k;
      r.per_sample[k] = run_max[idx] + std::log(run_sum[idx]) - norm;
      total += r.per_sample[k];
    }
    r.mean_ll = n ? total / double(n) : 0.0;
    double var = 0;
    for (double v : r.per_sample) var += (v - r.mean_ll) * (v - r.mean_ll);
    r.std_error = n > 1 ? std::sqrt(var / double(n - 1)) / std::sqrt(double(n)) : 0.0;
  }
  return out;
}

ParzenEvaluation parzen_evaluate(const RowMatrixXf& validation, const RowMatrixXf& test,
                                 const RowMatrixXf& generated, const std::vector<double>& grid) {
  if (grid.empty()) throw Error("parzen: empty bandwidth grid");
  ParzenEvaluation ev;
  ev.validation = parzen_log_likelihood(validation, generated, grid);
  const auto best = std::max_element(ev.validation.begin(), ev.validation.end(),
                                     [](const ParzenResult& a, const ParzenResult& b) {
                                       return a.mean_ll < b.mean_ll;
                                     });
  ev.test = parzen_log_likelihood(test, generated, {best->sigma}).front();
  return ev;
}

std::vector<double> log_grid(double lo, double hi, int n) {
  std::vector<double> g(n);
  for (int i = 0; i < n; ++i)
    g[i] = n == 1 ? lo : lo * std::pow(hi / lo, double(i) / double(n - 1));
  return g;
}

double median_nearest_distance(const RowMatrixXf& rows, const RowMatrixXf& reference) {
  if (rows.rows() == 0 || reference.rows() == 0) throw Error("median_nearest_distance: no rows");
  if (rows.cols() != reference.cols()) throw Error("median_nearest_distance: rows of different widths");
  const Eigen::VectorXf ref_sq = reference.rowwise().squaredNorm();
  std::vector<double> nearest(static_cast<std::size_t>(rows.rows()));
  const Eigen::Index block = 256;
  for (Eigen::Index first = 0; first < rows.rows(); first += block) {
    const Eigen::Index n = std::min(block, rows.rows() - first);
    const RowMatrixXf dots = rows.middleRows(first, n) * reference.transpose();
    for (Eigen::Index i = 0; i < n; ++i) {
      const float a = rows.row(first + i).squaredNorm();
      const float d2 = ((-2.0f * dots.row(i)).transpose() + ref_sq).minCoeff() + a;
      nearest[static_cast<std::size_t>(first + i)] = std::sqrt(std::max(0.0, static_cast<double>(d2)));
    }
  }
  return quantile(std::move(nearest), 0.5);
}

}  // namespace saae
