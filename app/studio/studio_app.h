// app/studio/studio_app.h: the studio application, one object that owns everything.
//
// App owns, in this order, the ImGui context, the window (absent when
// headless), the UI state, the dataset, the model and the trainer; members
// are destroyed in reverse, so the trainer thread is joined before the data
// and model it reads go away, and the window before the ImGui context its
// backends live in. There are no file-level statics anywhere in the studio.
//
// Each frame: take the trainer's newest snapshot (never waiting on it), copy
// what the panels need into a StudioView, run the panels (which emit
// Commands), apply the commands (re-decoding the generated motion when its
// labels or code changed), advance playback, draw, present. Tests construct
// an App with headless = true and drive frame() with synthetic ImGui input.
#pragma once

#include <chrono>
#include <cstdint>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "app/studio/studio_character.h"
#include "app/studio/studio_model.h"
#include "app/studio/session/studio_session.h"
#include "app/studio/studio_settings.h"
#include "core/motion/foot_contacts.h"
#include "core/nn/saae_workspace.h"
#include "core/synthesis/clip_plan.h"
#include "render/motion_scene.h"
#include "render/renderer.h"
#include "render/video.h"
#include "ui/damage.h"
#include "ui/studio_state.h"

struct ImGuiContext;

namespace saae::app {

struct GlWindow;

struct StudioOptions {
  std::string data;        // a folder, "demo", or empty: the last one, or the demo at first start
  std::string model;       // a model file to load at start
  bool train = false;      // start training at once
  int frames = 0;          // run this many frames and exit; 0: until the window closes
  std::string screenshot;  // PNG of the last frame
  std::string stats;       // frame-time statistics JSON
  int width = 1280, height = 800;
  float ui_size = 0;       // View > UI size for this session; 0: the setting's
  bool headless = false;   // no window: ImGui frames without a platform
  std::string config_dir;  // empty: $SAAE_STUDIO_CONFIG_DIR, $XDG_CONFIG_HOME/saae-studio, ~/.config/saae-studio
  bool save_settings =
      true;  // and keep the session (autosave and recovery, app/studio/studio_session.h)
  // Seconds of training between checkpoints of the run, and between the
  // autosaves of the model it trains.
  double checkpoint_seconds = 30;
};

// Owns the ImGui context (created first, destroyed last).
struct ImGuiSession {
  ImGuiSession(int width, int height, const std::string& ini_path);
  ~ImGuiSession();
  ImGuiSession(const ImGuiSession&) = delete;
  ImGuiSession& operator=(const ImGuiSession&) = delete;
  ImGuiContext* context = nullptr;
  std::string ini_path;  // ImGui keeps a pointer to it
  std::vector<unsigned char> font_rgba;  // the font atlas, for headless screenshots
  int font_w = 0, font_h = 0;
  float scale = 1;  // the UI scale the style and the font atlas are built at
  // Builds the style and the font atlas at a UI scale (ui/ui_scale.h).
  void set_scale(float scale);
};

struct App {
  explicit App(StudioOptions options);
  ~App();
  App(const App&) = delete;
  App& operator=(const App&) = delete;

  // The frame loop: returns the process exit code.
  int run();
  // One frame of dt seconds (headless: the caller sets ImGui's input first).
  void frame(double dt);
  // Applies one command; failures go into the view's error fields.
  void apply(const ui::Command& command);
  // Blocks until a dataset being read in the background is installed (or
  // its error shown); for tests and scripted runs.
  void wait_for_dataset();
  // Blocks until a Start's training windows are cut and its trainer runs
  // (or its error shown); for tests and scripted runs.
  void wait_for_training_start();
  // Blocks until the latent map being computed is in; for tests and
  // scripted runs.
  void wait_for_map();
  // Writes the rest of a video being exported now; for tests and scripted runs.
  void wait_for_video();

  // The 3D view alone, w x h, as the headless screenshot draws it (high
  // quality); nothing when nothing plays. For tests and scripted runs.
  std::optional<Image> render_view(int w, int h);

  // The last frame as --screenshot saves it, top-down RGBA rows: the
  // window's pixels, or (headless) the 3D view rendered offscreen with the
  // panels rasterised over it. For tests and scripted runs.
  std::vector<unsigned char> screenshot_rgba(int& w, int& h);

