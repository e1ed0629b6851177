// Parity with the PyTorch peer: one training step of the tiny configuration
// reproduces ../shared/peers/fixtures/tiny (copied into tests/fixtures/tiny,
// plain numbers, so this test runs without ../shared).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <cstring>
#include <map>
#include <nlohmann/json.hpp>

#include "core/base/atomic_file.h"
#include "core/model/saae_model.h"
#include "core/model/saae_net.h"

using namespace saae;

namespace {

std::filesystem::path fixture_dir() { return std::filesystem::path(SAAE_SOURCE_DIR) / "tests/fixtures/tiny"; }

struct Fixture {
  nlohmann::json manifest;
  std::map<std::string, std::vector<float>> arrays;  // by manifest name
};

Fixture load_fixture() {
  Fixture f;
  f.manifest = nlohmann::json::parse(read_file((fixture_dir() / "manifest.json").string()));
  for (const auto& e : f.manifest["files"]) {
    const std::string bytes = read_file((fixture_dir() / e["file"].get<std::string>()).string());
    std::size_t n = 1;
    for (int k : e["shape"]) n *= static_cast<std::size_t>(k);
    REQUIRE(bytes.size() == n * sizeof(float));
    std::vector<float> v(n);
    std::memcpy(v.data(), bytes.data(), bytes.size());
    f.arrays[e["name"].get<std::string>()] = std::move(v);
  }
  return f;
}

// The fixture's initial disc.2.weight: W[i][j] = v[256 i + j],
// v[k] = ((((k * 2654435761) mod 2^32) >> 21) - 1024) / 16384.
std::vector<float> hashed_init(std::size_t n) {
  std::vector<float> v(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t h = static_cast<std::uint32_t>((static_cast<std::uint64_t>(k) * 2654435761ULL) & 0xFFFFFFFFULL);
    v[k] = static_cast<float>(static_cast<std::int64_t>(h >> 21) - 1024) / 16384.0f;
  }
  return v;
}

// Largest |a - b| relative to the largest |b| (the tensor's scale).
double rel_err(const float* a, const std::vector<float>& b) {
  double diff = 0, scale = 0;
  for (std::size_t i = 0; i < b.size(); ++i) {
    diff = std::max(diff, std::abs(static_cast<double>(a[i]) - b[i]));
    scale = std::max(scale, std::abs(static_cast<double>(b[i])));
  }
  return diff / std::max(scale, 1e-30);
}

}  // namespace

