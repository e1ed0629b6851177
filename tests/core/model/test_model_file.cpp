#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include "core/base/atomic_file.h"
#include "core/formats/bvh.h"
#include "core/base/error.h"
#include "core/model/model_file.h"
#include "core/base/safetensors.h"
#include "tests/test_paths.h"

using namespace saae;

namespace {

Skeleton two_joints() {
  Skeleton s;
  s.joints.push_back({"Hips", -1, {0, 90, 0}, {Channel::Xposition, Channel::Yposition,
                                              Channel::Zposition, Channel::Zrotation,
                                              Channel::Xrotation, Channel::Yrotation}});
  Joint spine{"Spine", 0, {0, 10, 0}, {Channel::Zrotation, Channel::Xrotation, Channel::Yrotation}};
  spine.has_end_site = true;
  spine.end_site = {0, 5, 1};
  s.joints.push_back(spine);
  return s;
}

ModelBundle tiny_bundle(ModelKind kind) {
  ModelBundle b;
  b.model = make_model(model_preset("tiny", kind, 12, 3, 2), 11);
  for (int d = 0; d < 12; ++d) {
    b.norm_mean.push_back(0.1f * d);
    b.norm_std.push_back(1.0f + 0.5f * d);
  }
  const int Z = b.model.config.Z;
  LatentGaussian g;
  g.mean = Eigen::VectorXf::LinSpaced(Z, -1, 1);
  g.chol = Eigen::MatrixXf::Identity(Z, Z) * 0.5f;
  g.chol(3, 1) = 0.25f;  // off-diagonal: catches a transposed write
  b.gaussian = g;
  LatentPca p;
  p.mean = Eigen::VectorXf::Constant(Z, 0.5f);
  p.axes = Eigen::MatrixXf::Identity(Z, Z).topRows(3);
  p.axes(0, 1) = 0.5f;
  p.var = Eigen::Vector3f(3, 2, 1);
  b.pca = p;
  b.activities = {"walk", "run", "dance"};
  b.emotions = {"happy", "sad"};
  b.skeleton = two_joints();
  b.frame_time = 1.0f / 60.0f;
  b.feature_layout = R"({"rotation":"6d","root":4})";
  b.training.epochs = 3;
  b.training.steps = 42;
  b.training.L_rec = 0.25f;
  return b;
}

std::string load_error(const std::string& bytes) {
  try {
    parse_model_file(bytes, "m.safetensors");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("model file round trip restores weights, statistics, labels and skeleton",
          "[model_file]") {
  const ModelBundle b = tiny_bundle(ModelKind::csaae);
  const auto dir = test::scratch_dir("model_file_round_trip");
  const std::string path = (dir / "m.safetensors").string();
  save_model_file(path, b);
  const ModelBundle r = load_model_file(path);
  CHECK(r.model.config.kind == ModelKind::csaae);
  CHECK(r.model.config.H == b.model.config.H);
  CHECK(r.model.enc == b.model.enc);
  CHECK(r.model.dec == b.model.dec);
  CHECK(r.model.disc == b.model.disc);
  CHECK(r.norm_mean == b.norm_mean);
  CHECK(r.norm_std == b.norm_std);
  REQUIRE(r.gaussian);
  CHECK(r.gaussian->mean == b.gaussian->mean);
  CHECK(r.gaussian->chol == b.gaussian->chol);
  REQUIRE(r.pca);
  CHECK(r.pca->axes == b.pca->axes);
  CHECK(r.pca->var == b.pca->var);
  CHECK(r.activities == b.activities);
  CHECK(r.emotions == b.emotions);
  REQUIRE(r.skeleton.joint_count() == 2);
  CHECK(r.skeleton.joints[1].name == "Spine");
  CHECK(r.skeleton.joints[1].parent == 0);
  CHECK(r.skeleton.joints[1].has_end_site);
  CHECK(r.skeleton.joints[1].end_site.z() == 1.0f);
  CHECK(r.skeleton.rotation_order_name(0) == "ZXY");
  CHECK(r.frame_time == b.frame_time);
  CHECK(r.feature_layout == b.feature_layout);
  CHECK(r.training.steps == 42);
  CHECK(r.training.L_rec == 0.25f);

  // The loaded model computes exactly what the saved one did.
  const ModelConfig& cfg = b.model.config;
  std::vector<float> z(static_cast<std::size_t>(2) * cfg.Z), c(2 * cfg.C(), 0.0f);
  for (std::size_t i = 0; i < z.size(); ++i) z[i] = std::sin(0.7f * static_cast<float>(i));
  c[0] = c[cfg.A] = c[cfg.C() + 1] = c[cfg.C() + cfg.A + 1] = 1;
  std::vector<float> y1(static_cast<std::size_t>(2) * cfg.T * cfg.D), y2(y1.size());
  Workspace ws;
  decode(b.model, z.data(), c.data(), 2, cfg.T, y1.data(), ws);
  decode(r.model, z.data(), c.data(), 2, cfg.T, y2.data(), ws);
  CHECK(y1 == y2);
}

TEST_CASE("model file tensors carry the PyTorch peer's names and shapes", "[model_file]") {
  const ModelBundle b = tiny_bundle(ModelKind::csaae);
  const SafetensorsData st = parse_safetensors(model_file_bytes(b), "m", true);
  const ModelConfig& cfg = b.model.config;
  REQUIRE(st.tensors.count("enc.weight_ih_l0"));
  CHECK(st.tensors.at("enc.weight_ih_l0").shape ==
        std::vector<std::int64_t>{3 * cfg.H, cfg.D + cfg.C()});
  CHECK(st.tensors.at("dec_y.bias").shape == std::vector<std::int64_t>{cfg.D});
  CHECK(st.tensors.at("disc.4.weight").shape == std::vector<std::int64_t>{1, cfg.disc_width});
  CHECK(st.tensors.at("norm.std").data == b.norm_std);
  CHECK(st.metadata.at("model_kind") == "csaae");
  CHECK(st.metadata.at("format") == "saae-model");
}

TEST_CASE("model file keeps a discriminator that sees the labels", "[model_file]") {
  ModelBundle b = tiny_bundle(ModelKind::csaae);
  ModelConfig cfg = b.model.config;
  cfg.disc_labels = true;
  b.model = make_model(cfg, 5);
  const SafetensorsData st = parse_safetensors(model_file_bytes(b), "m", true);
  // The first layer reads [z ; c]: Z + A + E inputs.
  CHECK(st.tensors.at("disc.0.weight").shape == std::vector<std::int64_t>{cfg.disc_width, cfg.Z + cfg.A + cfg.E});
  const ModelBundle r = parse_model_file(model_file_bytes(b), "m.safetensors");
  CHECK(r.model.config.disc_labels);
  CHECK(r.model.disc == b.model.disc);
  // A file of the reference model reads back without it.
  const ModelBundle plain = parse_model_file(model_file_bytes(tiny_bundle(ModelKind::csaae)), "p.safetensors");
  CHECK_FALSE(plain.model.config.disc_labels);
  CHECK(plain.model.disc.size() == discriminator_size(plain.model.config));
  CHECK(discriminator_size(r.model.config) ==
        discriminator_size(plain.model.config) + static_cast<std::size_t>(cfg.disc_width) * (cfg.A + cfg.E));
}

TEST_CASE("model file keeps a bidirectional encoder under PyTorch's names", "[model_file]") {
  ModelBundle b = tiny_bundle(ModelKind::csaae);
  ModelConfig cfg = b.model.config;
  cfg.bidirectional_encoder = true;
  b.model = make_model(cfg, 5);
  const std::string bytes = model_file_bytes(b);
  const SafetensorsData st = parse_safetensors(bytes, "m", true);
  // nn.GRU(bidirectional=True)'s second direction, and z made of both last states.
  CHECK(st.tensors.at("enc.weight_ih_l0_reverse").shape ==
        std::vector<std::int64_t>{3 * cfg.H, cfg.D + cfg.C()});
  CHECK(st.tensors.at("enc.bias_hh_l0_reverse").shape == std::vector<std::int64_t>{3 * cfg.H});
  CHECK(st.tensors.at("enc_z.weight").shape == std::vector<std::int64_t>{cfg.Z, 2 * cfg.H});
  const ModelBundle r = parse_model_file(bytes, "m.safetensors");
  CHECK(r.model.config.bidirectional_encoder);
  CHECK_FALSE(r.model.config.reverse_encoder);
  std::vector<float> x(static_cast<std::size_t>(cfg.T) * cfg.D), c(cfg.C(), 0.0f), z1(cfg.Z),
      z2(cfg.Z);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = std::sin(0.1f * static_cast<float>(i));
  c[0] = c[cfg.A] = 1;
  Workspace ws;
  encode(b.model, x.data(), c.data(), 1, cfg.T, z1.data(), ws);
  encode(r.model, x.data(), c.data(), 1, cfg.T, z2.data(), ws);
  CHECK(z1 == z2);
  // Both ways and last frame first at once is a damaged file.
  SafetensorsData bad = st;
  std::string config = bad.metadata["config"];
  config.replace(config.find("\"bidirectional_encoder\":true"), 28,
                 "\"bidirectional_encoder\":true,\"reverse_encoder\":true");
  bad.metadata["config"] = config;
  CHECK_THROWS_WITH(parse_model_file(safetensors_to_bytes(bad), "bad.safetensors"),
                    Catch::Contains("bad.safetensors") &&
                        Catch::Contains("both reverse_encoder and bidirectional_encoder"));
}

TEST_CASE("model file keeps the weights of the velocity and amplitude losses it was trained with",
          "[model_file]") {
  ModelBundle b = tiny_bundle(ModelKind::csaae);
  b.model.config.velocity_loss = 10;
  b.model.config.amplitude_loss = 2.5f;
  const SafetensorsData st = parse_safetensors(model_file_bytes(b), "m", true);
  const ModelConfig back = parse_model_file(model_file_bytes(b), "m.safetensors").model.config;
  CHECK(back.velocity_loss == 10.0f);
  CHECK(back.amplitude_loss == 2.5f);
  // A file trained without them has no keys, as before they existed.
  const ModelBundle plain = tiny_bundle(ModelKind::csaae);
  CHECK(model_file_bytes(plain).find("velocity_loss") == std::string::npos);
  CHECK(model_file_bytes(plain).find("amplitude_loss") == std::string::npos);
  const ModelConfig plain_back =
      parse_model_file(model_file_bytes(plain), "p.safetensors").model.config;
  CHECK(plain_back.velocity_loss == 0.0f);
  CHECK(plain_back.amplitude_loss == 0.0f);
  for (const std::string key : {"velocity_loss", "amplitude_loss"})
    for (const char* value : {"-1", "1e9", "\"ten\""}) {
      SafetensorsData bad = st;
      std::string config = bad.metadata["config"];
      const std::size_t at = config.find("\"" + key + "\":");
      REQUIRE(at != std::string::npos);
      const std::size_t end = config.find_first_of(",}", at);
      config.replace(at, end - at, "\"" + key + "\":" + value);
      bad.metadata["config"] = config;
      CAPTURE(key, value);
      CHECK_THROWS_WITH(parse_model_file(safetensors_to_bytes(bad), "bad.safetensors"),
                        Catch::Contains("bad.safetensors") && Catch::Contains(key));
    }
}

TEST_CASE("model file keeps a reversed encoder and the decoder's clock", "[model_file]") {
  ModelBundle b = tiny_bundle(ModelKind::csaae);
  ModelConfig cfg = b.model.config;
  cfg.reverse_encoder = true;
  cfg.decoder_clock = 5;
  b.model = make_model(cfg, 5);
  const std::string bytes = model_file_bytes(b);
  const SafetensorsData st = parse_safetensors(bytes, "m", true);
  // The decoder's GRU reads 10 clock inputs before [z ; c].
  CHECK(st.tensors.at("dec.weight_ih_l0").shape ==
        std::vector<std::int64_t>{3 * cfg.H, 10 + cfg.Z + cfg.C()});
  const ModelBundle r = parse_model_file(bytes, "m.safetensors");
  CHECK(r.model.config.reverse_encoder);
  CHECK(r.model.config.decoder_clock == 5);
  // It decodes and encodes as the saved model did.
  std::vector<float> z(static_cast<std::size_t>(cfg.Z), 0.3f), c(cfg.C(), 0.0f);
  c[0] = c[cfg.A] = 1;
  std::vector<float> y1(static_cast<std::size_t>(cfg.T) * cfg.D), y2(y1.size()), z1(z.size()),
      z2(z.size());
  Workspace ws;
  decode(b.model, z.data(), c.data(), 1, cfg.T, y1.data(), ws);
  decode(r.model, z.data(), c.data(), 1, cfg.T, y2.data(), ws);
  CHECK(y1 == y2);
  encode(b.model, y1.data(), c.data(), 1, cfg.T, z1.data(), ws);
  encode(r.model, y1.data(), c.data(), 1, cfg.T, z2.data(), ws);
  CHECK(z1 == z2);
  // One workspace serves a model that reads forwards, then one that reads
  // backwards and is the same size otherwise: the second gets its buffer.
  ModelConfig fwd_cfg = cfg;
  fwd_cfg.reverse_encoder = false;
  fwd_cfg.decoder_clock = 0;
  ModelConfig rev_cfg = fwd_cfg;
  rev_cfg.reverse_encoder = true;
  std::vector<float> za(z.size()), zb(z.size()), zf(z.size());
  Workspace shared, fresh;
  encode(make_model(fwd_cfg, 3), y1.data(), c.data(), 1, cfg.T, za.data(), shared);
  encode(make_model(rev_cfg, 3), y1.data(), c.data(), 1, cfg.T, zb.data(), shared);
  encode(make_model(rev_cfg, 3), y1.data(), c.data(), 1, cfg.T, zf.data(), fresh);
  CHECK(zb == zf);
  CHECK(za != zb);
  // A reference model's config has neither key, as files had before them.
  const std::string plain =
      parse_safetensors(model_file_bytes(tiny_bundle(ModelKind::csaae)), "p", true)
          .metadata.at("config");
  CHECK(plain.find("reverse_encoder") == std::string::npos);
  CHECK(plain.find("decoder_clock") == std::string::npos);
  // A clock of more octaves than any window needs is a damaged file.
  SafetensorsData bad = st;
  std::string config = bad.metadata["config"];
  config.replace(config.find("\"decoder_clock\":5"), 17, "\"decoder_clock\":99");
  bad.metadata["config"] = config;
  CHECK_THROWS_WITH(parse_model_file(safetensors_to_bytes(bad), "bad.safetensors"),
                    Catch::Contains("bad.safetensors") && Catch::Contains("decoder_clock = 99"));
}

TEST_CASE("model file loading refuses truncated and bit-flipped files", "[model_file][damage]") {
  const std::string bytes = model_file_bytes(tiny_bundle(ModelKind::saae));
  std::uint64_t n = 0;
  for (int i = 0; i < 8; ++i) n |= static_cast<std::uint64_t>(static_cast<unsigned char>(bytes[i])) << (8 * i);
  const std::size_t data_start = 8 + n;
  // Every cut in the first 64 bytes and around the header's end, and 64 cuts
  // spread over the rest (each parse reads the whole file, so not every byte).
  std::vector<std::size_t> cuts;
  for (std::size_t len = 0; len < 64; ++len) cuts.push_back(len);
  for (std::size_t len = data_start - 16; len < data_start + 16; ++len) cuts.push_back(len);
  for (std::size_t k = 1; k <= 64; ++k) cuts.push_back(bytes.size() - 1 - (k - 1) * (bytes.size() / 64));
  for (std::size_t len : cuts) {
    INFO("truncated to " << len);
    CHECK_THAT(load_error(bytes.substr(0, len)), Catch::Contains("m.safetensors"));
  }
  // Flips in the header (every 5th byte) and at 64 places in the data.
  std::vector<std::size_t> flips;
  for (std::size_t i = 0; i < data_start; i += 5) flips.push_back(i);
  for (std::size_t k = 0; k < 64; ++k) flips.push_back(data_start + k * ((bytes.size() - data_start) / 64));
  for (std::size_t i : flips) {
    std::string damaged = bytes;
    damaged[i] = static_cast<char>(damaged[i] ^ 0x10);
    INFO("flip at byte " << i);
    CHECK_THAT(load_error(damaged), Catch::Contains("m.safetensors"));
  }
  CHECK(load_error(bytes).empty());
}

TEST_CASE("model file loading refuses foreign and inconsistent safetensors", "[model_file][damage]") {
  SafetensorsData foreign;
  foreign.tensors["weight"] = {{2}, {1.0f, 2.0f}};
  CHECK_THAT(load_error(safetensors_to_bytes(foreign)),
             Catch::Contains("not a SAAE model: missing metadata key format"));

  SafetensorsData st = parse_safetensors(model_file_bytes(tiny_bundle(ModelKind::saae)), "m");
  SafetensorsData no_kind = st;
  no_kind.metadata.erase("model_kind");
  CHECK_THAT(load_error(safetensors_to_bytes(no_kind)),
             Catch::Contains("not a SAAE model: missing metadata key model_kind"));

  // A config that disagrees with the weights (H doubled) is caught by shape.
  SafetensorsData wrong_h = st;
  ModelConfig cfg = tiny_bundle(ModelKind::saae).model.config;
  std::string config = wrong_h.metadata["config"];
  const std::string h = "\"H\":" + std::to_string(cfg.H);
  REQUIRE(config.find(h) != std::string::npos);
  config.replace(config.find(h), h.size(), "\"H\":" + std::to_string(2 * cfg.H));
  wrong_h.metadata["config"] = config;
  CHECK(!load_error(safetensors_to_bytes(wrong_h)).empty());

  SafetensorsData extra = st;
  extra.tensors["mystery"] = {{1}, {0.0f}};
  CHECK_THAT(load_error(safetensors_to_bytes(extra)), Catch::Contains("unknown tensor mystery"));

  SafetensorsData bad_std = st;
  bad_std.tensors["norm.std"].data[3] = 0.0f;
  CHECK_THAT(load_error(safetensors_to_bytes(bad_std)), Catch::Contains("norm.std"));

  SafetensorsData v2 = st;
  v2.metadata["format_version"] = "2";
  CHECK_THAT(load_error(safetensors_to_bytes(v2)), Catch::Contains("format version 2"));

  CHECK_THROWS_WITH(load_model_file("/nonexistent/model.safetensors"),
                    Catch::Contains("/nonexistent/model.safetensors"));
}

TEST_CASE("model file skeleton is a BVH hierarchy any BVH reader takes", "[model_file]") {
  SafetensorsData st = parse_safetensors(model_file_bytes(tiny_bundle(ModelKind::saae)), "m");
  const std::string& text = st.metadata.at("skeleton");
  // The hierarchy only: a person reads it, a BVH tool reads it once a
  // motion section is appended.
  CHECK(text.rfind("HIERARCHY\nROOT Hips\n", 0) == 0);
  CHECK(text.find("MOTION") == std::string::npos);
  CHECK(text.find("JOINT Spine") != std::string::npos);
  const BvhReadResult bvh = parse_bvh(text + "MOTION\nFrames: 0\nFrame Time: 0.01\n", "skeleton.bvh");
  REQUIRE(bvh.motion.skeleton.joint_count() == 2);
  CHECK(bvh.motion.skeleton.joints[1].offset.isApprox(Eigen::Vector3f(0, 10, 0)));
  CHECK(bvh.motion.skeleton.joints[1].end_site.isApprox(Eigen::Vector3f(0, 5, 1)));
  CHECK(bvh.motion.skeleton.rotation_order_name(1) == "ZXY");

  const ModelBundle r = parse_model_file(safetensors_to_bytes(st), "m.safetensors");
  CHECK(r.skeleton.joints[1].offset.isApprox(Eigen::Vector3f(0, 10, 0)));
  CHECK(r.skeleton.joints[0].channels.size() == 6);
  CHECK(r.skeleton.joints[1].channels.size() == 3);
}

TEST_CASE("model file with a damaged skeleton hierarchy is refused naming the file", "[model_file][damage]") {
  SafetensorsData st = parse_safetensors(model_file_bytes(tiny_bundle(ModelKind::saae)), "m");
  SafetensorsData cut = st;
  std::string& text = cut.metadata["skeleton"];
  text.erase(text.rfind('}'));  // unbalanced braces
  const std::string e = load_error(safetensors_to_bytes(cut));
  CHECK_THAT(e, Catch::Contains("m.safetensors (skeleton metadata):"));
  CHECK_THAT(e, Catch::Contains("skeleton hierarchy is damaged"));

  SafetensorsData bad_channel = st;
  std::string& t2 = bad_channel.metadata["skeleton"];
  t2.replace(t2.find("Zrotation"), 9, "Qrotation");
  CHECK_THAT(load_error(safetensors_to_bytes(bad_channel)), Catch::Contains("m.safetensors (skeleton metadata):"));

  // An older file's JSON joint list still loads.
  SafetensorsData legacy = st;
  legacy.metadata["skeleton"] = skeleton_to_json(two_joints());
  CHECK(parse_model_file(safetensors_to_bytes(legacy), "m.safetensors").skeleton.joints[1].name == "Spine");
}

TEST_CASE("model file keeps a csaae's label latents and refuses damaged ones", "[model_file][label_latents]") {
  ModelBundle b = tiny_bundle(ModelKind::csaae);
  const int Z = b.model.config.Z, P = 3 * 2;
  LabelLatents l;
  l.A = 3;
  l.E = 2;
  l.mean = Eigen::MatrixXf::Zero(P, Z);
  for (int p = 0; p < P; ++p) l.mean(p, p % Z) = 1.0f + p;  // a different row per pair
  l.std = Eigen::VectorXf::LinSpaced(Z, 0.5f, 1.5f);
  l.count = {4, 0, 7, 1, 2, 9};
  b.label_latents = l;
  const ModelBundle back = parse_model_file(model_file_bytes(b), "m.safetensors");
  REQUIRE(back.label_latents);
  CHECK(back.label_latents->A == 3);
  CHECK(back.label_latents->E == 2);
  CHECK(back.label_latents->mean == l.mean);
  CHECK(back.label_latents->std == l.std);
  CHECK(back.label_latents->count == l.count);
  CHECK(label_latent_mean(*back.label_latents, 2, 1)(5 % Z) == 6.0f);

  // A model without them still loads (files of earlier versions).
  b.label_latents.reset();
  CHECK_FALSE(parse_model_file(model_file_bytes(b), "m.safetensors").label_latents);

  // Latents for other labels are refused when saving.
  LabelLatents wrong = l;
  wrong.mean = Eigen::MatrixXf::Zero(P + 1, Z);
  b.label_latents = wrong;
  CHECK_THROWS_WITH(model_file_bytes(b), Catch::Contains("label latents do not match"));

  // A spread of zero or a count that is not one is refused on loading.
  b.label_latents = l;
  SafetensorsData st = parse_safetensors(model_file_bytes(b), "m.safetensors");
  st.tensors["latent.label_std"].data[0] = 0.0f;
  CHECK_THAT(load_error(safetensors_to_bytes(st)), Catch::Contains("latent") && Catch::Contains("non-positive"));
  st.tensors["latent.label_std"].data[0] = 1.0f;
  st.tensors["latent.label_count"].data[1] = 2.5f;
  CHECK_THAT(load_error(safetensors_to_bytes(st)), Catch::Contains("latent.label_count"));
}

TEST_CASE("model file records the data it was trained on, and reads older files without it",
          "[model_file][training_data]") {
  ModelBundle b = tiny_bundle(ModelKind::csaae);
  TrainingDataRecord r;
  r.dataset_id = "0123456789abcdef";
  r.source = "/data/bandai/dataset-2";
  r.split_by = SplitBy::take;
  r.split_seed = 7;
  r.stride = 16;
  r.fps = 30;
  r.train = {"walk_active_001", "walk_active_002"};
  r.val = {"walk_active_009"};
  r.train_takes = {1, 2};
  r.val_takes = {9};
  r.test_takes = {10};
  b.training_data = r;
  const ModelBundle back = parse_model_file(model_file_bytes(b), "m.safetensors");
  REQUIRE(back.training_data);
  const TrainingDataRecord& got = *back.training_data;
  CHECK(got.dataset_id == r.dataset_id);
  CHECK(got.source == r.source);
  CHECK(got.split_by == SplitBy::take);
  CHECK(got.split_seed == 7);
  CHECK(got.stride == 16);
  CHECK(got.fps == 30);
  CHECK(got.train == r.train);
  CHECK(got.val == r.val);
  CHECK(got.train_takes == r.train_takes);
  CHECK(got.val_takes == r.val_takes);
  CHECK(got.test_takes == r.test_takes);

  // A file of before the record reads, without one.
  SafetensorsData st = parse_safetensors(model_file_bytes(b), "m");
  SafetensorsData older = st;
  older.metadata.erase("training_data");
  CHECK_FALSE(parse_model_file(safetensors_to_bytes(older), "m.safetensors").training_data);
  CHECK_FALSE(parse_model_file(model_file_bytes(tiny_bundle(ModelKind::saae)), "m").training_data);

  // A damaged record is refused, naming the file and the key.
  for (
      const std::string& damaged :
      {std::string("{\"dataset_id\": 3}"), std::string("[1, 2]"), std::string("{not json"),
       training_data_json(r).replace(training_data_json(r).find("\"take\""), 6, "\"window\""),
       std::string(
           R"({"dataset_id":"x","source":"s","split_by":"clip","split_seed":1,"stride":0,"fps":0,"train":["a"],"val":[]})")}) {
    SafetensorsData bad = st;
    bad.metadata["training_data"] = damaged;
    INFO(damaged);
    CHECK_THAT(load_error(safetensors_to_bytes(bad)),
               Catch::Contains("m.safetensors") && Catch::Contains("metadata training_data"));
  }
}
