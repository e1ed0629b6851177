// tests/torch/write_replay.cpp: K training steps of the Eigen model on
// batches of a windows file, written down so that pytorch/train.py --replay
// can run the very same steps and compare (tests/torch/test_torch_trainer.py).
//
//   saae_torch_replay --windows W.safetensors --model csaae --steps 10 --out REPLAY.safetensors
//                     [--clocked 1|2] [--velocity-loss W] [--amplitude-loss W]
//
// --clocked 2 gives the model the default's encoder and decoder (reading
// both ways, a clock of 3 octaves: periods 4, 8 and 16 frames) in the tiny
// sizes, so that those are held to the same steps as the reference;
// --clocked 1 the earlier default's, whose encoder reads last frame first.
// --velocity-loss W adds the velocity term to the reconstruction loss,
// --amplitude-loss W the amplitude term.
//
// The file holds the initial weights under the model file's tensor names,
// every step's batch (x (K,B,T,D), c (K,B,C), z_real (K,B,Z)), its learning
// rate (the cosine schedule of saae train's defaults over K steps) and the
// losses the Eigen step returned (losses (K,4): L_rec, L_D, L_G, disc_acc;
// norms (K,3): the pre-clip gradient norms), and the configuration as JSON.
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "core/base/error.h"
#include "core/base/safetensors.h"
#include "core/model/saae_model.h"
#include "core/model/trainer.h"
#include "core/model/window_export.h"

namespace {

struct Args {
  std::string windows, kind = "csaae", out;
  long steps = 10;
  std::uint64_t seed = 1;
  int clocked = 0;  // 1: reversed encoder and clock; 2: bidirectional encoder and clock
  float velocity_loss = 0;  // ModelConfig::velocity_loss
  float amplitude_loss = 0;  // ModelConfig::amplitude_loss
};

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--windows")
      a.windows = v;
    else if (k == "--model")
      a.kind = v;
    else if (k == "--out")
      a.out = v;
    else if (k == "--steps")
      a.steps = std::stol(v);
    else if (k == "--seed")
      a.seed = std::stoull(v);
    else if (k == "--clocked") {
      if (v != "0" && v != "1" && v != "2")
        throw saae::Error("--clocked takes 0, 1 or 2, not " + v);
      a.clocked = std::stoi(v);
    } else if (k == "--velocity-loss")
      a.velocity_loss = std::stof(v);
    else if (k == "--amplitude-loss")
      a.amplitude_loss = std::stof(v);
    else
      throw saae::Error("unknown option " + k);
  }
  if (a.windows.empty() || a.out.empty() || a.steps < 1)
    throw saae::Error(
        "usage: saae_torch_replay --windows W --model KIND --steps K --out REPLAY [--seed N] "
        "[--clocked 1|2] [--velocity-loss W] [--amplitude-loss W]");
  return a;
}

