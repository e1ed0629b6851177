// core/character/character.h: a user's character: its rig, its rest pose and
// its skinned meshes, as a glTF file (or a BVH skeleton) holds them.
//
// The studio draws a character as its mesh, the command line retargets onto
// it and exports it animated. A Character keeps what those need and nothing
// of the renderer: vertices, weights, materials and decoded textures are
// plain arrays, so render/ uploads them and core/ can skin them on the CPU
// (for bounds and tests).
//
// Frames. The skeleton is read as core/formats/gltf.h reads one: the first
// skin's joints in depth-first order, the static nodes above its root baked
// into the root, in the file's own units (glTF: metres, Y up). Its joints'
// rest pose is not the identity, as BVH's is: `rest_rotations` holds each
// joint's local rotation at bind time and the offsets its local translation,
// so `rest_motion` stands the character as its mesh was modelled. Skinning
// follows the glTF spec: a vertex goes to sum_k w_k * world(j_k) *
// inverse_bind(j_k) * v, with world() the joints' world transforms from
// forward kinematics of a Motion on `skeleton`.
//
//   1. The data: meshes, materials, textures, the character.
//   2. Loading: load_character, parse_character.
//   3. Posing and skinning on the CPU.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/motion/motion.h"

namespace saae {

// 1. The data ------------------------------------------------------------------

// A base colour image as the file holds it: PNG or JPEG bytes, not decoded.
// Decoding is the renderer's business (render/ has stb_image; core reads no
// image formats). Once decoded, rows run top to bottom, which is what glTF's
// texture coordinates expect (v = 0 is the top row), so an image uploaded
// row 0 first is sampled at (u, v) as it is.
struct CharacterTexture {
  std::string name;                   // the image's name or URI, for messages
  std::string mime_type;              // "image/png" or "image/jpeg"
  std::vector<std::uint8_t> encoded;  // the file's bytes
};

// glTF's metallic-roughness material, of which the studio draws the base
// colour: the factor times the texture where there is one.
struct CharacterMaterial {
  std::string name;
  Eigen::Vector4f base_color = Eigen::Vector4f::Ones();  // linear RGBA factor
  int base_color_texture = -1;                           // index into Character::textures, -1: none
  bool double_sided = false;
};

// One triangle list skinned to the character's joints. Joint indices are
// into Character::skeleton (not the file's skin order); weights sum to 1.
// Positions and normals are in the bind space of the file (the space
// inverse_bind maps from).
struct SkinnedMesh {
  std::string name;
  int material = -1;  // index into Character::materials, -1: a plain grey
  std::vector<Eigen::Vector3f> positions;
  std::vector<Eigen::Vector3f>
      normals;                       // unit length; computed from the faces where the file has none
  std::vector<Eigen::Vector2f> uvs;  // empty where the file has none
  std::vector<Eigen::Vector4f>
      colors;  // COLOR_0, linear RGBA, multiplies the base colour; empty where none
  std::vector<std::array<std::uint16_t, 4>> joints;
  std::vector<Eigen::Vector4f> weights;
  std::vector<std::uint32_t> indices;  // three per triangle
  int triangle_count() const { return static_cast<int>(indices.size() / 3); }
};

// The most vertices one primitive may have: 4M, far more than a game
// character's (the shared ones have 3k to 14k), checked before a reader
// allocates for them.
inline constexpr std::size_t kMaxCharacterVertices = std::size_t{1} << 22;

struct Character {
  std::string path;  // the file it was read from
  std::string name;  // the file's stem, for captions
  // The rig, as a Motion's skeleton: names, parents, rest offsets (local
  // translations at bind time) in the file's units.
  Skeleton skeleton;
  // Each joint's local rotation at bind time (identity for a BVH skeleton).
  std::vector<Eigen::Quaternionf> rest_rotations;
  // Per joint: bind space -> joint space at bind time (identity-derived from
  // the rest pose where the file gives none, or for joints the skin leaves out).
  std::vector<Eigen::Matrix4f> inverse_bind;
  std::vector<SkinnedMesh> meshes;  // empty for a BVH skeleton
  std::vector<CharacterMaterial> materials;
  std::vector<CharacterTexture> textures;

  // How the file's nodes relate to the skeleton, so that an export can write
  // an animation back onto the file's own nodes: the node index of each
  // joint (-1 for a BVH), and the static transform of the nodes above the
  // root that was baked into the root (identity where there are none).
  std::vector<int> joint_nodes;
  Eigen::Quaternionf above_rotation = Eigen::Quaternionf::Identity();
  Eigen::Vector3f above_translation = Eigen::Vector3f::Zero();
  float above_scale = 1.0f;

  int joint_count() const { return skeleton.joint_count(); }
  int triangle_count() const;
  bool has_mesh() const { return !meshes.empty(); }
};

// 2. Loading -------------------------------------------------------------------

// A .glb or .gltf with a skin (its first skin, the meshes skinned to it,
// their materials and base colour textures; animations are ignored), or a
// .bvh (its skeleton, no mesh; a BVH whose rest pose is degenerate_rest
// stands in its first frame's rotations instead). Throws saae::Error naming the file on a file
// that cannot be read, has no skin, or has a mesh whose skin data is broken.
Character load_character(const std::string& path);
// The same from bytes: `name` is used in messages, `base_dir` resolves the
// glTF's external buffers and images.
Character parse_character(std::string_view bytes, const std::string& name,
                          const std::string& base_dir);

// 3. Posing and skinning -----------------------------------------------------------

// Whether a rest pose says nothing of the body: every joint on (or very near)
// one line, as in BVH files whose bones all point along their local X and
// whose real pose lives in the rotations (Bandai Namco's, Maya exports).
bool degenerate_rest(const Skeleton& skeleton,
                     const std::vector<Eigen::Quaternionf>& rest_rotations);

// `frames` frames of the character standing in its bind pose.
Motion rest_motion(const Character& character, int frames = 1, float frame_time = 1.0f / 30.0f);

// The skinning matrix of every joint at `frame` of `motion` (a motion on
// character.skeleton): world(j) * inverse_bind(j).
void skinning_matrices(const Character& character, const Motion& motion, int frame,
                       std::vector<Eigen::Matrix4f>& out);

// The mesh's vertices skinned by `skinning` (from skinning_matrices).
std::vector<Eigen::Vector3f> skin_positions(const SkinnedMesh& mesh,
                                            const std::vector<Eigen::Matrix4f>& skinning);

// The height of the character standing in its bind pose: the vertical extent
// of its skinned vertices (of its joints, for a skeleton without a mesh).
float character_height(const Character& character);

}  // namespace saae
