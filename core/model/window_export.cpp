// core/model/window_export.cpp: the windows file of core/model/window_export.h.
//
// Sections:
//   1. the file's layout (tensors, header, checksum)
//   2. clip sources: a dataset in memory, a folder read in chunks
//   3. the export: layout, raw features, statistics, normalisation in place
//   4. reading a windows file back
#include "core/model/window_export.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>
#include <span>

#include "core/base/atomic_file.h"
#include "core/base/error.h"
#include "core/base/parallel_for.h"
#include "core/base/safetensors.h"
#include "core/formats/bvh.h"
#include "core/model/model_file.h"
#include "core/model/training_data.h"

namespace saae {

namespace {

constexpr const char* kSplitNames[3] = {"train", "val", "test"};

// ---- 1. layout ---------------------------------------------------------------

using TensorEntry = SafetensorsEntry;

std::uint64_t dtype_size(const std::string& dtype) {
  return dtype == "I64" ? 8 : 4;
}

std::string hex16(std::uint64_t v) {
  std::string s(16, '0');
  for (int i = 15; i >= 0; --i, v >>= 4) s[i] = "0123456789abcdef"[v & 15u];
  return s;
}

// The header text, padded with spaces so that the data starts 8-byte aligned.
std::string header_text(const std::vector<TensorEntry>& entries,
                        const std::map<std::string, std::string>& metadata) {
  nlohmann::ordered_json full = nlohmann::ordered_json::object();
  nlohmann::ordered_json meta = nlohmann::ordered_json::object();
  for (const auto& [k, v] : metadata) meta[k] = v;
  full["__metadata__"] = meta;
  for (const TensorEntry& e : entries)
    full[e.name] = {{"dtype", e.dtype}, {"shape", e.shape}, {"data_offsets", {e.begin, e.end}}};
  std::string text = full.dump();
  while ((8 + text.size()) % 8 != 0) text.push_back(' ');
  return text;
}

template <class T>
std::string_view bytes_of(const std::vector<T>& v) {
  return {reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T)};
}

// ---- 2. clip sources ---------------------------------------------------------------

// Features of the listed clips, unnormalised, in the order asked.
using FeatureSource = std::function<std::vector<FeatureMatrix>(std::span<const int> clips)>;

// A folder's clips without their features (labels, frames, rig), from one
// pass over every file in chunks, and the source that reads the features
// in a second pass: the steps of make_dataset, clip by clip.
struct FolderPlan {
  // Every clip's labels, frame count and rig, without features: the second
  // pass reads those clip by clip.
  Dataset dataset;
  DatasetListing listing;
  std::vector<int> act_map, emo_map;  // listing label -> label in use
  int trajectory = 0;
};

Motion read_clip_motion(const DatasetListing::Entry& e, float fps) {
  Motion m = load_bvh(e.path).motion;
  resample_for_dataset(m, fps);
  return m;
}

FolderPlan plan_folder(const std::string& dir, const WindowExportOptions& o) {
  FolderPlan p;
  p.listing = list_dataset_folder(dir);
  const int n = static_cast<int>(p.listing.entries.size());
  if (n == 0) throw Error(dir + ": the dataset has no clips");
  if (o.fps < 0.0f || !std::isfinite(o.fps))
    throw Error("the frame rate to resample to must be positive (got " + std::to_string(o.fps) +
                ")");
  std::vector<bool> act_used(p.listing.activities.size(), false), emo_used(p.listing.emotions.size(), false);
  for (const auto& e : p.listing.entries) act_used[e.activity] = emo_used[e.emotion] = true;
  p.act_map = labels_in_use(p.listing.activities, act_used, p.dataset.activities);
  p.emo_map = labels_in_use(p.listing.emotions, emo_used, p.dataset.emotions);
  auto labelled = [&](int i, Motion m) {
    const auto& e = p.listing.entries[i];
    LabelledMotion lm;
    lm.name = e.name;
    lm.path = e.path;
    lm.activity = e.activity;
    lm.emotion = e.emotion;
    lm.motion = std::move(m);
    return lm;
  };
  LabelledMotion first = labelled(0, read_clip_motion(p.listing.entries[0], o.fps));
  const int J = first.motion.joint_count();
  std::vector<std::vector<bool>> varies(n);
  std::vector<float> standing(n);
  p.dataset.clips.resize(n);
  const int chunk = std::max(1, o.chunk_clips);
  for (int c0 = 0; c0 < n; c0 += chunk) {
    const int cn = std::min(chunk, n - c0);
    parallel_for(cn, o.threads, [&](int k) {
      const int i = c0 + k;
      LabelledMotion m =
          i == 0 ? LabelledMotion{} : labelled(i, read_clip_motion(p.listing.entries[i], o.fps));
      const LabelledMotion& lm = i == 0 ? first : m;
      check_same_skeleton(first, lm);
      if (lm.motion.frames < 1) throw Error(lm.path + ": no frames");
      varies[i] = varying_translations(lm.motion);
      standing[i] = clip_standing_height(lm.motion);
      Clip& c = p.dataset.clips[i];
      c.name = lm.name;
      c.path = lm.path;
      c.activity = p.act_map[lm.activity];
      c.emotion = p.emo_map[lm.emotion];
      c.frames = lm.motion.frames;
      c.frame_time = lm.motion.frame_time;
    });
    if (o.progress)
      o.progress("read " + std::to_string(c0 + cn) + "/" + std::to_string(n) +
                 " clips (frame counts, skeleton)");
  }
  p.trajectory = pick_trajectory_joint(varies, J);
  p.dataset.rig = make_feature_rig(first.motion, p.trajectory);
  p.dataset.rig.floor = dataset_floor(std::move(standing));
  p.dataset.source = dir;
  p.dataset.layout = p.listing.layout;
  return p;
}

// ---- 3. the export -------------------------------------------------------------

WindowExportSummary export_from(const Dataset& dataset, const FeatureSource& features,
                                const std::string& path, const WindowExportOptions& o) {
  const int T = o.T, stride = o.stride > 0 ? o.stride : std::max(1, o.T / 4);
  if (T < 1)
    throw Error("export-windows: the window must be at least 1 frame (got " + std::to_string(T) +
                ")");
  const int D = dataset.dim();
  if (dataset.clips.empty()) throw Error(dataset.source + ": the dataset has no clips");
  // The split of make_training_data: by clip from the seed, or every clip
  // for training when there are too few to split.
  Split split = split_by_clip(dataset, o.seed);
  if (split.train.empty()) {
    split = {};
    for (int i = 0; i < static_cast<int>(dataset.clips.size()); ++i) split.train.push_back(i);
  }
  const std::array<const std::vector<int>*, 3> parts{&split.train, &split.val, &split.test};

  // Windows: every clip of a split is stored, clip after clip; a window is
  // a row offset into its split's frames.
  WindowExportSummary sum;
  sum.D = D;
  // A clip shorter than a window that make_windows holds to one is stored
  // as itself, then as its held window (T rows more), which the window
  // points at: the statistics read each clip's own rows.
  std::array<std::vector<std::int64_t>, 3> starts, clip_row;
  std::array<std::vector<std::int32_t>, 3> act, emo, wclip;
  std::array<std::vector<int>, 3> held_lead;  // per clip: the held window's lead, or -1
  for (int s = 0; s < 3; ++s) {
    const std::vector<int>& clips = *parts[s];
    std::int64_t row = 0;
    for (std::size_t k = 0; k < clips.size(); ++k) {
      clip_row[s].push_back(row);
      held_lead[s].push_back(-1);
      const Clip& c = dataset.clips[clips[k]];
      for (const Window& w : make_windows(dataset, std::span<const int>(&clips[k], 1), T, stride)) {
        const bool held = held_window(dataset, w);
        if (held) held_lead[s].back() = w.lead;
        starts[s].push_back(held ? row + c.frames : row + w.start);
        act[s].push_back(c.activity);
        emo[s].push_back(c.emotion);
        wclip[s].push_back(static_cast<std::int32_t>(k));
      }
      row += c.frames + (held_lead[s].back() >= 0 ? T : 0);
    }
    sum.clips[s] = static_cast<int>(clips.size());
    sum.windows[s] = static_cast<std::int64_t>(starts[s].size());
    sum.frames[s] = row;
  }
  if (sum.windows[0] == 0)
    throw Error(dataset.source + ": no training clip has the " + std::to_string(T) +
                " frames a window needs");

  // Tensors in data order: the small ones first, the frames last.
  std::vector<TensorEntry> entries;
  std::uint64_t pos = 0;
  auto add = [&](const std::string& name, const std::string& dtype,
                 std::vector<std::int64_t> shape) {
    std::uint64_t n = 1;
    for (auto d : shape) n *= static_cast<std::uint64_t>(d);
    entries.push_back({name, dtype, std::move(shape), pos, pos + n * dtype_size(dtype)});
    pos = entries.back().end;
    return entries.size() - 1;
  };
  std::array<std::size_t, 3> e_start{}, e_act{}, e_emo{}, e_clip{}, e_frames{};
  for (int s = 0; s < 3; ++s)
    e_start[s] = add(std::string(kSplitNames[s]) + ".start", "I64", {sum.windows[s]});
  const std::size_t e_mean = add("norm.mean", "F32", {D}), e_std = add("norm.std", "F32", {D});
  for (int s = 0; s < 3; ++s) {
    const std::string p = kSplitNames[s];
    e_act[s] = add(p + ".activity", "I32", {sum.windows[s]});
    e_emo[s] = add(p + ".emotion", "I32", {sum.windows[s]});
    e_clip[s] = add(p + ".clip", "I32", {sum.windows[s]});
  }
  for (int s = 0; s < 3; ++s)
    e_frames[s] = add(std::string(kSplitNames[s]) + ".frames", "F32", {sum.frames[s], D});

  // Metadata: the data's own entries exactly as a model file writes them.
  std::map<std::string, std::string> meta =
      model_file_data_metadata(model_file_template(dataset, NormStats{}));
  nlohmann::json split_names = nlohmann::json::object();
  for (int s = 0; s < 3; ++s) {
    nlohmann::json names = nlohmann::json::array();
    for (int c : *parts[s]) names.push_back(dataset.clips[c].name);
    split_names[kSplitNames[s]] = names;
  }
  meta["format"] = "saae-windows";
  meta["format_version"] = std::to_string(kWindowFileVersion);
  meta["window"] = std::to_string(T);
  meta["stride"] = std::to_string(stride);
  meta["fps"] = nlohmann::json(o.fps).dump();
  meta["seed"] = std::to_string(o.seed);
  meta["D"] = std::to_string(D);
  meta["source"] = dataset.source;
  meta["split"] = split_names.dump();
  meta[kSafetensorsChecksumKey] =
      "fnv1a64:" + std::string(16, '0');  // patched at the end, same length
  const std::string header = header_text(entries, meta);
  const std::uint64_t base = 8 + header.size();

  AtomicFileWriter out(path);
  auto write_tensor = [&](std::size_t e, std::string_view bytes) {
    out.write_at(base + entries[e].begin, bytes);
  };
  for (int s = 0; s < 3; ++s) {
    write_tensor(e_start[s], bytes_of(starts[s]));
    write_tensor(e_act[s], bytes_of(act[s]));
    write_tensor(e_emo[s], bytes_of(emo[s]));
    write_tensor(e_clip[s], bytes_of(wclip[s]));
  }

  // Raw features of every clip, in file order; the training clips' column
  // sums kept per clip (compute_norm_stats' first pass, in its order).
  const std::size_t row_bytes = static_cast<std::size_t>(D) * sizeof(float);
  const int chunk = std::max(1, o.chunk_clips);
  std::vector<Eigen::VectorXd> clip_sums;
  long long n_frames = 0;
  for (int s = 0; s < 3; ++s) {
    const std::vector<int>& clips = *parts[s];
    for (std::size_t c0 = 0; c0 < clips.size(); c0 += static_cast<std::size_t>(chunk)) {
      const std::size_t cn = std::min(static_cast<std::size_t>(chunk), clips.size() - c0);
      const std::vector<FeatureMatrix> feats =
          features(std::span<const int>(clips.data() + c0, cn));
      for (std::size_t k = 0; k < cn; ++k) {
        const FeatureMatrix& X = feats[k];
        const Clip& c = dataset.clips[clips[c0 + k]];
        if (X.rows() != c.frames || X.cols() != D)
          throw Error((c.path.empty() ? c.name : c.path) + ": read " + std::to_string(X.rows()) +
                      " frames the second time, " + std::to_string(c.frames) + " the first");
        out.write_at(base + entries[e_frames[s]].begin +
                         static_cast<std::uint64_t>(clip_row[s][c0 + k]) * row_bytes,
                     {reinterpret_cast<const char*>(X.data()),
                      static_cast<std::size_t>(X.size()) * sizeof(float)});
        if (const int lead = held_lead[s][c0 + k]; lead >= 0) {
          const FeatureMatrix H = held_frames(X, T, lead, dataset.rig.layout);
          out.write_at(base + entries[e_frames[s]].begin +
                           static_cast<std::uint64_t>(clip_row[s][c0 + k] + c.frames) * row_bytes,
                       {reinterpret_cast<const char*>(H.data()),
                        static_cast<std::size_t>(H.size()) * sizeof(float)});
        }
        if (s == 0) {
          clip_sums.push_back(X.cast<double>().colwise().sum().transpose());
          n_frames += X.rows();
        }
      }
      if (o.progress)
        o.progress(std::string(kSplitNames[s]) + ": features of " + std::to_string(c0 + cn) + "/" +
                   std::to_string(clips.size()) + " clips");
    }
  }
  if (n_frames == 0) throw Error("normalisation statistics need at least one frame");

  // Statistics as compute_norm_stats makes them: the mean from the sums in
  // clip order, then the squared deviations, clip by clip, read back.
  Eigen::VectorXd total = Eigen::VectorXd::Zero(D), sq = Eigen::VectorXd::Zero(D);
  for (const Eigen::VectorXd& v : clip_sums) total += v;
  const Eigen::VectorXd mean = total / static_cast<double>(n_frames);
  for (std::size_t k = 0; k < split.train.size(); ++k) {
    FeatureMatrix X(dataset.clips[split.train[k]].frames, D);
    out.read_at(
        base + entries[e_frames[0]].begin + static_cast<std::uint64_t>(clip_row[0][k]) * row_bytes,
        reinterpret_cast<char*>(X.data()), static_cast<std::size_t>(X.size()) * sizeof(float));
    sq += (X.cast<double>().rowwise() - mean.transpose())
              .array()
              .square()
              .colwise()
              .sum()
              .matrix()
              .transpose();
  }
  NormStats stats;
  stats.mean = mean.cast<float>();
  stats.std = (sq / static_cast<double>(n_frames))
                  .cwiseSqrt()
                  .cwiseMax(static_cast<double>(NormStats::kMinStd))
                  .cast<float>();
  const std::vector<float> mean_f(stats.mean.data(), stats.mean.data() + D),
      std_f(stats.std.data(), stats.std.data() + D);
  write_tensor(e_mean, bytes_of(mean_f));
  write_tensor(e_std, bytes_of(std_f));
  if (o.progress) o.progress("statistics of " + std::to_string(n_frames) + " training frames");

  // Normalisation in place, block by block, with make_window_set's arithmetic.
  const std::int64_t block_rows = std::max<std::int64_t>(1, (std::int64_t{1} << 20) / D);
  std::vector<float> buf;
  for (int s = 0; s < 3; ++s) {
    for (std::int64_t r0 = 0; r0 < sum.frames[s]; r0 += block_rows) {
      const std::int64_t rn = std::min(block_rows, sum.frames[s] - r0);
      buf.resize(static_cast<std::size_t>(rn) * D);
      const std::uint64_t at =
          base + entries[e_frames[s]].begin + static_cast<std::uint64_t>(r0) * row_bytes;
      out.read_at(at, reinterpret_cast<char*>(buf.data()), buf.size() * sizeof(float));
      for (std::int64_t r = 0; r < rn; ++r)
        for (int d = 0; d < D; ++d) {
          float& v = buf[static_cast<std::size_t>(r) * D + d];
          v = (v - stats.mean[d]) / stats.std[d];
        }
      out.write_at(at, bytes_of(buf));
    }
  }

  // The checksum over the finished data, then the final header (the same
  // length as the placeholder's).
  std::uint64_t h = fnv1a64(safetensors_checksum_header(entries, meta));
  std::string block;
  for (std::uint64_t at = 0; at < pos; at += block.size()) {
    block.resize(static_cast<std::size_t>(std::min<std::uint64_t>(8u << 20, pos - at)));
    out.read_at(base + at, block.data(), block.size());
    h = fnv1a64(block, h);
  }
  meta[kSafetensorsChecksumKey] = "fnv1a64:" + hex16(h);
  const std::string final_header = header_text(entries, meta);
  if (final_header.size() != header.size())
    throw Error("export-windows: internal error: the header changed size");
  std::string head(8, '\0');
  for (int i = 0; i < 8; ++i) head[i] = static_cast<char>((final_header.size() >> (8 * i)) & 0xffu);
  out.write_at(0, head + final_header);
  out.commit();
  sum.bytes = base + pos;
  return sum;
}

}  // namespace

