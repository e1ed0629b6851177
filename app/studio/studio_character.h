// app/studio/studio_character.h: the user's own character in the studio.
//
// Once a character is loaded (Character menu, its recent list, or a dropped
// .glb/.gltf), everything the view plays is drawn on it: each clip on stage
// (the playing clip, its original, the sequence, the Compare view's
// characters, a video being written) is retargeted onto the character's
// skeleton (core/retarget/retarget.h) and drawn as its skinned mesh, with
// its skeleton over it when the user asks. Retargeting happens once per
// clip, not per frame: the retargeted clips are kept by a fingerprint of
// their source, which costs a pass over its rotations a frame, far less
// than retargeting it again.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/character/character.h"
#include "core/motion/foot_contacts.h"
#include "core/motion/motion.h"
#include "render/motion_scene.h"
#include "render/renderer.h"

namespace saae::app {

struct StudioCharacter {
  std::shared_ptr<const Character> character;  // null: the clips are drawn as capsules
  // Its mesh in each renderer that draws it (the window's, and the
  // offscreen one of headless screenshots and videos), uploaded on first use.
  struct Upload {
    Renderer* renderer = nullptr;
    int mesh = -1;
  };
  std::vector<Upload> uploads;
  // Clips retargeted onto it, by their source's fingerprint, oldest first.
  struct Dressed {
    std::uint64_t key = 0;
    Motion motion;
    FootContacts contacts;
    float scale = 1.0f;   // its height over its source's, for the actors' spacing
    bool failed = false;  // retargeting threw: the clip is drawn as capsules
  };
  std::vector<std::unique_ptr<Dressed>> dressed;
  std::string retarget_error;  // the last clip that could not be retargeted, and why
  std::uint64_t version = 0;   // bumped on every change of what is drawn
};

// A fingerprint of a motion's skeleton, rate and every frame's rotations and
// root translation: two clips with the same one are the same clip.
std::uint64_t motion_fingerprint(const Motion& motion);

// Reads the character at `path` (core/character/character.h: a .glb or
// .gltf with a skin, or a .bvh skeleton), uploads it to `renderer` where
// there is one, and makes it the studio's; throws saae::Error naming the
// file on failure and leaves the current one in place.
void load_studio_character(StudioCharacter& sc, const std::string& path, Renderer* renderer);
// Back to the capsules of each clip's own skeleton.
void clear_studio_character(StudioCharacter& sc);

// Replaces each actor's motion by its retarget onto the character (made on
// first sight of a clip, kept for later frames), drawn as the mesh `renderer`
// holds, with its skeleton over it when `overlay` is on. Several actors are
// told apart by a tint of their colour. Without a character, nothing
// changes. The actors point into `sc` until its next call.
void dress_actors(StudioCharacter& sc, Renderer& renderer, std::vector<Actor>& actors,
                  bool overlay);

// Forgets the meshes held by `renderer` (before it is destroyed).
void forget_renderer(StudioCharacter& sc, const Renderer* renderer);

// A dropped .glb/.gltf that has a skin but no animation is a character to
// play everything on; one with an animation (or a damaged one) plays as a clip.
bool unanimated_character(const std::string& path);

}  // namespace saae::app