saae::FloatTensor tensor(std::vector<std::int64_t> shape, std::vector<float> data) {
  saae::FloatTensor t;
  t.shape = std::move(shape);
  t.data = std::move(data);
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace saae;
  try {
    const Args a = parse(argc, argv);
    const WindowFile wf = load_window_file(a.windows);
    const WindowSet& train = wf.sets[0];
    const auto names = [&](const char* key) {
      return static_cast<int>(nlohmann::json::parse(wf.metadata.at(key)).size());
    };
    ModelConfig cfg = model_preset("tiny", parse_model_kind(a.kind), train.D, names("activities"),
                                   names("emotions"));
    if (a.clocked) {
      cfg.reverse_encoder = a.clocked == 1;
      cfg.bidirectional_encoder = a.clocked == 2;
      cfg.decoder_clock = 3;
    }
    cfg.velocity_loss = a.velocity_loss;
    cfg.amplitude_loss = a.amplitude_loss;
    if (cfg.T != train.T)
      throw Error(a.windows + ": windows of " + std::to_string(train.T) + " frames, tiny wants 16");
    set_threads(1);
    SaaeModel model = make_model(cfg, a.seed);
    SafetensorsData st;
    for (const NamedTensor& t : named_tensors(model))
      st.tensors[t.name] = tensor({t.shape.begin(), t.shape.end()}, {t.data, t.data + t.size()});
    Optimizers opt = make_optimizers(model);
    Workspace ws;
    std::mt19937_64 batch_rng(a.seed), prior_rng(a.seed ^ 0x9e3779b97f4a7c15ull);
    const int B = cfg.B, T = cfg.T, D = cfg.D, C = cfg.C(), Z = cfg.Z;
    const long K = a.steps;
    const std::size_t nx = static_cast<std::size_t>(B) * T * D;
    std::vector<float> xs, cs, zs, lrs, losses, norms;
    std::vector<float> x(nx), c(static_cast<std::size_t>(B) * C),
        z(static_cast<std::size_t>(B) * Z);
    std::vector<int> act(B), emo(B);
    // saae train's recipe: its defaults' peak and schedule, the trainer's
    // warm-up and floor, and the adversarial groups at lr/10.
    const TrainingDefaults def;
    const TrainerOptions topt;
    for (long k = 0; k < K; ++k) {
      std::fill(c.begin(), c.end(), 0.0f);
      for (int b = 0; b < B; ++b) {
        const int i = static_cast<int>(batch_rng() % static_cast<std::uint64_t>(train.count()));
        std::copy_n(train.window(i), static_cast<std::size_t>(T) * D,
                    x.data() + static_cast<std::size_t>(b) * T * D);
        act[b] = train.activity[i];
        emo[b] = train.emotion[i];
        if (C > 0) {
          c[static_cast<std::size_t>(b) * C + act[b]] = 1.0f;
          c[static_cast<std::size_t>(b) * C + cfg.A + emo[b]] = 1.0f;
        }
      }
      sample_prior(cfg, prior_rng, act.data(), emo.data(), B, z.data());
      const float lr = scheduled_lr(def.schedule, def.lr, k, K, topt.lr_warmup, topt.lr_floor);
      opt.ae.lr = lr;
      opt.d.lr = lr * 0.1f;
      opt.g.lr = lr * 0.1f;
      const StepLosses l =
          train_step(model, opt, x.data(), C > 0 ? c.data() : nullptr, z.data(), ws);
      xs.insert(xs.end(), x.begin(), x.end());
      cs.insert(cs.end(), c.begin(), c.end());
      zs.insert(zs.end(), z.begin(), z.end());
      lrs.push_back(lr);
      losses.insert(losses.end(), {l.L_rec, l.L_D, l.L_G, l.disc_acc});
      norms.insert(norms.end(), {l.norm_ae, l.norm_d, l.norm_g});
      std::printf("step %ld  lr %.6g  L_rec %.6f  L_D %.6f  L_G %.6f\n", k + 1, lr, l.L_rec, l.L_D,
                  l.L_G);
    }
    st.tensors["replay.x"] = tensor({K, B, T, D}, std::move(xs));
    st.tensors["replay.c"] = tensor({K, B, C}, std::move(cs));
    st.tensors["replay.z_real"] = tensor({K, B, Z}, std::move(zs));
    st.tensors["replay.lr"] = tensor({K}, std::move(lrs));
    st.tensors["replay.losses"] = tensor({K, 4}, std::move(losses));
    st.tensors["replay.norms"] = tensor({K, 3}, std::move(norms));
    nlohmann::json config = nlohmann::json{{"kind", a.kind},
                                           {"B", B},
                                           {"T", T},
                                           {"D", D},
                                           {"H", cfg.H},
                                           {"Z", Z},
                                           {"A", cfg.A},
                                           {"E", cfg.E},
                                           {"disc_width", cfg.disc_width},
                                           {"prior", "gaussian"}};
    if (cfg.reverse_encoder) config["reverse_encoder"] = true;
    if (cfg.bidirectional_encoder) config["bidirectional_encoder"] = true;
    if (a.clocked) config["decoder_clock"] = cfg.decoder_clock;
    if (cfg.velocity_loss > 0) config["velocity_loss"] = cfg.velocity_loss;
    if (cfg.amplitude_loss > 0) config["amplitude_loss"] = cfg.amplitude_loss;
    st.metadata["config"] = config.dump();
    st.metadata["schedule"] = nlohmann::json{
        {"name", lr_schedule_name(def.schedule)},
        {"lr", def.lr},
        {"warmup", topt.lr_warmup},
        {"floor", topt.lr_floor},
        {"total", K}}.dump();
    save_safetensors(a.out, st);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "saae_torch_replay: error: %s\n", e.what());
    return 1;
  }
}