WindowExportSummary export_windows(const Dataset& dataset, const std::string& path,
                                   const WindowExportOptions& o) {
  const FeatureSource source = [&](std::span<const int> clips) {
    std::vector<FeatureMatrix> out;
    for (int c : clips) out.push_back(dataset.clips[c].features);
    return out;
  };
  return export_from(dataset, source, path, o);
}

WindowExportSummary export_windows(const std::string& data, const std::string& path,
                                   const WindowExportOptions& o) {
  if (data == "demo") {
    DatasetOptions dopt;
    dopt.fps = o.fps;
    dopt.threads = o.threads;
    return export_windows(load_dataset_or_demo("demo", dopt), path, o);
  }
  const FolderPlan plan = plan_folder(data, o);
  const FeatureSource source = [&](std::span<const int> clips) {
    std::vector<FeatureMatrix> out(clips.size());
    parallel_for(static_cast<int>(clips.size()), o.threads, [&](int k) {
      const auto& e = plan.listing.entries[clips[k]];
      LabelledMotion lm;
      lm.name = e.name;
      lm.path = e.path;
      lm.motion = read_clip_motion(e, o.fps);
      out[k] = clip_from_motion(lm, plan.trajectory, 0, 0, false).features;
    });
    return out;
  };
  return export_from(plan.dataset, source, path, o);
}

