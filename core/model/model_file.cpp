#include "core/model/model_file.h"

#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>
#include <set>

#include "core/base/atomic_file.h"
#include "core/formats/bvh.h"
#include "core/base/error.h"
#include "core/base/safetensors.h"

namespace saae {

namespace {

using nlohmann::json;

FloatTensor vec_tensor(const float* p, std::size_t n) {
  FloatTensor t;
  t.shape = {static_cast<std::int64_t>(n)};
  t.data.assign(p, p + n);
  return t;
}

// Eigen matrices are column-major; the file is row-major like PyTorch.
FloatTensor mat_tensor(const Eigen::MatrixXf& m) {
  FloatTensor t;
  t.shape = {m.rows(), m.cols()};
  t.data.resize(static_cast<std::size_t>(m.size()));
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (Eigen::Index c = 0; c < m.cols(); ++c) t.data[r * m.cols() + c] = m(r, c);
  return t;
}

json config_to_json(const ModelConfig& c) {
  json j = {{"kind", std::string(model_kind_name(c.kind))},
            {"B", c.B},
            {"T", c.T},
            {"D", c.D},
            {"H", c.H},
            {"Z", c.Z},
            {"A", c.A},
            {"E", c.E},
            {"disc_width", c.disc_width},
            {"disc_labels", c.disc_labels},
            {"prior", c.prior == PriorKind::mixture ? "mixture" : "gaussian"}};
  // Written only when set, so that a model of the reference definition has
  // the config it always had (and older readers can still open it).
  if (c.reverse_encoder) j["reverse_encoder"] = true;
  if (c.bidirectional_encoder) j["bidirectional_encoder"] = true;
  if (c.decoder_clock > 0) j["decoder_clock"] = c.decoder_clock;
  if (c.velocity_loss > 0) j["velocity_loss"] = c.velocity_loss;
  if (c.amplitude_loss > 0) j["amplitude_loss"] = c.amplitude_loss;
  return j;
}

ModelConfig config_from_json(const json& j, const std::string& name) {
  ModelConfig c;
  auto get_int = [&](const char* key) {
    if (!j.contains(key) || !j[key].is_number_integer())
      throw Error(name + ": not a usable SAAE model: config has no integer '" + key + "'");
    const long v = j[key].get<long>();
    // Sizes beyond these would not fit the file anyway; refusing them here
    // keeps a damaged config from asking for absurd allocations.
    if (v < 0 || v > (1 << 20))
      throw Error(name + ": not a usable SAAE model: config value " + key + " = " +
                  std::to_string(v) + " is out of range");
    return static_cast<int>(v);
  };
  if (!j.contains("kind") || !j["kind"].is_string())
    throw Error(name + ": not a usable SAAE model: config has no kind");
  try {
    c.kind = parse_model_kind(j["kind"].get<std::string>());
  } catch (const Error& e) {
    throw Error(name + ": not a usable SAAE model: " + e.what());
  }
  c.B = get_int("B");
  c.T = get_int("T");
  c.D = get_int("D");
  c.H = get_int("H");
  c.Z = get_int("Z");
  c.A = get_int("A");
  c.E = get_int("E");
  c.disc_width = get_int("disc_width");
  // Files written before the discriminator could see the labels have no key.
  if (j.contains("disc_labels")) {
    if (!j["disc_labels"].is_boolean())
      throw Error(name + ": not a usable SAAE model: config disc_labels is not true or false");
    c.disc_labels = j["disc_labels"].get<bool>() && c.kind == ModelKind::csaae;
  }
  // Files of the reference definition, and all written before these existed, have neither key.
  if (j.contains("reverse_encoder")) {
    if (!j["reverse_encoder"].is_boolean())
      throw Error(name + ": not a usable SAAE model: config reverse_encoder is not true or false");
    c.reverse_encoder = j["reverse_encoder"].get<bool>();
  }
  if (j.contains("bidirectional_encoder")) {
    if (!j["bidirectional_encoder"].is_boolean())
      throw Error(name +
                  ": not a usable SAAE model: config bidirectional_encoder is not true or false");
    c.bidirectional_encoder = j["bidirectional_encoder"].get<bool>();
    if (c.bidirectional_encoder && c.reverse_encoder)
      throw Error(
          name +
          ": not a usable SAAE model: config sets both reverse_encoder and bidirectional_encoder");
  }
  if (j.contains("decoder_clock")) {
    c.decoder_clock = get_int("decoder_clock");
    if (c.decoder_clock > max_decoder_clock)
      throw Error(name + ": not a usable SAAE model: config decoder_clock = " +
                  std::to_string(c.decoder_clock) + " is more than " +
                  std::to_string(max_decoder_clock) + " octaves");
  }
  // How the model was trained, kept so that training it on keeps the loss.
  auto read_weight = [&](const char* key, float max, float& out) {
    if (!j.contains(key)) return;
    const json& v = j[key];
    if (!v.is_number() || !std::isfinite(v.get<double>()) || v.get<double>() < 0 ||
        v.get<double>() > max)
      throw Error(name + ": not a usable SAAE model: config " + key +
                  " is not a weight from 0 to " + std::to_string(static_cast<int>(max)));
    out = v.get<float>();
  };
  read_weight("velocity_loss", max_velocity_loss, c.velocity_loss);
  read_weight("amplitude_loss", max_amplitude_loss, c.amplitude_loss);
  const std::string prior = j.value("prior", "gaussian");
  if (prior == "mixture") c.prior = PriorKind::mixture;
  else if (prior == "gaussian") c.prior = PriorKind::gaussian;
  else throw Error(name + ": not a usable SAAE model: unknown prior '" + prior + "'");
  if (c.D < 1 || c.H < 1 || c.Z < 1 || c.T < 1 || c.B < 1 || c.disc_width < 1)
    throw Error(name + ": not a usable SAAE model: config has a zero size");
  return c;
}

json training_to_json(const TrainingSummary& t) {
  return {{"epochs", t.epochs}, {"steps", t.steps},   {"L_rec", t.L_rec},
          {"L_D", t.L_D},       {"L_G", t.L_G},       {"disc_acc", t.disc_acc},
          {"val_L_rec", t.val_L_rec}, {"lr", t.lr}, {"seconds", t.seconds}};
}

TrainingSummary training_from_json(const json& j) {
  TrainingSummary t;
  t.epochs = j.value("epochs", 0);
  t.steps = j.value("steps", 0L);
  t.L_rec = j.value("L_rec", 0.0f);
  t.L_D = j.value("L_D", 0.0f);
  t.L_G = j.value("L_G", 0.0f);
  t.disc_acc = j.value("disc_acc", 0.0f);
  t.val_L_rec = j.value("val_L_rec", 0.0f);
  t.lr = j.value("lr", 0.0f);
  t.seconds = j.value("seconds", 0.0);
  return t;
}

json parse_json_metadata(const std::map<std::string, std::string>& meta, const std::string& key,
                         const std::string& name) {
  try {
    return json::parse(meta.at(key));
  } catch (const json::exception& e) {
    throw Error(name + ": not a usable SAAE model: metadata " + key + " is not valid JSON (" +
                e.what() + ")");
  }
}

std::vector<std::string> names_from_json(const json& j, const std::string& key,
                                         const std::string& name) {
  if (!j.is_array()) throw Error(name + ": not a usable SAAE model: " + key + " is not a list");
  std::vector<std::string> out;
  for (const auto& v : j) {
    if (!v.is_string())
      throw Error(name + ": not a usable SAAE model: " + key + " holds a non-string");
    out.push_back(v.get<std::string>());
  }
  return out;
}

Channel channel_from_name(const std::string& s, const std::string& name) {
  for (int c = 0; c < 6; ++c)
    if (s == channel_name(static_cast<Channel>(c))) return static_cast<Channel>(c);
  throw Error(name + ": skeleton has an unknown channel '" + s + "'");
}

}  // namespace

std::string skeleton_to_json(const Skeleton& skeleton) {
  json joints = json::array();
  for (const auto& jt : skeleton.joints) {
    json channels = json::array();
    for (auto c : jt.channels) channels.push_back(channel_name(c));
    json o = {{"name", jt.name},
              {"parent", jt.parent},
              {"offset", {jt.offset.x(), jt.offset.y(), jt.offset.z()}},
              {"channels", channels}};
    if (jt.has_end_site) o["end_site"] = {jt.end_site.x(), jt.end_site.y(), jt.end_site.z()};
    joints.push_back(o);
  }
  return joints.dump();
}

Skeleton skeleton_from_json(const std::string& text, const std::string& name) {
  Skeleton s;
  try {
    const json j = json::parse(text);
    if (!j.is_array()) throw Error(name + ": skeleton is not a list of joints");
    for (const auto& o : j) {
      Joint jt;
      jt.name = o.at("name").get<std::string>();
      jt.parent = o.at("parent").get<int>();
      const auto off = o.at("offset").get<std::vector<float>>();
      if (off.size() != 3) throw Error(name + ": skeleton joint " + jt.name + " has a bad offset");
      jt.offset = {off[0], off[1], off[2]};
      for (const auto& c : o.at("channels")) jt.channels.push_back(channel_from_name(c.get<std::string>(), name));
      if (o.contains("end_site")) {
        const auto e = o["end_site"].get<std::vector<float>>();
        if (e.size() != 3) throw Error(name + ": skeleton joint " + jt.name + " has a bad end site");
        jt.has_end_site = true;
        jt.end_site = {e[0], e[1], e[2]};
      }
      // Parents come before children (core/motion/skeleton.h), which also rules out cycles.
      if (jt.parent < -1 || jt.parent >= s.joint_count() || (jt.parent == -1) != s.joints.empty())
        throw Error(name + ": skeleton joint " + jt.name + " has an invalid parent");
      s.joints.push_back(std::move(jt));
    }
  } catch (const json::exception& e) {
    throw Error(name + ": skeleton metadata is malformed (" + e.what() + ")");
  }
  return s;
}

std::string skeleton_to_bvh_hierarchy(const Skeleton& skeleton) {
  // write_bvh of a one-frame rest motion gives the conventional hierarchy
  // every BVH tool reads; the model file keeps only its HIERARCHY section,
  // since the motion of the rest pose says nothing the hierarchy does not.
  // A model trained on bare windows (no dataset) has no skeleton: empty text.
  if (skeleton.joints.empty()) return "";
  const BvhWriteResult w = write_bvh(make_rest_motion(skeleton, 1, 1.0f / 30.0f));
  const std::size_t motion = w.text.find("\nMOTION\n");
  if (motion == std::string::npos) throw Error("model file: the skeleton could not be written as BVH");
  return w.text.substr(0, motion + 1);
}

Skeleton skeleton_from_bvh_hierarchy(const std::string& text, const std::string& name) {
  // An empty motion section turns the stored hierarchy into a complete BVH
  // file, so the ordinary parser (with its line:col messages) reads it.
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) return {};
  std::string bvh = text;
  if (!bvh.empty() && bvh.back() != '\n') bvh += '\n';
  bvh += "MOTION\nFrames: 0\nFrame Time: 0.0333333\n";
  try {
    return parse_bvh(bvh, name + " (skeleton metadata)").motion.skeleton;
  } catch (const Error& e) {
    throw Error(std::string("not a usable SAAE model: its skeleton hierarchy is damaged: ") + e.what());
  }
}

