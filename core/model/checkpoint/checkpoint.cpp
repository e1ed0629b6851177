#include "core/model/checkpoint/checkpoint.h"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "core/base/atomic_file.h"
#include "core/base/error.h"
#include "core/base/safetensors.h"
#include "core/model/model_file.h"

namespace saae {

namespace {

using nlohmann::json;

// Counts and indices travel as float32 tensors, exact below 2^24.
constexpr double kExactInFloat = 16777216.0;

FloatTensor flat(const float* p, std::size_t n) {
  FloatTensor t;
  t.shape = {static_cast<std::int64_t>(n)};
  t.data.assign(p, p + n);
  return t;
}

FloatTensor rows(std::size_t n, std::size_t width) {
  FloatTensor t;
  t.shape = {static_cast<std::int64_t>(n), static_cast<std::int64_t>(width)};
  t.data.reserve(n * width);
  return t;
}

float exact(double v, const char* what) {
  if (!(std::fabs(v) < kExactInFloat))
    throw Error(std::string("checkpoint: ") + what + " is too large to store");
  return static_cast<float>(v);
}

json adam_json(const AdamState& a) {
  return {{"t", a.t}, {"lr", a.lr}, {"beta1", a.beta1}, {"beta2", a.beta2}, {"eps", a.eps}};
}

}  // namespace

std::string checkpoint_path_for(const std::string& model_path) {
  const std::string ext = ".safetensors";
  if (model_path.size() > ext.size() &&
      model_path.compare(model_path.size() - ext.size(), ext.size(), ext) == 0)
    return model_path.substr(0, model_path.size() - ext.size()) + ".ckpt";
  return model_path + ".ckpt";
}

std::uint64_t windows_fingerprint(const WindowSet& train, const WindowSet& val) {
  std::uint64_t h = fnv1a64("saae-windows");
  for (const WindowSet* w : {&train, &val}) {
    const std::int64_t sizes[3] = {w->T, w->D, w->count()};
    auto bytes = [](const auto& v) {
      return std::string_view(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(v[0]));
    };
    h = fnv1a64(std::string_view(reinterpret_cast<const char*>(sizes), sizeof sizes), h);
    h = fnv1a64(bytes(w->frames), h);
    h = fnv1a64(bytes(w->start), h);
    h = fnv1a64(bytes(w->activity), h);
    h = fnv1a64(bytes(w->emotion), h);
  }
  return h;
}

std::string checkpoint_bytes(const TrainerCheckpoint& c) {
  SafetensorsData d;
  d.tensors["model.enc"] = flat(c.model.enc.data(), c.model.enc.size());
  d.tensors["model.dec"] = flat(c.model.dec.data(), c.model.dec.size());
  d.tensors["model.disc"] = flat(c.model.disc.data(), c.model.disc.size());
  const std::pair<const char*, const AdamState*> adams[] = {
      {"ae", &c.opt.ae}, {"d", &c.opt.d}, {"g", &c.opt.g}};
  json adam;
  for (const auto& [name, a] : adams) {
    d.tensors[std::string("adam.") + name + ".m"] = flat(a->m.data(), a->m.size());
    d.tensors[std::string("adam.") + name + ".v"] = flat(a->v.data(), a->v.size());
    adam[name] = adam_json(*a);
  }
  FloatTensor order;
  order.shape = {static_cast<std::int64_t>(c.order.size())};
  for (int i : c.order) order.data.push_back(exact(i, "the batch order"));
  d.tensors["order"] = std::move(order);
  FloatTensor steps = rows(c.history.steps.size(), 6);
  for (std::size_t i = 0; i < c.history.steps.size(); ++i) {
    const StepRecord& s = c.history.steps[i];
    for (float v : {exact(static_cast<double>(s.step), "the step count"),
                    exact(s.epoch, "the epoch count"), s.L_rec, s.L_D, s.L_G, s.disc_acc})
      steps.data.push_back(v);
  }
  d.tensors["history.steps"] = std::move(steps);
  FloatTensor epochs = rows(c.history.epochs.size(), 7);
  for (const EpochRecord& e : c.history.epochs)
    for (float v :
         {exact(e.epoch, "the epoch count"), exact(static_cast<double>(e.step), "the step count"),
          e.L_rec, e.L_D, e.L_G, e.disc_acc, e.val_L_rec})
      epochs.data.push_back(v);
  d.tensors["history.epochs"] = std::move(epochs);

  json identity = json::array();
  for (const auto& [k, v] : c.identity) identity.push_back({k, v});
  char fp[17];
  std::snprintf(fp, sizeof fp, "%016llx", static_cast<unsigned long long>(c.data_fingerprint));
  const json state = {{"step", c.step},
                      {"epoch", c.epoch},
                      {"position", c.position},
                      {"sum_rec", c.sum_rec},
                      {"sum_d", c.sum_d},
                      {"sum_g", c.sum_g},
                      {"sum_acc", c.sum_acc},
                      {"counted", c.counted},
                      {"batch_rng", c.batch_rng},
                      {"prior_rng", c.prior_rng},
                      {"lr", c.lr},
                      {"base_lr", c.base_lr},
                      {"nan_recoveries", c.nan_recoveries},
                      {"save_failures", c.save_failures},
                      {"seconds", c.seconds},
                      {"events", c.events},
                      {"adam", adam}};
  d.metadata["format"] = "saae-checkpoint";
  d.metadata["format_version"] = std::to_string(kCheckpointVersion);
  d.metadata["identity"] = identity.dump();
  d.metadata["model_config"] = c.model_config;
  d.metadata["data_fingerprint"] = fp;
  d.metadata["state"] = state.dump();
  return safetensors_to_bytes(d);
}

void save_checkpoint(const std::string& path, const TrainerCheckpoint& c) {
  write_file_atomic(path, checkpoint_bytes(c));
}

TrainerCheckpoint parse_checkpoint(std::string_view bytes, const std::string& name) {
  const SafetensorsData d = parse_safetensors(bytes, name, /*require_checksum=*/true);
  auto fail = [&](const std::string& why) {
    return Error(name + ": not a usable training checkpoint: " + why);
  };
  auto meta = [&](const char* key) -> const std::string& {
    const auto it = d.metadata.find(key);
    if (it == d.metadata.end()) throw fail(std::string("it has no '") + key + "' entry");
    return it->second;
  };
  if (meta("format") != "saae-checkpoint") throw fail("its format is '" + meta("format") + "'");
  if (meta("format_version") != std::to_string(kCheckpointVersion))
    throw fail("it is of format version " + meta("format_version") + ", this build reads version " +
               std::to_string(kCheckpointVersion));
  TrainerCheckpoint c;
  c.model_config = meta("model_config");
  c.model.config = model_config_from_json(c.model_config, name);
  const ModelConfig& cfg = c.model.config;
  auto tensor = [&](const std::string& key, std::size_t size) -> const std::vector<float>& {
    const auto it = d.tensors.find(key);
    if (it == d.tensors.end()) throw fail("it has no tensor " + key);
    if (it->second.data.size() != size)
      throw fail("tensor " + key + " holds " + std::to_string(it->second.data.size()) +
                 " values, the model wants " + std::to_string(size));
    return it->second.data;
  };
  auto table = [&](const std::string& key, std::size_t width) -> const FloatTensor& {
    const auto it = d.tensors.find(key);
    if (it == d.tensors.end()) throw fail("it has no tensor " + key);
    if (it->second.shape.size() != 2 || it->second.shape[1] != static_cast<std::int64_t>(width))
      throw fail("tensor " + key + " is not a table of " + std::to_string(width) + " columns");
    return it->second;
  };
  auto whole = [&](float v, const char* what) {
    if (!(v >= 0 && v < kExactInFloat) || v != std::floor(v))
      throw fail(std::string(what) + " is not a count");
    return static_cast<long>(v);
  };
  const std::size_t ne = encoder_size(cfg), nd = decoder_size(cfg), nc = discriminator_size(cfg);
  {
    const auto& e = tensor("model.enc", ne);
    c.model.enc.assign(e.begin(), e.end());
    const auto& de = tensor("model.dec", nd);
    c.model.dec.assign(de.begin(), de.end());
    const auto& di = tensor("model.disc", nc);
    c.model.disc.assign(di.begin(), di.end());
  }
  try {
    const json state = json::parse(meta("state"));
    const json identity = json::parse(meta("identity"));
    for (const json& kv : identity)
      c.identity.emplace_back(kv.at(0).get<std::string>(), kv.at(1).get<std::string>());
    const std::pair<const char*, AdamState*> adams[] = {
        {"ae", &c.opt.ae}, {"d", &c.opt.d}, {"g", &c.opt.g}};
    const std::size_t sizes[] = {ne + nd, nc, ne};
    for (int k = 0; k < 3; ++k) {
      const auto& [key, a] = adams[k];
      const json& s = state.at("adam").at(key);
      a->t = s.at("t").get<long>();
      a->lr = s.at("lr").get<float>();
      a->beta1 = s.at("beta1").get<float>();
      a->beta2 = s.at("beta2").get<float>();
      a->eps = s.at("eps").get<float>();
      const auto& m = tensor(std::string("adam.") + key + ".m", sizes[k]);
      const auto& v = tensor(std::string("adam.") + key + ".v", sizes[k]);
      a->m = m;
      a->v = v;
      if (a->t < 0) throw fail(std::string("Adam ") + key + " has a negative step count");
    }
    c.step = state.at("step").get<long>();
    c.epoch = state.at("epoch").get<int>();
    c.position = state.at("position").get<long>();
    c.sum_rec = state.at("sum_rec").get<double>();
    c.sum_d = state.at("sum_d").get<double>();
    c.sum_g = state.at("sum_g").get<double>();
    c.sum_acc = state.at("sum_acc").get<double>();
    c.counted = state.at("counted").get<int>();
    c.batch_rng = state.at("batch_rng").get<std::string>();
    c.prior_rng = state.at("prior_rng").get<std::string>();
    c.lr = state.at("lr").get<float>();
    c.base_lr = state.at("base_lr").get<float>();
    c.nan_recoveries = state.at("nan_recoveries").get<int>();
    c.save_failures = state.at("save_failures").get<int>();
    c.seconds = state.at("seconds").get<double>();
    c.events = state.at("events").get<std::vector<std::string>>();
  } catch (const json::exception& e) {
    throw fail(std::string("its state is damaged (") + e.what() + ")");
  }
  if (c.step < 0 || c.epoch < 0 || c.position < 0 || c.counted < 0 || c.counted > c.position)
    throw fail("its step, epoch or position is out of range");
  if (!(c.lr > 0) || !(c.base_lr > 0) || !std::isfinite(c.lr) || !std::isfinite(c.base_lr))
    throw fail("its learning rate is not a positive number");
  for (const std::string* s : {&c.batch_rng, &c.prior_rng}) {
    std::mt19937_64 g;
    std::istringstream in(*s);
    in >> g;
    if (!in) throw fail("a random generator's state is damaged");
  }
  {
    const auto it = d.tensors.find("order");
    if (it == d.tensors.end() || it->second.shape.size() != 1) throw fail("it has no batch order");
    for (float v : it->second.data)
      c.order.push_back(static_cast<int>(whole(v, "the batch order")));
  }
  const FloatTensor& steps = table("history.steps", 6);
  for (std::size_t i = 0; i + 6 <= steps.data.size(); i += 6) {
    const float* r = steps.data.data() + i;
    c.history.steps.push_back(
        {whole(r[0], "a step"), static_cast<int>(whole(r[1], "an epoch")), r[2], r[3], r[4], r[5]});
  }
  const FloatTensor& epochs = table("history.epochs", 7);
  for (std::size_t i = 0; i + 7 <= epochs.data.size(); i += 7) {
    const float* r = epochs.data.data() + i;
    c.history.epochs.push_back({static_cast<int>(whole(r[0], "an epoch")), whole(r[1], "a step"),
                                r[2], r[3], r[4], r[5], r[6]});
  }
  if (static_cast<long>(c.history.steps.size()) != c.step)
    throw fail("its loss history holds " + std::to_string(c.history.steps.size()) + " steps, not " +
               std::to_string(c.step));
  if (static_cast<int>(c.history.epochs.size()) != c.epoch)
    throw fail("its loss history holds " + std::to_string(c.history.epochs.size()) +
               " epochs, not " + std::to_string(c.epoch));
  const std::string& fp = meta("data_fingerprint");
  char* end = nullptr;
  c.data_fingerprint = std::strtoull(fp.c_str(), &end, 16);
  if (fp.size() != 16 || end != fp.c_str() + fp.size())
    throw fail("its data fingerprint is damaged");
  return c;
}

TrainerCheckpoint load_checkpoint(const std::string& path) {
  return parse_checkpoint(read_file(path), path);
}

void check_checkpoint_matches(const TrainerCheckpoint& c, const std::vector<RunOption>& identity,
                              const std::string& model_config, std::uint64_t data_fingerprint,
                              const std::string& name) {
  std::vector<std::string> diffs;
  auto value_of = [](const std::vector<RunOption>& list,
                     const std::string& key) -> const std::string* {
    for (const auto& [k, v] : list)
      if (k == key) return &v;
    return nullptr;
  };
  auto shown = [](const std::string* v) {
    return v ? (v->empty() ? std::string("(none)") : *v) : "(not given)";
  };
  for (const auto& [k, v] : identity) {
    const std::string* theirs = value_of(c.identity, k);
    if (!theirs || *theirs != v)
      diffs.push_back(k + " is " + shown(&v) + " here, " + shown(theirs) + " in the checkpoint");
  }
  for (const auto& [k, v] : c.identity)
    if (!value_of(identity, k))
      diffs.push_back(k + " is (not given) here, " + shown(&v) + " in the checkpoint");
  if (diffs.empty() && model_config != c.model_config)
    diffs.push_back("the model's configuration is " + model_config + " here, " + c.model_config +
                    " in the checkpoint");
  if (diffs.empty() && data_fingerprint != c.data_fingerprint)
    diffs.push_back(
        "the training data differ (the dataset's clips, their split or the window length changed)");
  if (diffs.empty()) return;
  std::string msg = name + ": this checkpoint belongs to another run: ";
  for (std::size_t i = 0; i < diffs.size(); ++i) msg += (i ? "; " : "") + diffs[i];
  throw Error(msg +
              ". Resume with the options of that run, or train without resuming to start again");
}

}  // namespace saae