  // The latest statistics: frame times in ms (all frames run so far).
  std::vector<double> frame_ms;

  StudioOptions options;
  std::string config;       // the configuration folder
  StudioSettings settings;
  std::unique_ptr<ImGuiSession> imgui;
  std::unique_ptr<GlWindow> window;  // null when headless
  std::unique_ptr<GlContext> offscreen;  // headless only: OSMesa, made for the screenshot
  std::unique_ptr<Renderer> renderer;    // on the window's context, or on `offscreen`
  // The user's character, which everything that plays is drawn on (none:
  // each clip on its own skeleton, as capsules).
  StudioCharacter character;
  ui::UiState ui;
  ui::StudioView view;
  std::vector<ui::Command> pending;

  // The session kept on disk (app/studio/studio_session.h): null when
  // settings are not saved. Declared before the trainer, so that the
  // trainer, whose checkpoints go into the session's folder, ends first.
  std::unique_ptr<SessionWriter> session;
  std::string recovered;          // what this launch recovered, as said to the user; "": nothing
  std::string resume_checkpoint;  // a recovered run's checkpoint, which Resume continues; "": none
  double autosave_age = 0;        // seconds since the session was last looked at
  double autosave_model_age = 1e9;  // seconds since a model of a training run was last autosaved
  std::string autosave_key;         // what the last record posted held, but its model
  std::uint64_t autosave_model = ~std::uint64_t{0};  // the model_version last posted
  long autosave_steps = 0;  // the steps of the model last posted, and its curves
  std::vector<ui::LossSeries> autosave_train_curves, autosave_val_curves;
  // Quitting (ui::cmd::Quit): the frame loop ends once quit_now is set; how
  // the session ends: kept when something would be lost (automatic, as after
  // Ctrl-C or a test's App going), removed (Discard, or Save with the model
  // in its file), or kept with the run (Keep the run to resume).
  bool quit_now = false;
  enum class SessionEnd { automatic, discard, keep };
  SessionEnd session_end = SessionEnd::automatic;
  // The steps of the model the view holds.
  long model_steps() const { return bundle ? bundle->training.steps : 0; }

  // The core side. The trainer is last, so it is destroyed (stopped and
  // joined) first; it owns copies of its data and model, and the UI only
  // reads the snapshots it publishes.
  std::unique_ptr<Dataset> dataset;
  // A dataset folder being read on a thread of its own (a large one takes
  // seconds): the window keeps drawing, and the current dataset stays in use
  // until the new one is ready.
  std::future<std::unique_ptr<Dataset>> dataset_loading;
  std::string dataset_loading_path;
  // A Start's training and validation windows, cut from `dataset` on a
  // thread of its own (half a second for Bandai dataset-2, a visible stall
  // on the UI's thread); the dataset is not replaced until they are done.
  struct TrainingPrep {
    ModelConfig config;
    WindowSet train, val;
    ModelBundle file_template;  // normalisation and labels, for the trainer's files
    TrainerOptions options;
    std::string status;
  };
  std::future<TrainingPrep> training_prep;
  std::optional<ModelBundle> bundle;  // the model the Generate panel uses
  bool bundle_from_trainer = false;   // follows the trainer's snapshots
  bool bundle_has_own_label_latents = false;  // from its file or the trainer's end, not from the map
  std::string bundle_file;            // the model file `bundle` is (loaded or saved); empty: unsaved
  std::string model_source;           // how the model was made, for the caption: "model m.safetensors", ...
  LatentMap map;                      // codes of the dataset's clips under `bundle`
  // The map being computed on a thread of its own (encoding every clip of
  // Bandai dataset-2 takes half a second, a stall once a second while
  // training if it ran on the UI's thread), from a copy of the model; the
  // dataset is not replaced until it is done. map_again: asked for again
  // meanwhile, so another one starts when this one is in.
  std::future<LatentMap> map_job;
  int map_job_z = 0;
  bool map_again = false;
  Workspace ws;                       // decode / encode scratch of the UI thread
  Motion generated;                   // what plays
  std::optional<Motion> reference;    // the original beside it (encode, restyle)
  double play_clock = 0;              // seconds into `generated`
  bool regenerate = false;            // labels, z or the sequence changed: decode before drawing
  float clip_seconds = 10;            // length of the generated clip that plays and exports (0: one window)
  double map_age = 1e9;               // seconds since the map was computed
  ModelBundle train_template;         // normalisation and labels of the running training
  // The Training panel's window length and seed its default sizes were last
  // worked out for (size_training_to_data): when either changes, again.
  std::pair<int, std::uint64_t> sized_for{-1, 0};
  std::unique_ptr<Trainer> trainer;
  std::shared_ptr<const TrainerSnapshot> seen;  // the snapshot last copied into the view
  // The UI's tick: twice a second the studio takes in the trainer's
  // progress and newest snapshot and updates its status line, all on the
  // same frame. Each of those repaints part of the window, which on
  // software GL costs milliseconds; gathered on one frame in thirty they
  // leave the other twenty-nine as cheap as the 3D view alone.
  double tick_age = 1e9;              // seconds since the last tick
  bool tick = false;                  // this frame is a tick

