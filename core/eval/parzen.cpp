#include "core/eval/parzen.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "core/base/error.h"
#include "core/base/parallel.h"
#include "core/eval/cross_dots.h"
#include "core/eval/metrics.h"

namespace saae {

namespace {

// Squared norm of every row, accumulated in double: the expanded distance
// |x|^2 + |g|^2 - 2 x.g subtracts numbers far larger than itself.
std::vector<double> row_squared_norms(const RowMatrixXf& m) {
  std::vector<double> out(static_cast<std::size_t>(m.rows()));
  for (Eigen::Index i = 0; i < m.rows(); ++i) out[i] = m.row(i).cast<double>().squaredNorm();
  return out;
}

}  // namespace

std::vector<ParzenResult> parzen_log_likelihood(const RowMatrixXf& test, const RowMatrixXf& generated,
                                                const std::vector<double>& sigmas, int block_rows) {
  if (test.cols() != generated.cols())
    throw Error("parzen: test and generated samples differ in dimension");
  if (generated.rows() == 0) throw Error("parzen: no generated samples");
  if (block_rows < 1) throw Error("parzen: block_rows must be positive");
  const Eigen::Index n = test.rows(), N = generated.rows(), d = test.cols();
  const int S = static_cast<int>(sigmas.size());
  // Per test row: the smallest squared distance seen so far, and for each
  // bandwidth the sum of exp(-(dist - that minimum) / (2 s^2)), so every
  // term is at most 1 and the sum is at least 1 once a block has been seen.
  std::vector<double> run_min(static_cast<std::size_t>(n), std::numeric_limits<double>::infinity());
  std::vector<double> run_sum(static_cast<std::size_t>(S) * n, 0.0);
  const std::vector<double> g_sq = row_squared_norms(generated), x_sq = row_squared_norms(test);
  std::vector<double> inv2s2(S);
  for (int s = 0; s < S; ++s) inv2s2[s] = 1.0 / (2.0 * sigmas[s] * sigmas[s]);
  // A term below e^-cut of the largest is not computed: the at most N of
  // them change the sum by at most N e^-cut = 2^-53 of it, its own rounding.
  const double cut = 53.0 * std::log(2.0) + std::log(double(N));

  // Threads own contiguous runs of test-row blocks. The blocks are the same
  // whatever the thread count, and each distance comes out of the same
  // sequence of float operations, so the estimate does not depend on it.
  const Eigen::Index bi_max = std::min<Eigen::Index>(block_rows, std::max<Eigen::Index>(n, 1));
  const Eigen::Index bj_max = std::min<Eigen::Index>(block_rows, N);
  const long test_blocks = static_cast<long>((n + bi_max - 1) / bi_max);
  // A thread takes its test blocks in groups of kGroup, each packed once;
  // each generated block is packed once per group and met by every block
  // of it (the packing of both sides per product took a quarter of the
  // time; a group's packed rows are kGroup x 256 x d floats, 36 MB for the
  // benchmark's d = 8,704). Each test row still meets the generated blocks
  // in the same order, so the sums are the same.
  constexpr long kGroup = 4;
  for_row_blocks(test_blocks, 1, [&](long k0, long k1) {
    std::vector<PackedRows> test_packed(static_cast<std::size_t>(kGroup));
    PackedRows gen_packed;
    std::vector<float> dots(static_cast<std::size_t>(bi_max * bj_max));
    Eigen::ArrayXd dist(bj_max);
    for (long g0 = k0; g0 < k1; g0 += kGroup) {
      const long g1 = std::min(k1, g0 + kGroup);
      for (long k = g0; k < g1; ++k) {
        const Eigen::Index i0 = k * bi_max, bi = std::min<Eigen::Index>(bi_max, n - i0);
        pack_rows(test.data() + i0 * d, d, bi, d, test_packed[static_cast<std::size_t>(k - g0)]);
      }
      for (Eigen::Index j0 = 0; j0 < N; j0 += bj_max) {
        const Eigen::Index bj = std::min<Eigen::Index>(bj_max, N - j0);
        pack_rows_b(generated.data() + j0 * d, d, bj, d, gen_packed);
        for (long k = g0; k < g1; ++k) {
          const Eigen::Index i0 = k * bi_max, bi = std::min<Eigen::Index>(bi_max, n - i0);
          cross_dots(test_packed[static_cast<std::size_t>(k - g0)], gen_packed, dots.data(), bj);
          for (Eigen::Index a = 0; a < bi; ++a) {
            const Eigen::Index row = i0 + a;
            const Eigen::Map<const Eigen::ArrayXf> dot(dots.data() + a * bj, bj);
            // Rounding can make the expanded distance slightly negative.
            auto db = dist.head(bj);
            db = (Eigen::Map<const Eigen::ArrayXd>(g_sq.data() + j0, bj) + x_sq[row] -
                  2.0 * dot.cast<double>())
                     .max(0.0);
            const double block_min = db.minCoeff();
            double& m = run_min[row];
            if (block_min < m) {
              // A nearer sample: rescale the sums to the new minimum.
              for (int s = 0; s < S; ++s) {
                double& sum = run_sum[static_cast<std::size_t>(s) * n + row];
                sum = std::isinf(m) ? 0.0 : sum * std::exp((block_min - m) * inv2s2[s]);
              }
              m = block_min;
            }
            for (int s = 0; s < S; ++s) {
              // Every term of this block is below e^-cut for this bandwidth.
              if ((block_min - m) * inv2s2[s] > cut) continue;
              run_sum[static_cast<std::size_t>(s) * n + row] += ((db - m) * -inv2s2[s]).exp().sum();
            }
          }
        }
      }
    }
  });

  std::vector<ParzenResult> out(S);
  for (int s = 0; s < S; ++s) {
    ParzenResult& r = out[s];
    r.sigma = sigmas[s];
    r.per_sample.resize(n);
    const double norm = std::log(double(N)) + 0.5 * double(d) * std::log(2.0 * M_PI * sigmas[s] * sigmas[s]);
    double total = 0;
    for (Eigen::Index k = 0; k < n; ++k) {
      const size_t idx = static_cast<size_t>(s) * n + k;
      r.per_sample[k] = -run_min[k] * inv2s2[s] + std::log(run_sum[idx]) - norm;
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
