#include <omp.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <vector>

#include "core/eval/cross_dots.h"
#include "core/eval/parzen.h"

using namespace saae;

namespace {
RowMatrixXf random_rows(int n, int d, unsigned seed, float shift = 0) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> nd;
  RowMatrixXf m(n, d);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < d; ++j) m(i, j) = nd(rng) + shift;
  return m;
}

// The definition, evaluated directly in double, one pair at a time.
double brute_ll(const RowMatrixXf& x, int k, const RowMatrixXf& g, double s) {
  std::vector<double> e(g.rows());
  double mx = -1e300;
  for (int i = 0; i < g.rows(); ++i) {
    double d2 = 0;
    for (int j = 0; j < g.cols(); ++j) d2 += std::pow(double(x(k, j)) - double(g(i, j)), 2);
    e[i] = -d2 / (2 * s * s);
    mx = std::max(mx, e[i]);
  }
  double sum = 0;
  for (double v : e) sum += std::exp(v - mx);
  return mx + std::log(sum) - std::log(double(g.rows())) -
         0.5 * g.cols() * std::log(2 * M_PI * s * s);
}
}  // namespace

TEST_CASE("Parzen log-likelihood matches the definition evaluated directly", "[parzen]") {
  const RowMatrixXf gen = random_rows(700, 24, 1);  // more than one block of 512
  const RowMatrixXf test = random_rows(530, 24, 2, 0.3f);
  const std::vector<double> sigmas{0.3, 1.0, 2.5};
  const auto res = parzen_log_likelihood(test, gen, sigmas);
  REQUIRE(res.size() == 3);
  for (int s = 0; s < 3; ++s) {
    for (int k = 0; k < 530; k += 13)
      CHECK(res[s].per_sample[k] == Approx(brute_ll(test, k, gen, sigmas[s])).epsilon(1e-5));
    double mean = 0;
    for (double v : res[s].per_sample) mean += v;
    CHECK(res[s].mean_ll == Approx(mean / 530).epsilon(1e-9));
    CHECK(res[s].std_error > 0);
  }
}

TEST_CASE("Parzen matches the definition on every row at the edges of tiles and blocks",
          "[parzen]") {
  // 300 columns: two depth chunks of the product; blocks of 37 rows: tiles
  // cut at every edge; the nearer generated rows come late, so the running
  // minimum moves and the sums are rescaled; sigma 0.2 skips far blocks. The
  // tolerance is the float product's: it moves a distance of 600 by 1e-4.
  RowMatrixXf gen = random_rows(150, 300, 8);
  const RowMatrixXf test = random_rows(41, 300, 9);
  gen.bottomRows(20) = test.topRows(20) + 0.5f * random_rows(20, 300, 10);
  const std::vector<double> sigmas{0.2, 0.7, 3.0, 30.0};
  const auto res = parzen_log_likelihood(test, gen, sigmas, 37);
  for (int s = 0; s < 4; ++s)
    for (int k = 0; k < 41; ++k)
      CHECK(res[s].per_sample[k] == Approx(brute_ll(test, k, gen, sigmas[s])).epsilon(1e-5));
}

TEST_CASE("Parzen gives the same estimate with one OpenMP worker and with two", "[parzen]") {
  const RowMatrixXf gen = random_rows(300, 40, 11), test = random_rows(200, 40, 12);
  const int before = omp_get_max_threads();
  omp_set_num_threads(1);
  const auto one = parzen_log_likelihood(test, gen, {0.5, 2.0}, 32);
  omp_set_num_threads(2);
  const auto two = parzen_log_likelihood(test, gen, {0.5, 2.0}, 32);
  omp_set_num_threads(before);
  for (int s = 0; s < 2; ++s) CHECK(one[s].per_sample == two[s].per_sample);
}