std::string training_data_json(const TrainingDataRecord& r) {
  json j{{"dataset_id", r.dataset_id},
         {"source", r.source},
         {"split_by", std::string(split_by_name(r.split_by))},
         {"split_seed", r.split_seed},
         {"stride", r.stride},
         {"fps", r.fps},
         {"train", r.train},
         {"val", r.val}};
  if (r.split_by == SplitBy::take)
    j["takes"] = {{"train", r.train_takes}, {"val", r.val_takes}, {"test", r.test_takes}};
  return j.dump();
}

TrainingDataRecord training_data_from_json(const std::string& text, const std::string& name) {
  const std::string what = name + ": not a usable SAAE model: metadata training_data ";
  TrainingDataRecord r;
  try {
    const json j = json::parse(text);
    if (!j.is_object()) throw Error(what + "is not an object");
    r.dataset_id = j.at("dataset_id").get<std::string>();
    r.source = j.at("source").get<std::string>();
    const std::string by = j.at("split_by").get<std::string>();
    if (by != "clip" && by != "take")
      throw Error(what + "has split_by '" + by + "', not clip or take");
    r.split_by = parse_split_by(by);
    r.split_seed = j.at("split_seed").get<std::uint64_t>();
    r.stride = j.at("stride").get<int>();
    r.fps = j.at("fps").get<float>();
    r.train = j.at("train").get<std::vector<std::string>>();
    r.val = j.at("val").get<std::vector<std::string>>();
    if (r.split_by == SplitBy::take) {
      const json& t = j.at("takes");
      r.train_takes = t.at("train").get<std::vector<int>>();
      r.val_takes = t.at("val").get<std::vector<int>>();
      r.test_takes = t.at("test").get<std::vector<int>>();
    }
  } catch (const json::exception& e) {
    throw Error(what + "is malformed (" + e.what() + ")");
  }
  if (r.stride < 1 || r.train.empty() || !(r.fps >= 0))
    throw Error(what + "has no training clips, or a stride or frame rate out of range");
  return r;
}

