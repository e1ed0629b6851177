// core/formats/gltf_reader.h: the pieces of glTF reading that the motion
// importer (core/formats/gltf_import.cpp) and the character loader
// (core/character/character.cpp) share: checked accessor reads, node
// transforms, which nodes form the first skin's skeleton, and loading a
// file's bytes into a tinygltf model. Both readers must agree on the
// skeleton to the joint, so that a motion read from a file plays on the
// character read from the same file; hence one implementation.
//
// Include only from core's own .cpp files: it brings in tinygltf.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <string_view>
#include <vector>

#include "core/formats/tinygltf_config.h"

namespace saae::gltf_read {

// A model and the file name its messages carry.
struct Reader {
  const tinygltf::Model& model;
  const std::string& file;

  [[noreturn]] void fail(const std::string& msg) const;

  // Every element of accessor `index` as floats (`type` checked, e.g.
  // TINYGLTF_TYPE_VEC3), with integer components normalised when the
  // accessor says so; non-normalised integers are refused.
  std::vector<float> floats(int index, int type, const std::string& what) const;
  // Every element of accessor `index` as unsigned integers (unsigned byte,
  // short or int components, not normalised): joint indices and triangle
  // indices.
  std::vector<std::uint32_t> uints(int index, int type, const std::string& what) const;
  // The bytes of buffer view `index`, bounds checked.
  std::string_view view_bytes(int index, const std::string& what) const;
};

// A node's local transform; a matrix is decomposed, and refused if it
// shears or mirrors.
struct Trs {
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Eigen::Quaterniond r = Eigen::Quaterniond::Identity();
  Eigen::Vector3d s = Eigen::Vector3d::Ones();
};
Trs node_trs(const Reader& rd, int index);
Eigen::Matrix4d trs_matrix(const Trs& x);
bool unit_scale(const Eigen::Vector3d& s);

// The skeleton: the first skin's joints, closed under "the nodes between a
// joint and the joints' common root", in depth-first order.
struct SkeletonNodes {
  std::vector<int> order;      // node index of each joint, parents first
  std::vector<int> parent;     // index into `order`, -1 for the root
  std::vector<int> ancestors;  // nodes above the root, outermost first
};
SkeletonNodes skeleton_nodes(const Reader& rd);

// The static nodes above the skeleton's root (Blender's "Armature", a Z_UP
// node) as one rigid transform and a uniform scale, which both readers bake
// into the root: uneven scales, shears and mirrors are refused.
struct AboveRoot {
  Eigen::Quaterniond r = Eigen::Quaterniond::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  double s = 1.0;
};
AboveRoot above_root(const Reader& rd, const SkeletonNodes& sn);

// A joint's local transform (its rest, or an animation's sample) as the
// baked rig holds it: the root's rotation and translation taken through
// the nodes above, every translation scaled by their scale.
void bake_above(const AboveRoot& above, bool root, Eigen::Vector3d& t, Eigen::Quaterniond& r);
// A joint node's rest transform; refused, naming the node and `why`, when
// it scales, since a rig here has no scale.
Trs joint_rest(const Reader& rd, int node, const std::string& why);
// A joint's name: the node's, or "nodeN" for a node without one.
std::string joint_name(const tinygltf::Model& m, int node);

// An external image's URI as a relative path (percent-escapes decoded),
// and the MIME type its extension gives ("" where it gives none).
std::string uri_to_path(const std::string& uri);
std::string mime_of_uri(const std::string& uri);

// Parse glTF JSON or GLB bytes (detected by the magic). Embedded images
// (GLB buffer views, data URIs) are kept encoded in Image::image with
// width and height 0; external ones are left as their URI.
tinygltf::Model load_model(std::string_view bytes, const std::string& name,
                           const std::string& base_dir);

}  // namespace saae::gltf_read