TEST_CASE("parity", "[model][parity]") {
  Fixture f = load_fixture();
  const auto& cfgj = f.manifest["config"];
  ModelConfig cfg;
  cfg.kind = ModelKind::csaae;
  cfg.B = cfgj["B"], cfg.T = cfgj["T"], cfg.D = cfgj["D"], cfg.H = cfgj["H"], cfg.Z = cfgj["Z"];
  cfg.A = cfgj["A"], cfg.E = cfgj["E"], cfg.disc_width = cfgj["disc_width"];
  REQUIRE(cfg.C() == cfgj["C"].get<int>());
  SaaeModel m = make_model(cfg, 1);
  // Load the initial parameters under the peer's names.
  std::map<std::string, std::vector<float>> init;
  for (auto& t : named_tensors(m)) {
    std::vector<float> v = t.name == "disc.2.weight" ? hashed_init(t.size()) : f.arrays.at("init." + t.name);
    REQUIRE(v.size() == t.size());
    std::copy(v.begin(), v.end(), t.data);
    init[t.name] = std::move(v);
  }
  {
    double s = 0;
    for (float w : init["disc.2.weight"]) s += w;
    CHECK(s == Approx(f.manifest["disc2_weight"]["init_sum"].get<double>()).margin(1e-9));
  }
  const auto& x = f.arrays["x"];
  const auto& c = f.arrays["c"];
  const auto& z_real = f.arrays["z_real"];
  Workspace ws;

  {
    std::vector<float> z(static_cast<std::size_t>(cfg.B * cfg.Z)), y(x.size());
    encode(m, x.data(), c.data(), cfg.B, cfg.T, z.data(), ws);
    decode(m, z.data(), c.data(), cfg.B, cfg.T, y.data(), ws);
    CHECK(rel_err(z.data(), f.arrays["z_init"]) < 2e-6);
    CHECK(rel_err(y.data(), f.arrays["y_init"]) < 2e-6);
  }

  // Phase-1 gradients before clipping, through the same code train_step runs.
  {
    ws.reserve(cfg, cfg.B, cfg.T);
    const NetDims d = net_dims(cfg);
    AlignedVector<float> genc(m.enc.size()), gdec(m.dec.size());
    const float L = ae_loss_grad(genc.data(), gdec.data(), m.enc.data(), m.dec.data(), d, x.data(), c.data(),
                                 cfg.B, cfg.T, ws);
    CHECK(L == Approx(f.manifest["losses"]["L_rec"].get<double>()).epsilon(2e-6));
    SaaeModel g = m;  // named views onto the gradients, laid out as the parameters
    g.enc = genc;
    g.dec = gdec;
    int checked = 0;
    for (auto& t : named_tensors(g)) {
      auto it = f.arrays.find("grad1." + t.name);
      if (it == f.arrays.end()) continue;
      INFO(t.name);
      CHECK(rel_err(t.data, it->second) < 1e-5);
      ++checked;
    }
    CHECK(checked == 14);
  }

  // One whole step (phases 1, 2, 3).
  Optimizers opt = make_optimizers(m);
  const StepLosses L = train_step(m, opt, x.data(), c.data(), z_real.data(), ws);
  const auto& lj = f.manifest["losses"];
  CHECK(L.L_rec == Approx(lj["L_rec"].get<double>()).epsilon(2e-6));
  CHECK(L.L_D == Approx(lj["L_D"].get<double>()).epsilon(2e-6));
  CHECK(L.L_G == Approx(lj["L_G"].get<double>()).epsilon(2e-6));
  CHECK(L.norm_ae == Approx(lj["norm_ae"].get<double>()).epsilon(1e-5));
  CHECK(L.norm_d == Approx(lj["norm_d"].get<double>()).epsilon(1e-5));
  CHECK(L.norm_g == Approx(lj["norm_g"].get<double>()).epsilon(1e-5));
  // after - init within 1e-5 absolute (Adam's first step is about lr*sign(g)).
  int checked = 0;
  for (auto& t : named_tensors(m)) {
    INFO(t.name);
    const std::vector<float>& before = init[t.name];
    if (t.name == "disc.2.weight") {
      const auto& rows = f.arrays.at("after.disc.2.weight.rows0-7");
      double worst = 0;
      for (std::size_t i = 0; i < rows.size(); ++i)
        worst = std::max(worst, std::abs((double(t.data[i]) - before[i]) - (double(rows[i]) - before[i])));
      CHECK(worst < 1e-5);
      double sum = 0, dabs = 0;
      for (std::size_t i = 0; i < t.size(); ++i) {
        sum += t.data[i];
        dabs += std::abs(double(t.data[i]) - before[i]);
      }
      CHECK(sum == Approx(f.manifest["disc2_weight"]["after_sum"].get<double>()).margin(1e-4));
      CHECK(dabs == Approx(f.manifest["disc2_weight"]["delta_abs_sum"].get<double>()).epsilon(1e-4));
      ++checked;
      continue;
    }
    const auto& after = f.arrays.at("after." + t.name);
    double worst = 0, moved = 0;
    for (std::size_t i = 0; i < after.size(); ++i) {
      worst = std::max(worst, std::abs((double(t.data[i]) - before[i]) - (double(after[i]) - before[i])));
      moved = std::max(moved, std::abs(double(after[i]) - before[i]));
    }
    CHECK(worst < 1e-5);
    CHECK(moved > 1e-5);  // the step did move this tensor, so the comparison means something
    ++checked;
  }
  CHECK(checked == 20);
}