TEST_CASE("cross_dots matches dot products in double at every edge", "[parzen]") {
  const RowMatrixXf a = random_rows(13, 530, 13), b = random_rows(35, 530, 14);
  CrossDotsScratch scratch;
  // A (7, 530) block of a times a (19, 530) block of b, into a wider C.
  std::vector<float> c(7 * 40, -1.0f);
  cross_dots(a.data() + 3 * 530, 530, b.data() + 5 * 530, 530, c.data(), 40, 7, 19, 530, scratch);
  for (int i = 0; i < 7; ++i) {
    for (int j = 0; j < 19; ++j) {
      double ref = 0;
      for (int k = 0; k < 530; ++k) ref += double(a(3 + i, k)) * double(b(5 + j, k));
      CHECK(c[i * 40 + j] == Approx(ref).margin(1e-3));
    }
    for (int j = 19; j < 40; ++j) CHECK(c[i * 40 + j] == -1.0f);  // outside C: untouched
  }
  // A packed once and used against two blocks of b gives the same sums,
  // bit for bit, as packing it in each call.
  PackedRows packed;
  pack_rows(a.data() + 3 * 530, 530, 7, 530, packed);
  for (int first : {5, 11}) {
    std::vector<float> once(7 * 40, -1.0f), each(7 * 40, -1.0f);
    cross_dots(packed, b.data() + first * 530, 530, once.data(), 40, 19, scratch);
    cross_dots(a.data() + 3 * 530, 530, b.data() + first * 530, 530, each.data(), 40, 7, 19, 530, scratch);
    CHECK(once == each);
    CHECK(once[0] != -1.0f);
    // And with B packed too.
    PackedRows packed_b;
    pack_rows_b(b.data() + first * 530, 530, 19, 530, packed_b);
    std::vector<float> both(7 * 40, -1.0f);
    cross_dots(packed, packed_b, both.data(), 40);
    CHECK(both == each);
  }
}

TEST_CASE("Parzen of a single sample at the test point is the Gaussian normaliser", "[parzen]") {
  RowMatrixXf g = random_rows(1, 10, 3);
  const auto res = parzen_log_likelihood(g, g, {0.5});
  CHECK(res[0].per_sample[0] == Approx(-5.0 * std::log(2 * M_PI * 0.25)).epsilon(1e-6));
}

TEST_CASE("Parzen bandwidth search prefers the generator closer to the data", "[parzen]") {
  const RowMatrixXf val = random_rows(200, 16, 4), test = random_rows(200, 16, 5);
  const RowMatrixXf good = random_rows(400, 16, 6), bad = random_rows(400, 16, 7, 1.5f);
  const auto grid = log_grid(0.1, 10, 12);
  const auto eg = parzen_evaluate(val, test, good, grid), eb = parzen_evaluate(val, test, bad, grid);
  CHECK(eg.test.mean_ll > eb.test.mean_ll + 3 * (eg.test.std_error + eb.test.std_error));
  // The chosen bandwidth is an interior maximum of the validation curve.
  CHECK(eg.test.sigma > grid.front());
  CHECK(eg.test.sigma < grid.back());
}

TEST_CASE("median nearest distance matches a brute-force search and sees copies as 0", "[parzen][novelty]") {
  std::mt19937 rng(5);
  std::normal_distribution<float> n01(0, 1);
  saae::RowMatrixXf ref(300, 17), rows(301, 17);
  for (int i = 0; i < ref.size(); ++i) ref.data()[i] = n01(rng);
  for (int i = 0; i < rows.size(); ++i) rows.data()[i] = 2 * n01(rng);
  std::vector<double> d;
  for (int i = 0; i < rows.rows(); ++i) {
    double best = 1e300;
    for (int j = 0; j < ref.rows(); ++j) best = std::min(best, double((rows.row(i) - ref.row(j)).norm()));
    d.push_back(best);
  }
  std::sort(d.begin(), d.end());
  CHECK(saae::median_nearest_distance(rows, ref) == Approx(d[150]).epsilon(1e-4));
  // Copies of reference rows are at distance 0.
  CHECK(saae::median_nearest_distance(ref.topRows(40), ref) == Approx(0).margin(1e-3));
  CHECK_THROWS(saae::median_nearest_distance(rows.leftCols(3), ref));
}
