// saae bench parzen: the Parzen estimator at the paper's scale. N generated
// and n test rows of d = T*D floats (default 10,000 x 10,000 x 64*136, random
// normals: the products' cost does not depend on the values, the
// log-sum-exp's a little, since it skips the exponentials of blocks too far
// to change a sum), every bandwidth of a grid at once, timed with --threads
// (and with 1 thread too with --single).
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <random>
#include <string>

#include "app/cli/cli_parse.h"
#include "app/cli/commands.h"
#include "core/eval/parzen.h"
#include "core/model/saae_model.h"

namespace saae::app {

int cmd_bench_parzen(int argc, char** argv) {
  CLI::App cli{"Time the Parzen log-likelihood of n test rows under N generated rows of d floats."};
  cli.name("saae bench parzen");
  int N = 10000, n = 10000, d = 64 * 136, grid = 16, threads = 0;
  bool single = false;
  cli.add_option("--n-gen", N, "Generated rows")->check(CLI::PositiveNumber);
  cli.add_option("--n-test", n, "Test rows")->check(CLI::PositiveNumber);
  cli.add_option("--dim", d, "Floats per row (T*D)")->check(CLI::PositiveNumber);
  cli.add_option("--grid", grid, "Bandwidths evaluated at once")->check(CLI::PositiveNumber);
  cli.add_option("--threads", threads, "Threads (0: default)");
  cli.add_flag("--single", single, "Also time one thread");
  if (const int rc = parse_or_exit(cli, argc, argv); rc >= 0) return rc;
  std::mt19937_64 rng(1);
  std::normal_distribution<float> nd;
  RowMatrixXf gen(N, d), test(n, d);
  for (Eigen::Index i = 0; i < gen.size(); ++i) gen.data()[i] = nd(rng);
  for (Eigen::Index i = 0; i < test.size(); ++i) test.data()[i] = nd(rng);
  const std::vector<double> sigmas = log_grid(0.1, 2.0, grid);
  auto time_it = [&](int t) {
    set_threads(t);
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = parzen_log_likelihood(test, gen, sigmas);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("parzen %d x %d x %d, %d bandwidths, %d thread(s): %.2f s (%.1f GFLOP/s in the products; ll %.1f)\n",
                n, N, d, grid, t, s, 2.0 * n * N * double(d) / s * 1e-9, r.back().mean_ll);
  };
  if (single) time_it(1);
  time_it(threads > 0 ? threads : default_threads());
  return 0;
}

}  // namespace saae::app