std::map<std::string, std::string> model_file_data_metadata(const ModelBundle& b) {
  return {{"activities", json(b.activities).dump()},
          {"emotions", json(b.emotions).dump()},
          {"skeleton", skeleton_to_bvh_hierarchy(b.skeleton)},
          {"frame_time", json(b.frame_time).dump()},
          {"feature_layout", b.feature_layout.empty() ? "{}" : b.feature_layout}};
}

std::string model_config_json(const ModelConfig& config) {
  return config_to_json(config).dump();
}

ModelConfig model_config_from_json(const std::string& text, const std::string& name) {
  return config_from_json(parse_json_metadata({{"config", text}}, "config", name), name);
}

std::string model_file_bytes(const ModelBundle& b) {
  const ModelConfig& cfg = b.model.config;
  const auto D = static_cast<std::size_t>(cfg.D);
  const auto Z = static_cast<Eigen::Index>(cfg.Z);
  if (b.norm_mean.size() != D || b.norm_std.size() != D)
    throw Error("model file: normalisation statistics have " + std::to_string(b.norm_mean.size()) +
                " values, the model has D = " + std::to_string(D));
  if (b.model.enc.size() != encoder_size(cfg) || b.model.dec.size() != decoder_size(cfg) ||
      b.model.disc.size() != discriminator_size(cfg))
    throw Error("model file: the weights do not match the configuration");

  SafetensorsData st;
  SaaeModel copy = b.model;  // named_tensors gives mutable views
  for (const NamedTensor& t : named_tensors(copy)) {
    FloatTensor ft;
    ft.shape.assign(t.shape.begin(), t.shape.end());
    ft.data.assign(t.data, t.data + t.size());
    st.tensors[t.name] = std::move(ft);
  }
  st.tensors["norm.mean"] = vec_tensor(b.norm_mean.data(), D);
  st.tensors["norm.std"] = vec_tensor(b.norm_std.data(), D);
  if (b.gaussian) {
    if (b.gaussian->mean.size() != Z || b.gaussian->chol.rows() != Z || b.gaussian->chol.cols() != Z)
      throw Error("model file: the latent Gaussian does not match Z");
    st.tensors["latent.gauss_mean"] = vec_tensor(b.gaussian->mean.data(), cfg.Z);
    st.tensors["latent.gauss_chol"] = mat_tensor(b.gaussian->chol);
  }
  if (b.pca) {
    if (b.pca->mean.size() != Z || b.pca->axes.cols() != Z || b.pca->var.size() != b.pca->axes.rows())
      throw Error("model file: the latent PCA does not match Z");
    st.tensors["latent.pca_mean"] = vec_tensor(b.pca->mean.data(), cfg.Z);
    st.tensors["latent.pca_axes"] = mat_tensor(b.pca->axes);
    st.tensors["latent.pca_var"] = vec_tensor(b.pca->var.data(), b.pca->var.size());
  }
  if (b.label_latents) {
    const LabelLatents& l = *b.label_latents;
    const Eigen::Index P = static_cast<Eigen::Index>(cfg.A) * cfg.E;
    if (l.A != cfg.A || l.E != cfg.E || l.mean.rows() != P || l.mean.cols() != Z || l.std.size() != Z ||
        static_cast<Eigen::Index>(l.count.size()) != P)
      throw Error("model file: the label latents do not match the model's labels and Z");
    std::vector<float> count(l.count.begin(), l.count.end());
    st.tensors["latent.label_mean"] = mat_tensor(l.mean);
    st.tensors["latent.label_std"] = vec_tensor(l.std.data(), cfg.Z);
    st.tensors["latent.label_count"] = vec_tensor(count.data(), count.size());
  }
  if (b.detail) {
    const DetailNoise& d = *b.detail;
    if (d.D != cfg.D || d.A != std::max<int>(1, static_cast<int>(b.activities.size())) ||
        d.E != std::max<int>(1, static_cast<int>(b.emotions.size())) || !detail_noise_valid(d))
      throw Error("model file: the detail noise does not match the model's labels and features");
    FloatTensor t;
    t.shape = {static_cast<std::int64_t>(d.A) * d.E, d.D, kDetailStride};
    t.data = d.ar;
    st.tensors["detail.ar"] = std::move(t);
  }
  auto& m = st.metadata;
  m["format"] = "saae-model";
  m["format_version"] = std::to_string(kModelFileVersion);
  m["model_kind"] = std::string(model_kind_name(cfg.kind));
  m["config"] = config_to_json(cfg).dump();
  for (auto& [k, v] : model_file_data_metadata(b)) m[k] = std::move(v);
  m["training"] = training_to_json(b.training).dump();
  if (b.training_data) m["training_data"] = training_data_json(*b.training_data);
  return safetensors_to_bytes(st);
}

