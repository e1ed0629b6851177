// render/motion_scene.h: from Motions to what the renderer draws.
//
// A Stage is computed once for a set of clips shown together (an original
// beside its reconstruction, say): the size of the characters, and from it
// the capsule radius, the grid spacing and the ground height, so a skeleton
// in centimetres, metres or inches looks the same. A Scene is then built per
// frame, and the camera framed on it.
#pragma once

#include <glm/glm.hpp>
#include <span>
#include <vector>

#include "core/character/character.h"
#include "core/motion/foot_contacts.h"
#include "core/motion/motion.h"
#include "render/camera.h"
#include "render/scene.h"

namespace saae {

// One clip on stage: its colour and a sideways offset (along X). `contacts`
// (find_contacts of the same motion, core/motion/foot_contacts.h), when
// given, says on which frames each foot is planted, for the markers of Marks.
//
// With a `character` (core/character/character.h) whose mesh the renderer
// holds as `character_mesh` (Renderer::add_character), the clip, a motion on
// character->skeleton (retargeted onto it), is drawn as that skinned mesh,
// its materials times `mesh_tint`, and its skeleton in `color` over it when
// `skeleton_overlay` is on. Without one, it is drawn as capsules.
struct Actor {
  const Motion* motion = nullptr;
  glm::vec3 color{0.85f, 0.45f, 0.18f};
  float x_offset = 0.0f;
  const FootContacts* contacts = nullptr;
  const Character* character = nullptr;
  int character_mesh = -1;
  bool skeleton_overlay = false;
  glm::vec3 mesh_tint{1.0f};
};

// Whether the actor is drawn as a skinned mesh: it has a character with a
// mesh the renderer holds, and its motion is on that character's skeleton.
bool drawn_as_mesh(const Actor& actor);

// The i-th colour of the character palette (orange, blue, green, violet, ...),
// chosen to stay distinct from each other and from the grey ground.
glm::vec3 actor_color(int i);
// Its name, for captions: "orange", "blue", "green", "violet", ...
const char* actor_color_name(int i);

// The stage's sizes come from the joints, and for an actor drawn as a mesh
// also from how far its skin reaches beyond them (the top of the head past
// the head joint, the soles below the ankles), so that the framing keeps the
// whole body in view and the feet stand on the ground.
struct Stage {
  glm::vec3 lo{0.0f}, hi{0.0f};  // all actors over all frames (offsets included)
  glm::vec3 pose_extent{0.0f};   // largest extent of one frame (all actors together)
  float size = 1.0f;             // largest diagonal of one actor's pose on one frame
  float bone_radius = 0.02f;
  float grid_spacing = 0.5f;
  float ground_y = 0.0f;  // under the lowest point any foot reaches
  int frames = 0;         // the longest actor's frame count
  // Per actor, in their order: how far its skin reaches below (<= 0) and
  // above (>= 0) its joints on each axis; zero for capsules.
  std::vector<glm::vec3> skin_below, skin_above;
};

// Throws saae::Error if there is no actor or an actor has no frames.
Stage make_stage(std::span<const Actor> actors);

// A "nice" grid spacing (1, 2 or 5 times a power of ten) near size / 4.
float nice_grid_spacing(float size);

// Frame `frame` of every actor (clamped to each one's last frame); with
// `trails`, the paths of each actor's root and feet over the whole clip.
Scene make_scene(std::span<const Actor> actors, const Stage& stage, int frame, bool trails);

// The joint the body hangs from: 0, except when joint 0 is a reference root
// (an exporter's fixed "joint_Root" whose only child carries the position
// channels and moves about, or the same skeleton in the conventional layout,
// with the positions on the root: a root at zero offset with one child).
// Such a root is neither drawn nor framed: a bone from the world origin, or
// from the floor, to the hips is no part of the character.
int body_root(const Motion& motion);

// The joints that act as feet: the leaves of the tree that stay lowest on
// average (two for a biped, four for a quadruped), in joint order.
std::vector<int> foot_joints(const Motion& motion);

// What a comparison of several characters draws besides their figures: the
// recent path of each one's root and feet, and a marker on the ground under
// each planted foot, so an animator sees where a foot slides or never lands.
struct Marks {
  int trail_frames = 0;  // the paths over the last this many frames, up to `frame`; 0: none
  bool contacts =
      false;  // a cross of contact_color() under each foot its Actor::contacts has planted
};

// The contact markers' colour: a yellow apart from every character's.
glm::vec3 contact_color();

// The skinning matrices of `character`'s joints at `frame` of `motion` (on
// character.skeleton), moved by `offset`: world(j) * inverse_bind(j).
std::vector<glm::mat4> skinning_at(const Character& character, const Motion& motion, int frame,
                                   const glm::vec3& offset);

// make_scene of frame `frame` with the marks asked for.
Scene make_scene(std::span<const Actor> actors, const Stage& stage, int frame, const Marks& marks);

// Frames the camera on frame `frame` (yaw, pitch and fov are kept): centred on
// the characters of that frame, at the distance that fits the stage's largest
// pose, so the distance stays the same over the clip.
void frame_camera(Camera& cam, std::span<const Actor> actors, const Stage& stage, int frame,
                  float aspect);

// `count` frame indices spread evenly over [0, frames - 1], first and last included.
std::vector<int> spread_frames(int frames, int count);

}  // namespace saae
