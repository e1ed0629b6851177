// saae bench train / saae bench decode: the model's speed, optionally beside
// the PyTorch peer (../shared/peers/torch_saae.py) run in the same command, so
// the ratio is measured under the same load on a shared machine.
//
// train: one fixed random batch (x ~ N(0,1), random one-hot labels), a fresh
// z_real every step, the csaae model (conditioned like the peer); reports the
// median ms per step and GFLOP/s by the peer's FLOP count (flops_per_step).
// decode: the bench configuration decoding T=64 frames for B=1 and B=64.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "app/cli/bench/bench_peer.h"
#include "app/cli/bench/bench_stats.h"
#include "app/cli/cli_parse.h"
#include "app/cli/commands.h"
#include "core/base/error.h"
#include "core/model/saae_model.h"

namespace saae::app {

namespace {

using clock_type = std::chrono::steady_clock;

// Busy CPU-seconds of the whole machine and of this process, to report how
// much CPU other processes took during the run (as the peer does).
std::array<double, 2> cpu_seconds() {
  std::ifstream f("/proc/stat");
  std::string cpu;
  double v[8] = {};
  f >> cpu;
  for (double& x : v) f >> x;
  const double tck = 100.0;  // USER_HZ on Linux
  const double busy = (v[0] + v[1] + v[2] + v[5] + v[6] + v[7]) / tck;
  return {busy, static_cast<double>(std::clock()) / CLOCKS_PER_SEC};
}

struct LoadMeter {
  std::array<double, 2> c0 = cpu_seconds();
  clock_type::time_point w0 = clock_type::now();
  double foreign_cores() const {
    const auto c1 = cpu_seconds();
    const double wall = std::chrono::duration<double>(clock_type::now() - w0).count();
    return std::max(0.0, (c1[0] - c0[0]) - (c1[1] - c0[1])) / std::max(wall, 1e-9);
  }
};

std::string default_peer_script() {
#ifdef SAAE_SHARED_DIR
  return std::string(SAAE_SHARED_DIR) + "/peers/torch_saae.py";
#else
  return "";
#endif
}

// Runs the peer and returns its last JSON line. Throws saae::Error if it cannot.
nlohmann::json run_peer(const std::string& script, const std::string& args) {
  if (script.empty() || !std::filesystem::exists(script))
    throw Error("peer script '" + script + "' not found (pass --peer-script PATH)");
  return run_peer_command("/usr/bin/python3 " + shell_quote(script) + " " + args);
}

}  // namespace

int cmd_bench_train(int argc, char** argv) {
  CLI::App cli{"Time the SAAE training step (3 phases) on random data; --peer times the PyTorch peer too."};
  cli.name("saae bench train");
  std::string config = "bench", peer_script = default_peer_script();
  int threads = default_threads(), steps = 20, warmup = 3;
  bool json = false, peer = false;
  cli.add_option("--config", config, "Model size: bench or tiny")->check(CLI::IsMember({"bench", "tiny"}));
  cli.add_option("--threads", threads, "Threads (default: all but one core)")->check(CLI::Range(1, 256));
  cli.add_option("--steps", steps, "Timed steps (the median counts)")->check(CLI::Range(1, 100000));
  cli.add_option("--warmup", warmup, "Untimed steps first")->check(CLI::Range(0, 1000));
  cli.add_flag("--json", json, "Print the figures as one JSON line");
  cli.add_flag("--peer", peer, "Also run the PyTorch peer with the same threads and steps");
  cli.add_option("--peer-script", peer_script, "Path of torch_saae.py");
  if (int rc = parse_or_exit(cli, argc, argv); rc >= 0) return rc;
  try {
    set_threads(threads);
    const ModelConfig cfg = model_preset(config, ModelKind::csaae, 136, 17, 15);
    ModelConfig c = cfg;
    if (config == "tiny") c.D = 12, c.A = 3, c.E = 2;  // the peer's tiny sizes
    SaaeModel m = make_model(c, 0);
    Optimizers opt = make_optimizers(m);
    Workspace ws;
    std::mt19937_64 rng(1);
    std::normal_distribution<float> n01;
    std::vector<float> x(static_cast<std::size_t>(c.B) * c.T * c.D), cond(static_cast<std::size_t>(c.B) * c.C(), 0.0f),
        z(static_cast<std::size_t>(c.B) * c.Z);
    for (float& v : x) v = n01(rng);
    for (int b = 0; b < c.B; ++b) {
      cond[b * c.C() + rng() % c.A] = 1;
      cond[b * c.C() + c.A + rng() % c.E] = 1;
    }
    LoadMeter load;
    std::vector<double> ms;
    StepLosses last{};
    for (int s = 0; s < warmup + steps; ++s) {
      sample_prior(c, rng, nullptr, nullptr, c.B, z.data());
      const auto t0 = clock_type::now();
      last = train_step(m, opt, x.data(), cond.data(), z.data(), ws);
      const double t = std::chrono::duration<double, std::milli>(clock_type::now() - t0).count();
      if (s >= warmup) ms.push_back(t);
    }
    const double foreign = load.foreign_cores();
    const double med = median(ms), flops = flops_per_step(c);
    nlohmann::json j{{"bench", "train"},
                     {"config", config},
                     {"ms_per_step", med},
                     {"ms_min", *std::min_element(ms.begin(), ms.end())},
                     {"ms_max", *std::max_element(ms.begin(), ms.end())},
                     {"flops_per_step", flops},
                     {"gflops", flops / med / 1e6},
                     {"steps", steps},
                     {"threads", threads},
                     {"L_rec", last.L_rec},
                     {"foreign_load_cores", foreign}};
    if (peer) {
      const nlohmann::json p =
          run_peer(peer_script, "bench --threads " + std::to_string(threads) + " --steps " + std::to_string(steps) +
                                    " --warmup " + std::to_string(warmup) + " --config " + config);
      j["peer_ms_per_step"] = p["ms_per_step"];
      j["peer_gflops"] = p["gflops"];
      j["peer_foreign_load_cores"] = p["foreign_load_cores"];
      j["speedup"] = p["ms_per_step"].get<double>() / med;
    }
    if (json) {
      std::printf("%s\n", j.dump().c_str());
    } else {
      std::printf("train step (%s, %d threads): %.2f ms median (min %.2f, max %.2f), %.1f GFLOP/s, other load %.2f cores\n",
                  config.c_str(), threads, med, j["ms_min"].get<double>(), j["ms_max"].get<double>(), flops / med / 1e6,
                  foreign);
      if (peer)
        std::printf("peer: %.2f ms per step (%.1f GFLOP/s, other load %.2f cores); speedup %.2fx\n",
                    j["peer_ms_per_step"].get<double>(), j["peer_gflops"].get<double>(),
                    j["peer_foreign_load_cores"].get<double>(), j["speedup"].get<double>());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "saae bench train: error: %s\n", e.what());
    return 1;
  }
  return 0;
}

int cmd_bench_decode(int argc, char** argv) {
  CLI::App cli{"Time decoding T=64 frames (bench config) for B=1 and B=64; --peer times the PyTorch peer too."};
  cli.name("saae bench decode");
  std::string peer_script = default_peer_script();
  int threads = default_threads(), reps = 50;
  bool json = false, peer = false;
  cli.add_option("--threads", threads, "Threads (default: all but one core)")->check(CLI::Range(1, 256));
  cli.add_option("--reps", reps, "Timed repetitions per batch size (the median counts)")->check(CLI::Range(1, 100000));
  cli.add_flag("--json", json, "Print the figures as one JSON line");
  cli.add_flag("--peer", peer, "Also run the PyTorch peer");
  cli.add_option("--peer-script", peer_script, "Path of torch_saae.py");
  if (int rc = parse_or_exit(cli, argc, argv); rc >= 0) return rc;
  try {
    set_threads(threads);
    const ModelConfig c = model_preset("bench", ModelKind::csaae, 136, 17, 15);
    const SaaeModel m = make_model(c, 0);
    Workspace ws;
    std::mt19937_64 rng(1);
    const int T = 64;
    nlohmann::json j{{"bench", "decode"}, {"config", "bench"}, {"T", T}, {"reps", reps}, {"threads", threads}};
    LoadMeter load;
    for (int B : {1, 64}) {
      std::vector<float> z(static_cast<std::size_t>(B) * c.Z), cond(static_cast<std::size_t>(B) * c.C(), 0.0f),
          y(static_cast<std::size_t>(B) * T * c.D);
      sample_prior(c, rng, nullptr, nullptr, B, z.data());
      for (int b = 0; b < B; ++b) cond[b * c.C() + rng() % c.A] = cond[b * c.C() + c.A + rng() % c.E] = 1;
      std::vector<double> ms;
      for (int r = 0; r < reps + 3; ++r) {
        const auto t0 = clock_type::now();
        decode(m, z.data(), cond.data(), B, T, y.data(), ws);
        const double t = std::chrono::duration<double, std::milli>(clock_type::now() - t0).count();
        if (r >= 3) ms.push_back(t);
      }
      j["ms_B" + std::to_string(B)] = median(ms);
    }
    j["foreign_load_cores"] = load.foreign_cores();
    if (peer) {
      const nlohmann::json p =
          run_peer(peer_script, "decode --threads " + std::to_string(threads) + " --reps " + std::to_string(reps));
      j["peer_ms_B1"] = p["ms_B1"];
      j["peer_ms_B64"] = p["ms_B64"];
      j["peer_foreign_load_cores"] = p["foreign_load_cores"];
      j["speedup_B1"] = p["ms_B1"].get<double>() / j["ms_B1"].get<double>();
      j["speedup_B64"] = p["ms_B64"].get<double>() / j["ms_B64"].get<double>();
    }
    if (json) {
      std::printf("%s\n", j.dump().c_str());
    } else {
      std::printf("decode T=64 (%d threads): B=1 %.3f ms, B=64 %.3f ms (median of %d)\n", threads,
                  j["ms_B1"].get<double>(), j["ms_B64"].get<double>(), reps);
      if (peer)
        std::printf("peer: B=1 %.3f ms, B=64 %.3f ms; speedup %.2fx / %.2fx\n", j["peer_ms_B1"].get<double>(),
                    j["peer_ms_B64"].get<double>(), j["speedup_B1"].get<double>(), j["speedup_B64"].get<double>());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "saae bench decode: error: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace saae::app