  // Repaint bookkeeping (window only): what ImGui drew last frame, and what
  // the 3D view showed, so unchanged parts of the window are not redrawn.
  struct SceneKey {
    bool visible = false;
    int frame = -1;
    std::uint64_t motion = 0;
    float yaw = 0, pitch = 0, distance = 0, tx = 0, ty = 0, tz = 0;
    std::uint64_t compare = 0;
    std::uint64_t character = 0;  // the character's version and the overlay toggle
    bool operator==(const SceneKey&) const = default;
  };
  ui::DamageTracker damage;
  SceneKey last_scene;
  std::uint64_t motion_version = 0;   // bumped whenever `generated` or `reference` changes
  std::uint64_t model_version = 0;    // bumped whenever `bundle` changes

  // The Compare view's characters (ui.compare): the selected clip (its
  // model-sized window when there is a model, so that all of them have the
  // same frames), its reconstruction, its restyle to the Generate panel's
  // restyle emotion and the Generate panel's clip, each in its colour and
  // with its feet's contacts. update_compare() rebuilds them once per frame
  // when anything they come from has changed.
  struct CompareActor {
    ui::CompareRole role = ui::CompareRole::Real;
    Motion motion;
    glm::vec3 color{1.0f};
    FootContacts contacts;
  };
  std::vector<CompareActor> compare_cast;
  struct CompareKey {
    ui::CompareSettings settings;
    std::uint64_t motion = 0, model = 0;
    int clip = -1, restyle_emotion = 0;
    bool foot_lock = true;
    const Dataset* data = nullptr;
    bool operator==(const CompareKey&) const = default;
  };
  std::optional<CompareKey> compare_built;
  std::uint64_t compare_version = 0;  // bumped whenever compare_cast is rebuilt
  float last_w = 0, last_h = 0;

  // A preview video being written, a few frames each UI frame so the window
  // stays live (and Cancel works) while a long clip is rendered.
  // It shows what the view shows: the Compare view's characters when it is
  // on (laid out as in the view, with its marks), else the playing clip,
  // beside its original when that is shown.
  struct VideoJob {
    std::unique_ptr<VideoWriter> writer;
    Motion motion;
    std::optional<Motion> reference;
    std::vector<CompareActor> cast;  // the Compare view's characters; empty: motion (and reference)
    bool overlaid = false;
    Marks marks;
    std::vector<std::string> caption;
    double fps = 30;
    int next = 0, count = 0;
  };
  std::optional<VideoJob> video;

  // Undo and redo: snapshots of what the Generate panel, the map and the
  // sequence edit, each taken just before a change, with what the change was. A drag is one
  // step (its later commands carry `merge`, and the step stays open while an
  // ImGui item is held). At most kUndoLimit steps are kept.
  struct EditState {
    int activity = 0, emotion_a = 0, emotion_b = 0;
    float mix = 0;
    std::vector<float> z;
    std::string origin;
    std::optional<Motion> reference;
    std::vector<ui::SegmentView> segments;  // the sequence
    float transition = 0.5f;
    std::string what;  // the change that came after this state
  };
  std::vector<EditState> undo_past, undo_future;
  bool undo_gesture = false;  // the newest step is a drag still going on
  static constexpr std::size_t kUndoLimit = 200;
  static constexpr int kVideoWidth = 640, kVideoHeight = 480;