void save_model_file(const std::string& path, const ModelBundle& bundle) {
  write_file_atomic(path, model_file_bytes(bundle));
}

ModelBundle parse_model_file(std::string_view bytes, const std::string& name) {
  SafetensorsData st = parse_safetensors(bytes, name, /*require_checksum=*/false);
  const auto& meta = st.metadata;
  // The format key first: a safetensors file from another tool is "not a
  // SAAE model", which says more than "no checksum".
  for (const char* key : {"format", "format_version", "model_kind", "config", "activities",
                          "emotions", "skeleton", "frame_time", "feature_layout", "training",
                          kSafetensorsChecksumKey}) {
    if (!meta.count(key)) throw Error(name + ": not a SAAE model: missing metadata key " + key);
  }
  if (meta.at("format") != "saae-model")
    throw Error(name + ": not a SAAE model: format is '" + meta.at("format") + "'");
  if (meta.at("format_version") != std::to_string(kModelFileVersion))
    throw Error(name + ": unsupported SAAE model format version " + meta.at("format_version") +
                " (this build reads version " + std::to_string(kModelFileVersion) + ")");

  ModelBundle b;
  const ModelConfig cfg = config_from_json(parse_json_metadata(meta, "config", name), name);
  if (meta.at("model_kind") != model_kind_name(cfg.kind))
    throw Error(name + ": not a usable SAAE model: model_kind " + meta.at("model_kind") +
                " disagrees with the config");
  // Shapes are checked against the configuration before anything is copied;
  // sizes are bounded by the tensors actually present in the file.
  std::set<std::string> used;
  b.model.config = cfg;
  std::size_t want = 0;
  for (auto* f : {&encoder_size, &decoder_size, &discriminator_size}) want += f(cfg);
  std::size_t have = 0;
  for (const auto& [k, t] : st.tensors) have += t.data.size();
  if (want > have)
    throw Error(name + ": not a usable SAAE model: the config needs " + std::to_string(want) +
                " weights, the file holds " + std::to_string(have) + " values");
  b.model.enc.assign(encoder_size(cfg), 0.0f);
  b.model.dec.assign(decoder_size(cfg), 0.0f);
  b.model.disc.assign(discriminator_size(cfg), 0.0f);
  for (const NamedTensor& t : named_tensors(b.model)) {
    const auto it = st.tensors.find(t.name);
    if (it == st.tensors.end())
      throw Error(name + ": not a usable SAAE model: missing tensor " + t.name);
    const std::vector<std::int64_t> shape(t.shape.begin(), t.shape.end());
    if (it->second.shape != shape)
      throw Error(name + ": not a usable SAAE model: tensor " + t.name +
                  " has the wrong shape for the stored config");
    std::memcpy(t.data, it->second.data.data(), t.size() * sizeof(float));
    used.insert(t.name);
  }
  auto take_vec = [&](const std::string& key, std::size_t n, bool required) -> const FloatTensor* {
    const auto it = st.tensors.find(key);
    if (it == st.tensors.end()) {
      if (required) throw Error(name + ": not a usable SAAE model: missing tensor " + key);
      return nullptr;
    }
    if (n != 0 && (it->second.shape.size() != 1 || it->second.data.size() != n))
      throw Error(name + ": not a usable SAAE model: tensor " + key + " should have " +
                  std::to_string(n) + " values");
    used.insert(key);
    return &it->second;
  };
  auto take_mat = [&](const std::string& key, long rows, long cols) {
    const FloatTensor* t = take_vec(key, 0, true);
    if (t->shape.size() != 2 || (rows >= 0 && t->shape[0] != rows) || t->shape[1] != cols)
      throw Error(name + ": not a usable SAAE model: tensor " + key + " has the wrong shape");
    Eigen::MatrixXf m(t->shape[0], t->shape[1]);
    for (Eigen::Index r = 0; r < m.rows(); ++r)
      for (Eigen::Index c = 0; c < m.cols(); ++c) m(r, c) = t->data[r * m.cols() + c];
    return m;
  };
  const FloatTensor* mean = take_vec("norm.mean", cfg.D, true);
  const FloatTensor* sd = take_vec("norm.std", cfg.D, true);
  b.norm_mean = mean->data;
  b.norm_std = sd->data;
  for (float s : b.norm_std)
    if (!(s > 0) || !std::isfinite(s))
      throw Error(name + ": not a usable SAAE model: norm.std has a non-positive value");
  if (const FloatTensor* gm = take_vec("latent.gauss_mean", cfg.Z, false)) {
    LatentGaussian g;
    g.mean = Eigen::Map<const Eigen::VectorXf>(gm->data.data(), cfg.Z);
    g.chol = take_mat("latent.gauss_chol", cfg.Z, cfg.Z);
    b.gaussian = std::move(g);
  }
  if (const FloatTensor* pm = take_vec("latent.pca_mean", cfg.Z, false)) {
    LatentPca p;
    p.mean = Eigen::Map<const Eigen::VectorXf>(pm->data.data(), cfg.Z);
    p.axes = take_mat("latent.pca_axes", -1, cfg.Z);
    const FloatTensor* var = take_vec("latent.pca_var", static_cast<std::size_t>(p.axes.rows()), true);
    p.var = Eigen::Map<const Eigen::VectorXf>(var->data.data(), p.axes.rows());
    b.pca = std::move(p);
  }
  if (st.tensors.count("latent.label_mean")) {
    if (cfg.A < 1 || cfg.E < 1)
      throw Error(name + ": not a usable SAAE model: label latents in a model without both label kinds");
    const std::size_t P = static_cast<std::size_t>(cfg.A) * cfg.E;
    LabelLatents l;
    l.A = cfg.A;
    l.E = cfg.E;
    l.mean = take_mat("latent.label_mean", static_cast<long>(P), cfg.Z);
    const FloatTensor* sd_l = take_vec("latent.label_std", cfg.Z, true);
    l.std = Eigen::Map<const Eigen::VectorXf>(sd_l->data.data(), cfg.Z);
    const FloatTensor* count = take_vec("latent.label_count", P, true);
    for (float c : count->data) {
      if (!(c >= 0) || c != std::floor(c) || c > 2e9f)
        throw Error(name + ": not a usable SAAE model: latent.label_count holds a value that is not a count");
      l.count.push_back(static_cast<int>(c));
    }
    if (!l.mean.allFinite() || !l.std.allFinite() || (l.std.array() <= 0).any())
      throw Error(name + ": not a usable SAAE model: the label latents hold a non-finite or non-positive value");
    b.label_latents = std::move(l);
  }
  const FloatTensor* detail = nullptr;
  if (const auto it = st.tensors.find("detail.ar"); it != st.tensors.end()) {
    detail = &it->second;
    used.insert(it->first);
  }
  for (const auto& [k, t] : st.tensors)
    if (!used.count(k)) throw Error(name + ": not a usable SAAE model: unknown tensor " + k);

  b.activities = names_from_json(parse_json_metadata(meta, "activities", name), "activities", name);
  b.emotions = names_from_json(parse_json_metadata(meta, "emotions", name), "emotions", name);
  if (cfg.kind == ModelKind::csaae &&
      (static_cast<int>(b.activities.size()) != cfg.A || static_cast<int>(b.emotions.size()) != cfg.E))
    throw Error(name + ": not a usable SAAE model: " + std::to_string(b.activities.size()) +
                " activity and " + std::to_string(b.emotions.size()) +
                " emotion names for a model of A = " + std::to_string(cfg.A) +
                ", E = " + std::to_string(cfg.E));
  if (detail) {
    DetailNoise d;
    d.A = std::max<int>(1, static_cast<int>(b.activities.size()));
    d.E = std::max<int>(1, static_cast<int>(b.emotions.size()));
    d.D = cfg.D;
    if (detail->shape !=
        std::vector<std::int64_t>{static_cast<std::int64_t>(d.A) * d.E, d.D, kDetailStride})
      throw Error(name + ": not a usable SAAE model: tensor detail.ar should be (" +
                  std::to_string(d.A * d.E) + ", " + std::to_string(d.D) + ", " +
                  std::to_string(kDetailStride) +
                  "), one row of AR coefficients per label pair and feature");
    d.ar = detail->data;
    if (!detail_noise_valid(d))
      throw Error(
          name +
          ": not a usable SAAE model: tensor detail.ar holds a non-finite value or a process "
          "that is not stationary");
    b.detail = std::move(d);
  }
  // Files written before the skeleton became BVH text hold a JSON joint list.
  const std::string& sk = meta.at("skeleton");
  const std::size_t first = sk.find_first_not_of(" \t\r\n");
  b.skeleton = first != std::string::npos && sk[first] == '['
                   ? skeleton_from_json(sk, name)
                   : skeleton_from_bvh_hierarchy(sk, name);
  const json ft = parse_json_metadata(meta, "frame_time", name);
  if (!ft.is_number() || !(ft.get<double>() > 0))
    throw Error(name + ": not a usable SAAE model: frame_time is not a positive number");
  b.frame_time = ft.get<float>();
  b.feature_layout = meta.at("feature_layout");
  parse_json_metadata(meta, "feature_layout", name);  // must at least be JSON
  try {
    b.training = training_from_json(parse_json_metadata(meta, "training", name));
  } catch (const json::exception& e) {
    throw Error(name + ": not a usable SAAE model: metadata training is malformed (" + e.what() + ")");
  }
  if (const auto it = meta.find("training_data"); it != meta.end())
    b.training_data = training_data_from_json(it->second, name);
  return b;
}

ModelBundle load_model_file(const std::string& path) {
  return parse_model_file(read_file(path), path);
}

}  // namespace saae
