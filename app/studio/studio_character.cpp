// app/studio/studio_character.cpp: the user's character, retargeting what
// plays onto it (once per clip), and the App's Character menu commands.
#include "app/studio/studio_character.h"

#include <algorithm>
#include <cstring>
#include <exception>
#include <filesystem>

#include "app/studio/studio_app.h"
#include "core/base/error.h"
#include "core/formats/gltf.h"
#include "core/motion/kinematics.h"
#include "core/retarget/retarget.h"

namespace saae::app {

namespace {

// The clips kept retargeted: the Compare view's four, the playing clip and
// its original, with room for a video's and the last few edits.
constexpr std::size_t kDressedKept = 12;

std::uint64_t mix(std::uint64_t h, std::uint64_t v) {
  // splitmix64's finaliser over the running hash and the next word.
  std::uint64_t z = h ^ (v + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2));
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

std::uint64_t bits(float f) {
  std::uint32_t u = 0;
  std::memcpy(&u, &f, sizeof u);
  return u;
}

int mesh_in(StudioCharacter& sc, Renderer& renderer) {
  for (const StudioCharacter::Upload& u : sc.uploads)
    if (u.renderer == &renderer) return u.mesh;
  StudioCharacter::Upload u;
  u.renderer = &renderer;
  if (sc.character->has_mesh()) {
    try {
      u.mesh = renderer.add_character(*sc.character);
    } catch (const std::exception& e) {
      sc.retarget_error = e.what();  // drawn as capsules on its skeleton
    }
  }
  sc.uploads.push_back(u);
  return u.mesh;
}

}  // namespace

std::uint64_t motion_fingerprint(const Motion& m) {
  std::uint64_t h =
      mix(static_cast<std::uint64_t>(m.frames), static_cast<std::uint64_t>(m.joint_count()));
  h = mix(h, bits(m.frame_time));
  for (const Joint& j : m.skeleton.joints) {
    h = mix(h, static_cast<std::uint64_t>(j.parent + 1));
    for (int k = 0; k < 3; ++k) h = mix(h, bits(j.offset[k]));
    for (char c : j.name) h = mix(h, static_cast<unsigned char>(c));
  }
  for (const Eigen::Quaternionf& q : m.rotations)
    h = mix(h, bits(q.w()) << 32 | bits(q.x())), h = mix(h, bits(q.y()) << 32 | bits(q.z()));
  for (const Eigen::Vector3f& t : m.translations)
    h = mix(h, bits(t.x()) << 32 | bits(t.y())), h = mix(h, bits(t.z()));
  return h;
}

void load_studio_character(StudioCharacter& sc, const std::string& path, Renderer* renderer) {
  auto character = std::make_shared<const Character>(load_character(path));
  if (character->joint_count() == 0) throw Error(path + ": the character has no joints");
  StudioCharacter next;
  next.character = std::move(character);
  if (renderer && next.character->has_mesh()) {
    // Uploaded now, so that skin data the GPU cannot take is said at once
    // and the current character stays.
    next.uploads.push_back({renderer, renderer->add_character(*next.character)});
  }
  next.version = sc.version + 1;
  clear_studio_character(sc);
  sc = std::move(next);
}

void clear_studio_character(StudioCharacter& sc) {
  for (const StudioCharacter::Upload& u : sc.uploads)
    if (u.renderer && u.mesh >= 0) u.renderer->remove_character(u.mesh);
  const std::uint64_t version = sc.version + 1;
  sc = StudioCharacter{};
  sc.version = version;
}

void forget_renderer(StudioCharacter& sc, const Renderer* renderer) {
  std::erase_if(sc.uploads,
                [&](const StudioCharacter::Upload& u) { return u.renderer == renderer; });
}

void dress_actors(StudioCharacter& sc, Renderer& renderer, std::vector<Actor>& actors,
                  bool overlay) {
  if (!sc.character) return;
  if (sc.dressed.size() > kDressedKept)
    sc.dressed.erase(sc.dressed.begin(),
                     sc.dressed.end() - static_cast<std::ptrdiff_t>(kDressedKept));
  const int mesh = mesh_in(sc, renderer);
  for (Actor& a : actors) {
    if (!a.motion || a.motion->frames <= 0) continue;
    const std::uint64_t key = motion_fingerprint(*a.motion);
    auto it = std::find_if(sc.dressed.begin(), sc.dressed.end(),
                           [&](const auto& d) { return d->key == key; });
    if (it == sc.dressed.end()) {
      auto d = std::make_unique<StudioCharacter::Dressed>();
      d->key = key;
      try {
        d->motion = retarget(*a.motion, *sc.character);
        // Actors stand apart by their clips' sizes; on the character they
        // keep the same spacing in its units.
        Eigen::Vector3f slo, shi, tlo, thi;
        motion_bounds(*a.motion, slo, shi);
        motion_bounds(d->motion, tlo, thi);
        if (shi.y() - slo.y() > 0 && thi.y() - tlo.y() > 0)
          d->scale = (thi.y() - tlo.y()) / (shi.y() - slo.y());
        d->contacts = find_contacts(d->motion, foot_joints(d->motion.skeleton));
      } catch (const std::exception& e) {
        d->failed = d->motion.frames == 0;
        if (d->failed) sc.retarget_error = e.what();
        d->contacts = {};  // a rig without feet: no contact markers
      }
      sc.dressed.push_back(std::move(d));
      it = sc.dressed.end() - 1;
    } else {
      // Recently used clips move to the back, away from eviction.
      std::rotate(it, it + 1, sc.dressed.end());
      it = sc.dressed.end() - 1;
    }
    const StudioCharacter::Dressed& d = **it;
    if (d.failed) continue;
    a.motion = &d.motion;
    a.x_offset *= d.scale;
    if (a.contacts) a.contacts = &d.contacts;
    a.character = sc.character.get();
    a.character_mesh = mesh;
    a.skeleton_overlay = overlay;
    if (actors.size() > 1) a.mesh_tint = glm::mix(glm::vec3(1.0f), a.color, 0.5f);
  }
}

}  // namespace saae::app