 private:
  void browse(const std::string& dir);
  // Reads a dataset now (start-up: what follows needs it).
  void open_dataset(const std::string& path);
  // Starts reading one in the background (the Data panel's commands);
  // poll_dataset() installs it, or shows its error, once it is read.
  void open_dataset_async(const std::string& path);
  void poll_dataset();
  // The UI scale of this frame (the monitor's content scale times View > UI
  // size): fonts and style built again when it changed.
  void update_scale();
  void install_dataset(std::unique_ptr<Dataset> d, const std::string& path);
  void size_training_to_data();
  // With `resume`, the run of resume_checkpoint goes on instead.
  void start_training(const ui::TrainSettings& settings, bool resume = false);
  // Starts the trainer once its windows are cut (training_prep is ready).
  void poll_training_prep();
  void poll_trainer();
  void set_model(ModelBundle b, bool from_trainer);
  // A code still at its labels' centre (or the prior's) follows the centre
  // as the model changes, and says which centre it is.
  void follow_centre();
  // Something plays from the first frame: the last session's model with its
  // labels and code, else a clip of the dataset (a walk where there is one).
  void first_sight();
  void refresh_map();
  // Takes in a finished map job: the Latent map panel's points and axes,
  // and the label latents of a model without its own.
  void poll_map();
  void install_map(LatentMap m);
  void decode_current();
  void update_compare();
  // Does the view play the sequence (a model, segments, and Play sequence on)?
  bool plays_sequence() const;
  // Is what plays (or would, with the sequence off) decoded from the model,
  // rather than a dataset clip or a file?
  bool plays_generated() const;
  // The plan of what the view plays: the sequence, or the Generate panel's
  // labels and code for clip_seconds. Export and video decode the same plan,
  // so what plays is what is written.
  ClipPlan view_plan() const;
  // The sequence's commands (add, remove, move, edit, transition, clear, play).
  void apply_sequence(const ui::Command& command);
  void play(Motion m, std::optional<Motion> ref, const std::string& title);
  void advance(double dt);
  void export_motion(const std::string& path, int frames, float fps, bool gltf);
  // Opens a clip file (.bvh, .glb, .gltf) and plays it; errors go to the Data panel.
  void open_clip(const std::string& path);
  // One dropped path, opened by its kind.
  void open_dropped(const std::string& path);
  // Records the state before a change (nothing when `merge` continues the
  // open drag); `drag` keeps the step open for the rest of the drag.
  void record_edit(const std::string& what, bool merge, bool drag);
  EditState edit_state() const;
  void restore_edit(EditState s);
  // Undo and redo: the newest state of `from` comes back, and the present
  // goes onto `to` under the same name (what the step changed).
  void step_history(std::vector<EditState>& from, std::vector<EditState>& to);
  void update_edit_view();
  void start_video(const ui::cmd::ExportVideo& c);
  // Renders video frames until `budget_ms` have passed (at least one), and
  // finishes the file after the last.
  void advance_video(double budget_ms);
  // The renderer for offscreen images: the window's, or (headless) one on an
  // OSMesa context made on first use.
  Renderer& image_renderer();
  // The characters on stage this frame and the camera that frames them in a
  // viewport of aspect w/h, as `target` draws them (the user's character is
  // uploaded to it); false when nothing plays.
  bool stage_scene(float aspect, Scene& scene, Camera& camera, Renderer& target);
  // The Character menu's commands: a file loaded (its errors in the menu,
  // the current character kept), or back to the clips' own skeletons.
  void load_character_file(const std::string& path);
  void clear_character();
  void update_character_view();
  // The characters laid out on stage: the Compare view's, side by side
  // (left to right, a body width apart) or overlaid; or one clip, beside
  // its original (blue, left) when `reference` is given.
  static std::vector<Actor> compare_actors(const std::vector<CompareActor>& cast, bool overlaid);
  static std::vector<Actor> clip_actors(const Motion& motion, const Motion* reference);
  void write_outputs();
  // The session (app/studio/studio_session.cpp): what would be autosaved
  // now; a look once a second that posts it when it changed; the recovery
  // of a session at start; and its end, kept or removed, when the App goes.
  SessionRecord session_record() const;
  void autosave(double dt, bool force = false);
  void recover(const SessionRecord& record);
  void end_session();
};

}  // namespace saae::app
