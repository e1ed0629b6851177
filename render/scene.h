// render/scene.h: what the renderer draws, as plain data: figures (joint
// spheres and bone capsules in world space, one colour each), characters
// drawn as their skinned meshes, trails and the ground. Building a Scene
// from Motions is render/motion_scene.h; the renderer itself knows nothing
// about skeletons or clips.
#pragma once

#include <glm/glm.hpp>
#include <vector>

namespace saae {

struct Bone {
  glm::vec3 start{0.0f}, end{0.0f};
};

struct Figure {
  std::vector<glm::vec3> joints;         // sphere centres
  std::vector<Bone> bones;               // capsules
  glm::vec3 color{0.85f, 0.45f, 0.18f};  // linear RGB
};

// A character drawn as its skinned mesh, one that Renderer::add_character
// holds. `skinning` has one matrix per joint of the character's skeleton
// (world(j) * inverse_bind(j), core/character/character.h): the renderer
// skins on the GPU from them. `skeleton` is the same pose as capsules: drawn
// over the mesh, seen through it, when `overlay` is on, and always what the
// fast ground's soft shadows and the contact shadows are cast from.
struct SkinnedFigure {
  int character = -1;
  std::vector<glm::mat4> skinning;
  glm::vec3 tint{1.0f};  // multiplies the materials' base colour
  Figure skeleton;
  bool overlay = false;
};

struct Trail {
  std::vector<glm::vec3> points;  // a line strip
  glm::vec3 color{0.1f, 0.1f, 0.1f};
};

struct Scene {
  std::vector<Figure> figures;
  std::vector<SkinnedFigure> skinned;
  std::vector<Trail> trails;
  float bone_radius = 0.03f;         // in the clip's units
  float joint_radius_scale = 1.25f;  // joint spheres are this much wider than bones
  float ground_y = 0.0f;
  float grid_spacing = 0.5f;
  bool ground = true;
  bool shadows = true;  // the key light's shadow map and the contact shadows
};

}  // namespace saae