// ---- 4. reading -----------------------------------------------------------------

WindowFile load_window_file(const std::string& path) {
  const std::string bytes = read_file(path);
  auto fail = [&](const std::string& what) {
    return Error(path + ": not a usable windows file: " + what);
  };
  if (bytes.size() < 8) throw fail("shorter than the 8-byte header length");
  std::uint64_t n = 0;
  for (int i = 0; i < 8; ++i)
    n |= static_cast<std::uint64_t>(static_cast<unsigned char>(bytes[i])) << (8 * i);
  if (n > bytes.size() - 8)
    throw fail("the header length exceeds the file size; the file is truncated");
  nlohmann::json header;
  try {
    header = nlohmann::json::parse(bytes.begin() + 8,
                                   bytes.begin() + 8 + static_cast<std::ptrdiff_t>(n));
  } catch (const nlohmann::json::exception& e) {
    throw fail(std::string("the header is not JSON (") + e.what() + ")");
  }
  if (!header.is_object() || !header.contains("__metadata__") ||
      !header["__metadata__"].is_object())
    throw fail("no __metadata__");
  WindowFile w;
  for (auto it = header["__metadata__"].begin(); it != header["__metadata__"].end(); ++it) {
    if (!it.value().is_string()) throw fail("metadata " + it.key() + " is not a string");
    w.metadata[it.key()] = it.value().get<std::string>();
  }
  if (w.metadata["format"] != "saae-windows")
    throw fail("format is '" + w.metadata["format"] + "'");
  if (w.metadata["format_version"] != std::to_string(kWindowFileVersion))
    throw fail("format version " + w.metadata["format_version"] + " (this build reads " +
               std::to_string(kWindowFileVersion) + ")");
  const std::string_view body = std::string_view(bytes).substr(8 + n);
  std::vector<TensorEntry> entries;
  std::map<std::string, std::size_t> index;
  for (auto it = header.begin(); it != header.end(); ++it) {
    if (it.key() == "__metadata__") continue;
    TensorEntry e;
    try {
      e.name = it.key();
      e.dtype = it.value().at("dtype").get<std::string>();
      e.shape = it.value().at("shape").get<std::vector<std::int64_t>>();
      e.begin = it.value().at("data_offsets").at(0).get<std::uint64_t>();
      e.end = it.value().at("data_offsets").at(1).get<std::uint64_t>();
    } catch (const nlohmann::json::exception& ex) {
      throw fail("tensor " + it.key() + " is badly described (" + ex.what() + ")");
    }
    if (e.dtype != "F32" && e.dtype != "I32" && e.dtype != "I64")
      throw fail("tensor " + e.name + " has dtype " + e.dtype);
    std::uint64_t count = 1;
    for (auto d : e.shape) {
      if (d < 0 || (d > 0 && count > body.size() / static_cast<std::uint64_t>(d)))
        throw fail("tensor " + e.name + " has an impossible shape");
      count *= static_cast<std::uint64_t>(d);
    }
    if (e.begin > e.end || e.end > body.size() || e.end - e.begin != count * dtype_size(e.dtype))
      throw fail("tensor " + e.name + " has data_offsets that do not fit its shape or the file");
    index[e.name] = entries.size();
    entries.push_back(e);
  }
  const auto sum = w.metadata.find(kSafetensorsChecksumKey);
  if (sum == w.metadata.end()) throw fail("no checksum");
  if (sum->second !=
      "fnv1a64:" + hex16(fnv1a64(body, fnv1a64(safetensors_checksum_header(entries, w.metadata)))))
    throw Error(path + ": checksum mismatch: the file is damaged");
  auto tensor = [&](const std::string& name, const std::string& dtype,
                    std::size_t rank) -> const TensorEntry& {
    const auto it = index.find(name);
    if (it == index.end()) throw fail("missing tensor " + name);
    const TensorEntry& e = entries[it->second];
    if (e.dtype != dtype || e.shape.size() != rank)
      throw fail("tensor " + name + " should be " + dtype);
    return e;
  };
  auto read = [&](const TensorEntry& e, auto& v) {
    v.resize((e.end - e.begin) / sizeof(v[0]));
    if (!v.empty()) std::memcpy(v.data(), body.data() + e.begin, e.end - e.begin);
  };
  int T = 0, D = 0;
  try {
    T = std::stoi(w.metadata.at("window"));
    D = std::stoi(w.metadata.at("D"));
  } catch (const std::exception&) {
    throw fail("metadata window and D must be integers");
  }
  std::vector<float> mean, sd;
  read(tensor("norm.mean", "F32", 1), mean);
  read(tensor("norm.std", "F32", 1), sd);
  if (static_cast<int>(mean.size()) != D || static_cast<int>(sd.size()) != D)
    throw fail("norm.mean/std are not of size D");
  w.stats.mean = Eigen::Map<const Eigen::VectorXf>(mean.data(), D);
  w.stats.std = Eigen::Map<const Eigen::VectorXf>(sd.data(), D);
  nlohmann::json split;
  try {
    split = nlohmann::json::parse(w.metadata.at("split"));
  } catch (const std::exception&) {
    throw fail("metadata split is not JSON");
  }
  for (int s = 0; s < 3; ++s) {
    const std::string p = kSplitNames[s];
    WindowSet& set = w.sets[s];
    set.T = T;
    set.D = D;
    const TensorEntry& frames = tensor(p + ".frames", "F32", 2);
    if (frames.shape[1] != D) throw fail(p + ".frames is not (F, D)");
    read(frames, set.frames);
    read(tensor(p + ".start", "I64", 1), set.start);
    std::vector<std::int32_t> a, e;
    read(tensor(p + ".activity", "I32", 1), a);
    read(tensor(p + ".emotion", "I32", 1), e);
    read(tensor(p + ".clip", "I32", 1), w.window_clip[s]);
    if (a.size() != set.start.size() || e.size() != set.start.size() ||
        w.window_clip[s].size() != set.start.size())
      throw fail("the " + p + " windows have labels of another count");
    set.activity.assign(a.begin(), a.end());
    set.emotion.assign(e.begin(), e.end());
    for (std::int64_t st : set.start)
      if (st < 0 || st + T > set.frame_count())
        throw fail("a " + p + " window runs past its frames");
    try {
      w.clips[s] = split.at(p).get<std::vector<std::string>>();
    } catch (const nlohmann::json::exception&) {
      throw fail("metadata split has no list '" + p + "'");
    }
  }
  return w;
}

}  // namespace saae
