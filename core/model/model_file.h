// core/model/model_file.h: a trained model and everything needed to use it, as one
// safetensors file.
//
// A model file is what `saae train` writes and what generate, restyle, encode
// and the studio read. It is a plain safetensors file (core/base/safetensors.h), so
// PyTorch users can load the weights by the peer's parameter names
// (enc.weight_ih_l0, dec_y.bias, disc.4.weight, ...; shapes as in PyTorch).
// Besides the weights it holds:
//   tensors  norm.mean, norm.std (D)        the feature z-scoring of the training set
//            latent.gauss_mean (Z), latent.gauss_chol (Z,Z)   Seq2Seq sampling Gaussian
//            latent.pca_mean (Z), latent.pca_axes (K,Z), latent.pca_var (K)
//                                            principal axes of the training codes
//   metadata format = "saae-model", format_version, model_kind, config (JSON),
//            activities, emotions (JSON arrays), skeleton (the HIERARCHY section
//            of a BVH file, as core/formats/bvh.h writes it, readable by any BVH tool),
//            frame_time, feature_layout (JSON from the feature code), training
//            (JSON summary: epochs, steps, final losses), saae.checksum;
//            training_data (JSON, TrainingDataRecord) where the writer knew
//            the data: files written before it, or by another trainer, read
//            without it.
// Loading refuses a damaged, truncated or foreign file with a message naming
// the file and what is wrong, and checks every tensor's shape against the
// stored configuration, so a loaded bundle is always usable.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/data/split.h"
#include "core/model/detail_noise.h"
#include "core/model/saae_model.h"
#include "core/motion/skeleton.h"

namespace saae {

inline constexpr int kModelFileVersion = 1;

// Final figures of the training run that produced the model.
struct TrainingSummary {
  int epochs = 0;
  long steps = 0;
  float L_rec = 0, L_D = 0, L_G = 0, disc_acc = 0;
  float val_L_rec = 0;  // validation reconstruction loss of the last epoch (0 if none)
  float lr = 0;         // learning-rate scale at the end (1 unless NaN recovery halved it)
  double seconds = 0;   // wall time of training
};

// Principal axes of the training codes, for the studio's latent sliders and
// latent map: axes are rows, sorted by decreasing variance.
struct LatentPca {
  Eigen::VectorXf mean;  // (Z)
  Eigen::MatrixXf axes;  // (K, Z) orthonormal rows
  Eigen::VectorXf var;   // (K) variance of the codes along each axis
};

// The data a model was trained on, so that `saae eval` measures novelty
// against the windows it learned from whatever data it scores: the
// dataset's fingerprint (core/data/dataset_id.h) and the folder it was read
// from, how it was split, and the training and validation clips by name.
struct TrainingDataRecord {
  std::string dataset_id;
  std::string source;  // the folder as given to saae train, or "demo"
  SplitBy split_by = SplitBy::clip;
  std::uint64_t split_seed = 1;
  int stride = 0;                       // of the training windows, in frames
  float fps = 0;                        // the rate clips were resampled to at load (0: their own)
  std::vector<std::string> train, val;  // clip names
  std::vector<int> train_takes, val_takes,
      test_takes;  // split by take: the take numbers of each side
};

struct ModelBundle {
  SaaeModel model;
  std::vector<float> norm_mean, norm_std;  // (D) features are (x - mean) / std
  std::optional<LatentGaussian> gaussian;  // fitted after training (Seq2Seq sampling)
  std::optional<LatentPca> pca;
  std::optional<LabelLatents> label_latents;  // csaae: where each label pair's training codes lie
  std::optional<DetailNoise>
      detail;  // the fast detail the decoder leaves out (core/model/detail_noise.h)
  std::vector<std::string> activities, emotions;  // label names, index = label id
  Skeleton skeleton;                               // of the training clips
  float frame_time = 1.0f / 30.0f;
  std::string feature_layout = "{}";  // JSON text describing the features
  TrainingSummary training;
  std::optional<TrainingDataRecord> training_data;
};

// The record as the metadata's JSON text, and back; reading throws
// saae::Error naming `name` on a malformed record.
std::string training_data_json(const TrainingDataRecord& record);
TrainingDataRecord training_data_from_json(const std::string& text, const std::string& name);

// Serialise to safetensors bytes / write atomically. Throws saae::Error if
// the bundle is inconsistent (e.g. norm vectors not of size D).
std::string model_file_bytes(const ModelBundle& bundle);
void save_model_file(const std::string& path, const ModelBundle& bundle);

// The metadata entries that come from the data rather than the network:
// activities, emotions, skeleton, frame_time and feature_layout, as
// model_file_bytes writes them. A windows file (core/model/window_export.h)
// carries these very strings, so that a trainer elsewhere copies them into
// its model file without knowing how they are made.
std::map<std::string, std::string> model_file_data_metadata(const ModelBundle& bundle);

// The configuration as the model file's "config" metadata (JSON text) and
// back, for other files that must name the model they belong to (training
// checkpoints, core/model/checkpoint/checkpoint.h). Reading throws saae::Error naming
// `name`.
std::string model_config_json(const ModelConfig& config);
ModelConfig model_config_from_json(const std::string& text, const std::string& name);

// Parse and validate; throws saae::Error naming `name` (the path) on damage.
ModelBundle parse_model_file(std::string_view bytes, const std::string& name);
ModelBundle load_model_file(const std::string& path);

// The skeleton as a BVH HIERARCHY section (no MOTION part) and back: the
// metadata's "skeleton". The root's OFFSET is written as zero and non-root
// joints keep three rotation channels, as write_bvh does (core/formats/bvh.h).
// An empty skeleton is empty text. Reading throws saae::Error naming `name`
// and the line:col of the damage.
std::string skeleton_to_bvh_hierarchy(const Skeleton& skeleton);
Skeleton skeleton_from_bvh_hierarchy(const std::string& text, const std::string& name);

// The skeleton as JSON text and back (the metadata of older model files).
std::string skeleton_to_json(const Skeleton& skeleton);
Skeleton skeleton_from_json(const std::string& text, const std::string& name);

}  // namespace saae
