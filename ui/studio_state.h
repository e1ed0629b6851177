// ui/studio_state.h: what the studio's panels read (StudioView), what they
// keep between frames (UiState) and what they ask for (Command).
//
// Panels never touch the dataset, the model or the trainer: the App copies
// what they need into a StudioView once per frame, a panel draws it and
// appends Commands, and the App applies the commands after the frame. That
// keeps every panel a free function that runs headless in tests, and keeps
// the trainer thread's data out of the UI's reach. This header may include
// std only (no ImGui), so the App and the tests can fill it freely.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "ui/rect.h"

namespace saae::ui {

// ---------------------------------------------------------------- views

enum class ModelKind : int { Seq2Seq = 0, Saae = 1, ConditionalSaae = 2 };
const char* model_kind_name(ModelKind kind);

struct ClipInfo {
  std::string name;
  int activity = -1;  // index into DataView::activities
  int emotion = -1;   // index into DataView::emotions
  int frames = 0;
};

struct FolderEntry {
  std::string name;
  bool is_folder = false;  // otherwise a .bvh file
};

struct DataView {
  std::string source;  // "demo" or the folder it was read from; empty when none
  bool loaded = false;
  std::vector<ClipInfo> clips;
  std::vector<std::string> activities;
  std::vector<std::string> emotions;
  int joints = 0;
  int total_frames = 0;
  float fps = 0;
  std::string error;  // the last failure to open a dataset, shown in the panel
  std::string loading;  // the folder being read in the background; empty when none
  int selected_clip = -1;
  // The file browser's folder and its listing (folders and .bvh files).
  std::string browse_dir;
  std::vector<FolderEntry> browse_entries;
  std::vector<std::string> recent;  // most recent first
};

// One loss curve: x (training step) and y values, same length.
struct LossSeries {
  std::string name;
  std::vector<float> x;
  std::vector<float> y;
};

enum class TrainState : int { Idle, Running, Paused, Finished, Failed };
const char* train_state_name(TrainState state);

// What Start trains. The App fills it from core's training defaults
// (kTrainingDefaults and the default network, app/studio/studio_settings.h),
// the same that `saae train` starts from; the values here only stand in
// until it does.
struct TrainSettings {
  ModelKind kind = ModelKind::ConditionalSaae;
  int epochs = 50;
  int min_steps = 600;   // at least this many steps, with as many epochs as that takes
  bool cosine = true;    // cosine learning-rate schedule (else constant)
  int batch = 64;
  int window = 64;
  int hidden = 256;
  int latent = 32;
  float lr = 3e-3f;
  std::uint64_t seed = 1;
  // Weight of the velocity term in the reconstruction loss (saae train
  // --velocity-loss): fast, small motion such as a wave's is kept in
  // step at some cost to recognition (README); 0: off. The App sets it to
  // the open dataset's default (default_run: 1 on a small corpus).
  float velocity_loss = 0;
  // Weight of the amplitude term (saae train --amplitude-loss): each
  // feature's spread and speed over a window matched to the real window's,
  // so that a wave keeps its size; 0: off. Set as velocity_loss is.
  float amplitude_loss = 0;
};

struct TrainingView {
  TrainState state = TrainState::Idle;
  int epoch = 0;
  int epochs = 0;
  long long step = 0;
  long long total_steps = 0;
  double steps_per_s = 0;
  double eta_s = 0;
  std::vector<LossSeries> train_curves;  // reconstruction, discriminator, generator
  std::vector<LossSeries> val_curves;    // the same on the validation split
  std::string error;                     // NaN, a failed save or load, ...
  std::string status;                    // last success message ("saved model.safetensors")
  std::string model_path;                // the file the model was last saved to / loaded from
};

// A training code projected on the first two principal axes.
struct MapPoint {
  float x = 0, y = 0;
  int activity = -1;
  int emotion = -1;
  int clip = -1;
};

struct ModelView {
  bool loaded = false;
  ModelKind kind = ModelKind::Saae;
  int latent = 0;
  std::vector<std::string> activities;  // empty for an unconditional model
  std::vector<std::string> emotions;
  // Principal axes of the training codes: mean, unit axes (latent each,
  // largest variance first) and the standard deviation along each.
  std::vector<float> pc_mean;
  std::vector<std::vector<float>> pc_axes;
  std::vector<float> pc_sd;
  std::vector<MapPoint> map;
};

struct GenerateView {
  std::vector<float> z;                 // the current code (ModelView::latent)
  int activity = 0;                     // current labels
  int emotion_a = 0;
  int emotion_b = 0;
  float emotion_mix = 0;                // 0: all emotion_a, 1: all emotion_b
  std::array<std::vector<float>, 2> stored;  // codes kept for interpolation (empty: none)
  std::string origin;                   // "prior sample", "encoded walk_01", ...
  std::string error;
};

struct PlaybackView {
  bool has_motion = false;
  int frame = 0;
  int frames = 0;
  float fps = 30;
  bool playing = true;
  bool loop = true;
  float speed = 1;
  bool has_reference = false;  // an original shown beside the generated motion
  std::string title;           // what is playing
};

struct ExportView {
  std::string last_path;  // last file written
  std::string error;
  bool gltf_available = false;
  bool ffmpeg_available = false;  // MP4 videos need it; GIFs do not
  float video_progress = -1;      // a video being written: 0..1; -1 when none
};

// One segment of a sequence on the timeline: labels (an emotion blend, as
// the Generate panel's) and how long they last.
struct SegmentView {
  int activity = 0;
  int emotion_a = 0;
  int emotion_b = 0;
  float mix = 0;  // 0: all emotion_a, 1: all emotion_b
  float seconds = 2;
  float transition = -1;  // seconds of the cross-fade into the next segment; < 0: the sequence's
  bool operator==(const SegmentView&) const = default;
};

// The sequence: segments played one after another as one clip, each
// cross-faded into the next over `transition_s` (as `saae generate
// --sequence` makes it), decoded once per edit.
struct SequenceView {
  std::vector<SegmentView> segments;
  float transition_s = 0.5f;
  bool playing = false;     // the view plays the sequence, not the Generate panel's clip
  std::vector<int> starts;  // the first frame of each segment in the clip that plays
  int frames = 0;           // the sequence's frames at the model's rate
  std::string error;
};

// What Undo and Redo would change back (Edit menu, Ctrl+Z / Ctrl+Shift+Z).
struct EditView {
  bool can_undo = false, can_redo = false;
  std::string undo_what, redo_what;  // "labels", "latent code", ...
};

// The Compare view: the characters on stage, in the order they stand (left
// to right when side by side), each with the colour it is drawn in.
enum class CompareRole : int { Real = 0, Reconstruction = 1, Restyle = 2, Generated = 3 };
constexpr int kCompareRoles = 4;
const char* compare_role_name(CompareRole role);  // "real", "reconstruction", ...

struct CompareEntry {
  CompareRole role = CompareRole::Real;
  std::string label;               // "real: walk_01", "restyle as sad", ...
  std::array<float, 3> rgb{1, 1, 1};  // sRGB 0..1, as the legend shows it
};

struct CompareView {
  std::vector<CompareEntry> cast;  // empty when the Compare view is off
  std::string note;                // why a character asked for is missing ("select a clip ...")
};

// Quitting with work that is in no file yet: the App asks (Save, Discard,
// Cancel, and with a run under way, keep it to resume) before it closes.
struct QuitView {
  bool asking = false;         // the question is open
  bool unsaved_model = false;  // a model trained here, in no file
  long steps = 0;              // its steps
  bool training = false;       // a run is under way
  std::string error;           // a Save that failed: the dialog stays
};
// The answers: Save the model and close; Discard it and close; Keep the run
// (and the model) to resume at the next launch and close; Cancel.
enum class QuitChoice : int { Save, Discard, KeepRun, Cancel };
// The user's character (Character menu): what plays is retargeted onto it
// and drawn as its skinned mesh.
struct CharacterView {
  bool loaded = false;
  std::string name;  // the file's stem
  std::string path;
  int joints = 0;
  int triangles = 0;  // 0: a skeleton without a mesh (a .bvh), drawn as capsules
  std::string error;  // the last file that could not be loaded, or clip that could not be retargeted, and why
  std::vector<std::string> recent;  // character files, most recent first
};

struct StudioView {
  QuitView quit;
  EditView edit;
  CharacterView character;
  CompareView compare;
  DataView data;
  TrainingView training;
  ModelView model;
  GenerateView gen;
  SequenceView sequence;
  PlaybackView play;
  ExportView exporting;
  double frame_ms = 0;  // for the status line
};

// ---------------------------------------------------------------- UI state

enum class SliderMode : int { Principal = 0, Raw = 1 };
enum class ColourBy : int { Activity = 0, Emotion = 1 };

// The viewport camera as the user steers it. The App frames the characters
// itself (target and distance from their size, following the root when
// `follow` is on); these are the user's changes on top of that framing, so
// they mean the same for a skeleton in centimetres or in metres.
struct CameraState {
  float yaw_deg = 30.0f;             // about +Y; 0 looks along -Z
  float pitch_deg = 12.0f;           // above the horizon
  float zoom = 1.0f;                 // multiplies the framed distance (< 1 is closer)
  std::array<float, 3> pan{0, 0, 0}; // target offset in units of the character's size
  bool follow = true;
};

// What the Compare view shows: which of the four characters (by
// CompareRole), side by side or overlaid on one spot, with the marks.
struct CompareSettings {
  bool on = false;
  std::array<bool, kCompareRoles> show{true, true, true, true};
  bool overlaid = false;
  bool contacts = false;  // a marker under each planted foot
  bool trails = false;    // the paths of the roots and feet over the last trail_frames
  int trail_frames = 30;
  bool operator==(const CompareSettings&) const = default;
};

// The window's layout (ui/layout.h): placed from the window's size, again
// on every resize, until the user moves or resizes a panel; from then on the
// user's places are kept (ImGui's imgui.ini) until View > Reset layout.
struct LayoutState {
  float ui_size = 1;      // View > UI size, on top of the monitor's content scale (persisted)
  bool arranged = false;  // the user has moved or resized a panel (persisted)
  int arrangement = 1;    // the Arrangement in use, kept while `arranged` (persisted)
  // Set by the App before each frame: the scale the fonts and the style
  // are built at (the monitor's content scale times ui_size).
  float scale = 1;
  // Set by studio_frame each frame: where the 3D view and its caption are.
  Rect viewport, caption;
  // The window size and scale the panels were last placed for.
  float placed_w = 0, placed_h = 0, placed_scale = 0;
};

// What panels keep between frames: text fields, toggles, the camera.
// The App persists part of it in the settings file.
struct UiState {
  std::string data_path;
  std::string model_path = "model.safetensors";
  std::string export_path = "generated.bvh";
  std::string video_path = "preview.mp4";  // .mp4 (through ffmpeg) or .gif
  float export_seconds = 10;  // length of a generated clip (what plays and exports); 0: the model's window
  bool foot_lock = true;      // planted feet on generated clips (off: the model's raw output)
  bool detail = true;  // the model's detail noise in generated clips (off: the decoder's mean)
  bool loop_clip = false;     // a generated clip is a seamless loop, as saae generate --loop makes
  float export_fps = 30;
  bool browser_open = false;
  TrainSettings train;
  bool log_scale = true;
  bool show_validation = true;
  SliderMode slider_mode = SliderMode::Principal;
  ColourBy colour_by = ColourBy::Emotion;
  std::uint64_t seed = 1;
  float interpolate_t = 0;
  int restyle_emotion = 0;
  CameraState camera;
  bool side_by_side = true;
  CompareSettings compare;
  bool reset_layout = false;  // re-apply the default window layout next frame
  int heat_activity = -1;     // heat-map cell whose clips are listed
  int heat_emotion = -1;
  LayoutState layout;
  std::string character_path;       // the Character menu's file field
  bool character_skeleton = false;  // the skeleton drawn over the character's mesh
};

// ---------------------------------------------------------------- commands

namespace cmd {
struct OpenDataset { std::string path; };  // a folder, or "demo"
struct Browse { std::string dir; };
struct SelectClip { int clip = -1; };
struct StartTraining { TrainSettings settings; };
struct PauseTraining {};
struct ResumeTraining {};
struct StopTraining {};
struct SaveModel { std::string path; };
struct LoadModel { std::string path; };
// `merge`: a later step of a drag already under way (the App keeps one undo
// step for the whole drag instead of one a frame).
struct SetLabels { int activity = 0; int emotion_a = 0; int emotion_b = 0; float mix = 0; bool merge = false; };
struct SetZ { std::vector<float> z; bool merge = false; };
struct Randomise { std::uint64_t seed = 0; };
struct ResetZ {};
struct EncodeClip { int clip = -1; };
struct Restyle { int clip = -1; int emotion = 0; };
struct StoreCode { int slot = 0; };
struct Interpolate { float t = 0; bool merge = false; };
struct Play { bool playing = true; };
struct StepFrames { int delta = 0; };
struct Seek { int frame = 0; };
struct SetSpeed { float speed = 1; };
struct SetLoop { bool loop = true; };
struct SetFootLock { bool on = true; };  // planted feet on generated clips (decodes again)
// The model's detail noise in generated clips (decodes again).
struct SetDetail {
  bool on = true;
};
// A generated clip as a seamless loop (decodes again).
struct SetLoopClip {
  bool on = false;
};
struct ExportBvh { std::string path; int frames = 0; float fps = 30; };
struct ExportGltf { std::string path; int frames = 0; float fps = 30; };
// A preview video (.mp4 or .gif) of what plays, captioned with its labels;
// written over the following frames, so the window stays live.
struct ExportVideo { std::string path; float seconds = 0; float fps = 30; };  // seconds 0: what plays
struct CancelVideo {};
// The sequence's edits, each one undo step (`merge` as for SetLabels).
// AddSegment appends the Generate panel's labels (or inserts them before
// `at`); MoveSegment moves one up (delta -1) or down (+1).
struct AddSegment { float seconds = 2; int at = -1; };
struct RemoveSegment { int index = -1; };
struct MoveSegment { int index = -1; int delta = 0; };
struct EditSegment { int index = -1; SegmentView segment; bool merge = false; };
struct SetTransition { float seconds = 0.5f; bool merge = false; };
struct ClearSequence {};
// Plays the sequence as one clip (on) or the Generate panel's clip (off).
struct PlaySequence { bool on = true; };
// The length of the generated clip that plays and exports (Export's seconds).
struct SetClipSeconds { float seconds = 10; };
// Undo / redo the last change of labels, latent code or sequence.
struct Undo {};
struct Redo {};
// A clip file (.bvh, .glb, .gltf) to play.
struct OpenClip { std::string path; };
// Files dropped on the window: each opened by its kind (a folder as a
// dataset, a .safetensors as a model, a clip file as a clip).
struct DropFiles { std::vector<std::string> paths; };
// The Compare view's toggles (the App builds the characters it asks for).
struct SetCompare { CompareSettings settings; };
// Close the studio (the window's close box, Ctrl+Q): at once when nothing
// would be lost, else the App asks first (QuitView).
struct Quit {};
// The answer (QuitChoice) and the file a Save writes.
struct AnswerQuit { QuitChoice choice = QuitChoice::Cancel; std::string path; };
// A character (.glb or .gltf with a skin, or a .bvh skeleton) to play
// everything on; a file that fails leaves the current one.
struct LoadCharacter {
  std::string path;
};
// Back to each clip's own skeleton, drawn as capsules.
struct ClearCharacter {};
}  // namespace cmd

using Command = std::variant<
    cmd::OpenDataset, cmd::Browse, cmd::SelectClip, cmd::StartTraining, cmd::PauseTraining,
    cmd::ResumeTraining, cmd::StopTraining, cmd::SaveModel, cmd::LoadModel, cmd::SetLabels,
    cmd::SetZ, cmd::Randomise, cmd::ResetZ, cmd::EncodeClip, cmd::Restyle, cmd::StoreCode,
    cmd::Interpolate, cmd::Play, cmd::StepFrames, cmd::Seek, cmd::SetSpeed, cmd::SetLoop,
    cmd::SetFootLock, cmd::SetDetail, cmd::ExportBvh, cmd::ExportGltf, cmd::ExportVideo,
    cmd::CancelVideo, cmd::Undo, cmd::Redo, cmd::OpenClip, cmd::DropFiles, cmd::AddSegment,
    cmd::RemoveSegment, cmd::MoveSegment, cmd::EditSegment, cmd::SetTransition, cmd::ClearSequence,
    cmd::PlaySequence, cmd::SetClipSeconds, cmd::SetCompare, cmd::SetLoopClip,
    cmd::Quit, cmd::AnswerQuit, cmd::LoadCharacter, cmd::ClearCharacter>;

}  // namespace saae::ui