// ---------------------------------------------------------------- the App's side

namespace saae::app {

bool unanimated_character(const std::string& path) {
  try {
    load_gltf(path);
    return false;  // it has an animation: a clip
  } catch (const std::exception&) {
  }
  try {
    return load_character(path).joint_count() > 0;
  } catch (const std::exception&) {
    return false;  // damaged: opened as a clip, whose error names it
  }
}

void App::update_character_view() {
  ui::CharacterView& v = view.character;
  const Character* c = character.character.get();
  v.loaded = c != nullptr;
  v.name = c ? c->name : std::string();
  v.path = c ? c->path : std::string();
  v.joints = c ? c->joint_count() : 0;
  v.triangles = c ? c->triangle_count() : 0;
  if (!character.retarget_error.empty()) {
    v.error = character.retarget_error;
    character.retarget_error.clear();
  }
}

void App::load_character_file(const std::string& typed) {
  ui::CharacterView& v = view.character;
  try {
    // Absolute, so that the recent list and the next session find it from
    // any working folder.
    std::error_code ec;
    const std::filesystem::path abs = std::filesystem::absolute(typed, ec);
    const std::string path = ec ? typed : abs.lexically_normal().string();
    // The renderer that draws, if there is one yet (headless runs make
    // theirs on the first screenshot, and upload the character then).
    Renderer* target = window || offscreen ? &image_renderer() : nullptr;
    load_studio_character(character, path, target);
    remember_recent(v.recent, character.character->path);
    v.error.clear();
  } catch (const std::exception& e) {
    v.error = e.what();  // the current character stays
  }
  update_character_view();
}

void App::clear_character() {
  clear_studio_character(character);
  view.character.error.clear();
  update_character_view();
}

}  // namespace saae::app
